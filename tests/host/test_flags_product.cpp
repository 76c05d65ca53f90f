// The host's reader of recorded `flags` products (host/cube_io.h: read_flags_product): uint32
// (ENVI data type 13, this release) and uint16 (data type 12, older recordings), both byte
// orders, and the refusals. The files are written here byte by byte from hand-made headers,
// independently of the writers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "host/cube_io.h"
#include "lut/util/input_error.h"
#include "tests/host/host_test_util.h"

namespace brdf::host {
namespace {

using ::testing::HasSubstr;
using testing::temp_dir;
using testing::write_file;

std::string header(int samples, int lines, int bands, int type, int byte_order) {
  return "ENVI\nsamples = " + std::to_string(samples) + "\nlines = " + std::to_string(lines) +
         "\nbands = " + std::to_string(bands) +
         "\nheader offset = 0\nfile type = ENVI Standard\ndata type = " + std::to_string(type) +
         "\ninterleave = bil\nbyte order = " + std::to_string(byte_order) + "\n";
}

// `values` as `bytes`-wide integers, little-endian (byte_order 0) or big-endian (1).
std::string pack(const std::vector<std::uint32_t>& values, int bytes, int byte_order) {
  std::string s;
  for (const std::uint32_t v : values)
    for (int k = 0; k < bytes; ++k) {
      const int shift = 8 * (byte_order == 0 ? k : bytes - 1 - k);
      s.push_back(static_cast<char>((v >> shift) & 0xFFu));
    }
  return s;
}

TEST(FlagsProduct, ReadsUint32AndOldUint16RecordingsInBothByteOrders) {
  const std::string d = temp_dir();
  // 3 samples x 2 lines; bits above 15 (no material 17, coherent glint 19, a free bit 31).
  const std::vector<std::uint32_t> wide = {0u,          1u << 17, (1u << 19) | 2u,
                                           0x8000FFFFu, 1u << 9,  0xFFFFFFFFu};
  for (const int order : {0, 1}) {
    const std::string base = d + "/u32_" + std::to_string(order);
    write_file(base + ".hdr", header(3, 2, 1, 13, order));
    write_file(base + ".bil", pack(wide, 4, order));
    EXPECT_EQ(read_flags_product(base + ".hdr"), wide) << order;
    EXPECT_EQ(read_flags_product(base + ".bil"), wide) << order;
  }
  // An old recording: 16 bits per pixel, read into the low half.
  const std::vector<std::uint32_t> narrow = {0u, 1u << 8, 0xFFFFu, 1u << 12, 3u, 1u << 15};
  for (const int order : {0, 1}) {
    const std::string base = d + "/u16_" + std::to_string(order);
    write_file(base + ".hdr", header(3, 2, 1, 12, order));
    write_file(base + ".bil", pack(narrow, 2, order));
    EXPECT_EQ(read_flags_product(base + ".hdr"), narrow) << order;
  }
}

TEST(FlagsProduct, RefusesOtherTypesBandsAndSizesNamingTheFile) {
  const std::string d = temp_dir();
  const auto refused = [&](const std::string& name, const std::string& hdr,
                           const std::string& data) {
    write_file(d + "/" + name + ".hdr", hdr);
    write_file(d + "/" + name + ".bil", data);
    try {
      (void)read_flags_product(d + "/" + name + ".hdr");
    } catch (const InputError& e) { return std::string(e.what()); }
    return std::string("accepted");
  };
  EXPECT_THAT(refused("f32", header(2, 1, 1, 4, 0), std::string(8, '\0')),
              HasSubstr("f32.hdr:7: data type 4 (float32) is not a flags product"));
  EXPECT_THAT(refused("two", header(2, 1, 2, 13, 0), std::string(16, '\0')),
              HasSubstr("two.hdr:4: a flags product has 1 band, not 2"));
  EXPECT_THAT(refused("short", header(2, 2, 1, 13, 0), std::string(12, '\0')),
              HasSubstr("short.bil: 12 bytes, but"));
  // A uint16 file read with a uint32 header is the wrong size, never a shifted image.
  EXPECT_THAT(refused("mixed", header(4, 1, 1, 13, 0), std::string(8, '\0')),
              HasSubstr("needs 16 bytes"));
}

}  // namespace
}  // namespace brdf::host
