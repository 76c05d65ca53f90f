#pragma once
// Fuzz feed: `brdf scene` files (lut/io/scene_toml.h), inline [material] tables or model files
// relative to tests/fuzz/data.
#include <string>

#include "lut/io/scene_toml.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline Outcome feed_scene_toml(Bytes data) {
  try {
    (void)io::parse_scene_toml(as_text(data), "fuzz.toml", data_dir());
  } catch (const phys::InputError&) { return Outcome::kRejected; }
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
