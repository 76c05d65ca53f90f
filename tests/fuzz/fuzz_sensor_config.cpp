// libFuzzer target: the brdf-sensor configuration file (firmware/app/options.h).
// The feed (tests/fuzz/feed_sensor_config.h) is shared with the regression suite (tests/fuzz_regressions).
#include <cstddef>
#include <cstdint>

#include "tests/fuzz/feed_sensor_config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  (void)brdf::fuzz::feed_sensor_config(brdf::fuzz::Bytes(data, size));
  return 0;
}
