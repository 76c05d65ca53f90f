// libFuzzer target: correction files (lut/format, lut/runtime, firmware/pipeline/lut_holder.h).
// The feed (tests/fuzz/feed_lut_file.h) is shared with the regression suite (tests/fuzz_regressions).
//
// Every byte of a valid file is under a CRC-32, so a plain byte mutation is almost always caught
// by the container's checksums and never reaches load_table. The custom mutator below therefore
// repairs, after libFuzzer's mutation, the checksums and the file length of 7 mutants in 8
// (header CRC, directory CRC, each in-bounds section's CRC, file_bytes): those exercise the table
// reader and the kernel; the eighth keeps its broken checksums for the container's own checks.
#include <cstddef>
#include <cstdint>
#include <span>

#include "lut/format/bytes.h"
#include "lut/format/crc32.h"
#include "tests/fuzz/feed_lut_file.h"

extern "C" std::size_t LLVMFuzzerMutate(std::uint8_t* data, std::size_t size, std::size_t max_size);

namespace {

void repair_checksums(std::uint8_t* data, std::size_t size) {
  using brdf::lut::crc32;
  using brdf::lut::load_le;
  using brdf::lut::store_le;
  constexpr std::size_t kHeader = brdf::lut::kHeaderBytes, kEntry = brdf::lut::kDirectoryEntryBytes;
  if (size < kHeader) return;
  const std::span<const std::uint8_t> all(data, size);
  store_le(data + 16, static_cast<std::uint64_t>(size));
  const std::uint64_t count = load_le<std::uint32_t>(data + 24);
  const std::uint64_t fit = (size - kHeader) / kEntry;
  const std::uint64_t entries = count < fit ? count : fit;
  for (std::uint64_t i = 0; i < entries; ++i) {
    std::uint8_t* e = data + kHeader + kEntry * i;
    const auto offset = load_le<std::uint64_t>(e + 24);
    const auto bytes = load_le<std::uint64_t>(e + 32);
    if (offset <= size && bytes <= size - offset)
      store_le(e + 40, crc32(all.subspan(static_cast<std::size_t>(offset),
                                         static_cast<std::size_t>(bytes))));
  }
  if (count <= fit)
    store_le(data + 28, crc32(all.subspan(kHeader, static_cast<std::size_t>(kEntry * count))));
  store_le(data + 60, crc32(all.first(60)));
}

}  // namespace

extern "C" std::size_t LLVMFuzzerCustomMutator(std::uint8_t* data, std::size_t size,
                                               std::size_t max_size, unsigned int seed) {
  size = LLVMFuzzerMutate(data, size, max_size);
  if (seed % 8 != 0) repair_checksums(data, size);
  return size;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)brdf::fuzz::feed_lut_file(brdf::fuzz::Bytes(data, size));
  return 0;
}
