// Cube input through GDAL and product output (host/cube_io.h): every interleave reads back to
// the same BIP values, counts convert with the header's gain and offset, saturated counts are
// flagged, and a header that does not describe its data is refused with the byte counts.
#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <string>
#include <vector>

#include "host/cube_io.h"
#include "lut/physics/errors.h"
#include "tests/host/host_test_util.h"

namespace brdf::host {
namespace {

using testing::temp_dir;
using testing::write_file;
using testing::write_raw;

// Value of (line, sample, band): distinct and exact in float32.
float value(std::size_t l, std::size_t x, std::size_t b) {
  return static_cast<float>(1000 * l + 10 * x + b) + 0.25f;
}

std::vector<float> bip(std::size_t L, std::size_t S, std::size_t B) {
  std::vector<float> v;
  for (std::size_t l = 0; l < L; ++l)
    for (std::size_t x = 0; x < S; ++x)
      for (std::size_t b = 0; b < B; ++b) v.push_back(value(l, x, b));
  return v;
}

TEST(CubeIo, EveryInterleaveReadsBackToTheSameValues) {
  const std::string d = temp_dir();
  const std::size_t L = 5, S = 7, B = 3;
  const auto v = bip(L, S, B);
  for (Interleave il : {Interleave::kBil, Interleave::kBip, Interleave::kBsq}) {
    RasterSpec s;
    s.path = d + "/c_" + interleave_name(il) + ".img";
    s.interleave = il;
    s.samples = S;
    s.lines = L;
    s.bands = B;
    s.wavelength_um = {8, 9, 10};
    s.fwhm_um = {0.1, 0.1, 0.1};
    {
      RasterWriter w(s);
      // Written in two blocks, as the replay streams.
      w.write_lines(0, 2, std::span<const float>(v.data(), 2 * S * B));
      w.write_lines(2, 3, std::span<const float>(v.data() + 2 * S * B, 3 * S * B));
      w.close();
    }
    CubeReader r(s.path);
    EXPECT_EQ(r.header().interleave, il);
    std::vector<float> back(2 * S * B);
    r.read_lines(3, 2, back);
    for (std::size_t i = 0; i < back.size(); ++i)
      ASSERT_EQ(back[i], v[3 * S * B + i]) << interleave_name(il);
  }
}

TEST(CubeIo, CountsUseGainAndOffsetAndSaturationIsFlagged) {
  const std::string d = temp_dir();
  // 2 lines x 2 samples x 2 bands, BIL uint16: line 0 band 0 = {100, 65535}, band 1 = {200, 300}.
  write_raw<std::uint16_t>(d + "/c.bil", {100, 65535, 200, 300, 1, 2, 3, 4});
  write_file(
      d + "/c.hdr",
      "ENVI\nsamples = 2\nlines = 2\nbands = 2\ndata type = 12\ninterleave = bil\n"
      "wavelength = {8, 10}\ndata gain values = {0.01, 0.02}\ndata offset values = {1, -1}\n");
  CubeReader r(d + "/c.hdr");
  EXPECT_TRUE(r.is_counts());
  std::vector<float> out(8);
  EXPECT_EQ(r.read_lines(0, 2, out), 1u);
  EXPECT_EQ(out[0], static_cast<float>(0.01 * 100 + 1));  // line 0, x 0, band 0
  EXPECT_EQ(out[1], static_cast<float>(0.02 * 200 - 1));  // band 1
  EXPECT_EQ(out[2], FLT_MAX);                             // x 1, band 0: saturated
  EXPECT_EQ(out[3], static_cast<float>(0.02 * 300 - 1));
  std::vector<std::uint16_t> raw(8);
  r.read_counts_bil(0, 2, raw);
  EXPECT_EQ(raw, (std::vector<std::uint16_t>{100, 65535, 200, 300, 1, 2, 3, 4}));
}

std::string open_error(const std::string& path) {
  try {
    CubeReader r(path);
  } catch (const phys::InputError& e) { return e.what(); }
  return "";
}

TEST(CubeIo, RefusesDataThatIsNotWhatTheHeaderSays) {
  const std::string d = temp_dir();
  const std::string hdr =
      "ENVI\nsamples = 4\nlines = 3\nbands = 2\ndata type = 4\ninterleave = bil\nwavelength = {8, "
      "9}\n";
  write_file(d + "/short.hdr", hdr);
  write_raw(d + "/short.bil", std::vector<float>(4 * 2 * 2 + 3));  // 2 lines and 3 samples
  EXPECT_EQ(open_error(d + "/short.bil"), d + "/short.bil: 76 bytes, but " + d +
                                              "/short.hdr (samples 4 x lines 3 x bands 2 x 4 "
                                              "bytes (float32)) needs 96 bytes; the data ends "
                                              "inside line 2 (0-based), at byte offset 76");
  write_file(d + "/long.hdr", hdr);
  write_raw(d + "/long.bil", std::vector<float>(4 * 2 * 4));
  EXPECT_EQ(
      open_error(d + "/long.bil"),
      d + "/long.bil: 128 bytes, but " + d +
          "/long.hdr (samples 4 x lines 3 x bands 2 x 4 "
          "bytes (float32)) needs 96 bytes; the file is 32 bytes longer (is the header's 'lines' "
          "out of date?)");
  write_file(d + "/byte.hdr",
             "ENVI\nsamples = 4\nlines = 1\nbands = 1\ndata type = 1\ninterleave = bsq\nwavelength "
             "= {8}\n");
  write_raw(d + "/byte.bil", std::vector<std::uint8_t>(4));
  EXPECT_EQ(open_error(d + "/byte.bil"),
            d + "/byte.hdr:5: data type 1 (uint8) is not a cube format this harness reads (16-bit "
                "counts: 2, 12; float radiance: 4, 5)");
  write_file(d + "/nogain.hdr",
             "ENVI\nsamples = 1\nlines = 1\nbands = 1\ndata type = 12\ninterleave = "
             "bil\nwavelength = {8}\n");
  write_raw(d + "/nogain.bil", std::vector<std::uint16_t>(1));
  EXPECT_EQ(open_error(d + "/nogain.bil"),
            d + "/nogain.hdr: the cube holds uint16 counts but no 'data gain values' (and 'data "
                "offset values') to convert them to radiance");
  EXPECT_EQ(open_error(d + "/missing.bil"),
            d + "/missing.bil: no ENVI header beside it (looked for " + d + "/missing.hdr and " +
                d + "/missing.bil.hdr)");
}

}  // namespace
}  // namespace brdf::host
