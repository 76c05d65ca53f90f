// libFuzzer target: recorded cubes opened by the host harness (host/cube_io.h CubeReader).
// The feed (tests/fuzz/feed_envi_cube.h) is shared with the regression suite (tests/fuzz_regressions).
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/feed_envi_cube.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)brdf::fuzz::feed_envi_cube(brdf::fuzz::Bytes(data, size));
  return 0;
}
