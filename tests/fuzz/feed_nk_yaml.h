#pragma once
// Fuzz feed: refractiveindex.info material files (lut/io/nk_yaml.h). An accepted file's index is
// evaluated at its range ends, its middle and outside it (the documented refusal).
// Property: inside the range n and kappa are finite and kappa >= 0.
#include <cmath>
#include <string>

#include "lut/io/nk_yaml.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline Outcome feed_nk_yaml(Bytes data) {
  io::NkFile f;
  try {
    f = io::parse_nk_yaml(as_text(data), "fuzz.yml");
  } catch (const phys::InputError&) { return Outcome::kRejected; }
  const double lo = f.index.min_wavelength_um(), hi = f.index.max_wavelength_um();
  for (double w : {lo, hi, 0.5 * (lo + hi), 10.0, 0.0, -1.0}) {
    try {
      const auto nk = f.index.at(w);
      if (!std::isfinite(nk.real()) || !std::isfinite(nk.imag()) || nk.imag() < 0)
        property_failed("nk: index not finite or kappa < 0", std::to_string(w));
    } catch (const phys::InputError&) {
      // Outside the data range: the documented refusal.
    }
  }
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
