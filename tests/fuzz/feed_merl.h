#pragma once
// Fuzz feed: MERL binary BRDF files (lut/fit/merl.h), through the path-only reader (an in-memory
// file). Accepted files are then looked up at fixed directions and sampled in plane as
// `brdf fit --merl` does. Property: write_merl_binary writes back the same bytes.
#include <array>
#include <string>
#include <vector>

#include "lut/fit/merl.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline Outcome feed_merl(Bytes data) {
  MemFile file;
  file.assign(data);
  fit::MerlBrdf b;
  try {
    b = fit::read_merl_binary(file.path());
  } catch (const phys::InputError&) { return Outcome::kRejected; }
  if (b.stored.size() != 3 * b.channel_size()) property_failed("merl: stored size != 3 channels");
  const std::array<phys::Vec3, 3> dirs = {phys::Vec3{0, 0, 1},
                                          phys::Vec3{0.5, 0, 0.8660254037844386},
                                          phys::Vec3{-0.6, 0.1, 0.7937253933193772}};
  for (int channel = 0; channel < 3; ++channel)
    for (const auto& wi : dirs)
      for (const auto& ws : dirs) (void)fit::merl_lookup(b, channel, wi, ws);
  (void)fit::merl_in_plane_samples(b, 0, 0.61, {0.0, 40.0, 80.0}, 10.0, 89.0);

  MemFile copy;
  fit::write_merl_binary(b, copy.path());
  const std::vector<std::uint8_t> written = copy.contents();
  if (written.size() != data.size() || !std::equal(written.begin(), written.end(), data.begin()))
    property_failed("merl: write_merl_binary(read_merl_binary(x)) != x");
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
