// libFuzzer target: spectral atmosphere files (lut/io/atmosphere_csv.h) and their band integrals.
// The feed (tests/fuzz/feed_atmosphere_csv.h) is shared with the regression suite.
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/feed_atmosphere_csv.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)brdf::fuzz::feed_atmosphere_csv(brdf::fuzz::Bytes(data, size));
  return 0;
}
