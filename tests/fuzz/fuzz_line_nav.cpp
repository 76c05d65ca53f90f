// libFuzzer target: replay navigation files (host/flight_inputs.h).
// The feed (tests/fuzz/feed_line_nav.h) is shared with the regression suite (tests/fuzz_regressions).
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/feed_line_nav.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)brdf::fuzz::feed_line_nav(brdf::fuzz::Bytes(data, size));
  return 0;
}
