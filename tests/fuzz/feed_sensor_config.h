#pragma once
// Fuzz feed: the configuration file of `brdf-sensor` (firmware/app/options.h), read through
// --config as the board does, then every option read back as text, integer, real and switch as
// the program would (each refusal is a UsageError).
#include <climits>
#include <string>
#include <vector>

#include "firmware/app/options.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline Outcome feed_sensor_config(Bytes data) {
  MemFile file;
  file.assign(data);
  std::string arg0 = "brdf-sensor", arg1 = "--config", arg2 = file.path();
  char* argv[] = {arg0.data(), arg1.data(), arg2.data(), nullptr};
  fw::Options o;
  try {
    o.parse(3, argv);
  } catch (const fw::UsageError&) { return Outcome::kRejected; }
  for (const fw::OptionSpec& s : fw::Options::specs()) {
    const std::string name = s.name;
    try {
      (void)o.text(name);
    } catch (const fw::UsageError&) {
      // No value and no default: documented.
    }
    try {
      (void)o.integer(name, LLONG_MIN, LLONG_MAX);
    } catch (const fw::UsageError&) {
      // Not an integer: documented.
    }
    try {
      (void)o.real(name, -1e300, 1e300);
    } catch (const fw::UsageError&) {
      // Not a number: documented.
    }
    if (s.is_switch) {
      try {
        (void)o.on(name);
      } catch (const fw::UsageError&) {
        // Not on/off: documented.
      }
    }
  }
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
