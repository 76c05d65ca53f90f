#pragma once
// Fuzz feed: a recorded cube as the host harness opens it (host/cube_io.h CubeReader): the input
// is the ENVI header; the data file beside it has the size the header asks for when that is at
// most 256 KiB (a cube GDAL then opens and reads: its first lines are read back), otherwise a
// fixed 100 bytes (the size check and its message). Both files live in a private temporary
// directory removed at exit.
#include <stdlib.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "host/cube_io.h"
#include "host/envi_header.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

class TempDir {
 public:
  TempDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "brdf-fuzz-XXXXXX").string();
    if (::mkdtemp(pattern.data()) == nullptr) {
      std::perror("mkdtemp");
      std::abort();
    }
    path_ = pattern;
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const std::string& path() const { return path_; }

 private:
  std::string path_;
};

inline void write_file(const std::string& path, const char* data, std::size_t size) {
  std::ofstream f(path, std::ios::binary | std::ios::trunc);
  f.write(data, static_cast<std::streamsize>(size));
  if (!f) property_failed("envi_cube: cannot write the temporary file", path);
}

inline Outcome feed_envi_cube(Bytes data) {
  static const TempDir dir;
  const std::string text = as_text(data);
  const std::string hdr = dir.path() + "/cube.hdr", raw = dir.path() + "/cube";
  // The data size the header asks for, if it parses at all (the reader re-parses it).
  std::uint64_t size = 100;
  try {
    const host::EnviHeader h = host::parse_envi_header(text, "fuzz.hdr");
    const std::uint64_t need = h.header_offset + h.data_bytes();
    if (need <= (std::uint64_t{1} << 18)) size = need;
  } catch (const phys::InputError&) {
    // The reader below refuses it with the same error.
  }
  write_file(hdr, text.data(), text.size());
  const std::vector<char> zeros(static_cast<std::size_t>(size), '\0');
  write_file(raw, zeros.data(), zeros.size());
  try {
    host::CubeReader cube(hdr);
    const std::size_t lines = cube.lines() < 2 ? cube.lines() : 2;
    // A block of at most 2^20 samples (the data file holds at most 2^18 bytes; a larger block
    // means the header's sizes overflowed the size check, which the reader must have refused).
    std::size_t block = 0;
    if (__builtin_mul_overflow(lines, cube.samples(), &block) ||
        __builtin_mul_overflow(block, cube.bands(), &block) || block > (std::size_t{1} << 20))
      property_failed("envi_cube: the reader accepted a cube larger than its data file");
    std::vector<float> out(block);
    (void)cube.read_lines(0, lines, out);
    if (cube.is_counts()) {
      std::vector<std::uint16_t> counts(block);
      cube.read_counts_bil(0, lines, counts);
    }
  } catch (const phys::InputError&) { return Outcome::kRejected; }
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
