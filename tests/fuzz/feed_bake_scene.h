#pragma once
// Fuzz feed: `brdf bake` scene files (lut/bake/scene.h): sensor bands (grid, list or an ENVI
// header), sun, view, terrain, atmosphere, budgets and materials (model files relative to
// tests/fuzz/data). Properties of an accepted scene: per-band vectors have one value per band,
// ranges are ordered, at least one material.
#include <string>

#include "lut/bake/scene.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline Outcome feed_bake_scene(Bytes data) {
  bake::Scene s;
  try {
    s = bake::parse_scene(as_text(data), "fuzz.toml", data_dir());
  } catch (const phys::InputError&) { return Outcome::kRejected; }
  const std::size_t n = s.bands.size();
  if (n == 0) property_failed("accepted scene has no bands");
  if (s.transmission.size() != n || s.path_radiance.size() != n)
    property_failed("accepted scene: transmission/path_radiance not one value per band");
  if (!s.downwelling.empty() && s.downwelling.size() != n)
    property_failed("accepted scene: downwelling not one value per band");
  if (!s.solar_irradiance.empty() && s.solar_irradiance.size() != n)
    property_failed("accepted scene: solar_irradiance not one value per band");
  if (!(s.sun.zenith_min_deg <= s.sun.zenith_max_deg))
    property_failed("accepted scene: sun zenith range is not ordered");
  if (!(s.object_T_lo_K <= s.object_T_hi_K) || !(s.table_T_lo_K <= s.table_T_hi_K))
    property_failed("accepted scene: temperature range is not ordered");
  if (s.materials.empty()) property_failed("accepted scene has no material");
  for (const auto& m : s.materials)
    if (m.model == nullptr) property_failed("accepted scene: material without a model", m.name);
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
