#pragma once
// Fuzz feed: measured BRDF samples for `brdf fit` (lut/fit/measurements.h). Properties of an
// accepted file: every good row satisfies the documented row rules, and writing the good rows
// (17 significant digits) and reading them back gives the same rows bit for bit.
#include <cmath>
#include <cstring>
#include <sstream>
#include <string>

#include "lut/fit/measurements.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

inline Outcome feed_measurements_csv(Bytes data) {
  fit::MeasurementSet set;
  try {
    set = fit::parse_measurements_csv(as_text(data), "fuzz.csv");
  } catch (const phys::InputError&) { return Outcome::kRejected; }
  (void)fit::describe_bad_rows(set, 5);
  (void)fit::distinct_wavelengths(set.rows);
  for (const fit::Measurement& m : set.rows) {
    const bool finite = std::isfinite(m.wavelength_um) && std::isfinite(m.theta_i_deg) &&
                        std::isfinite(m.phi_i_deg) && std::isfinite(m.theta_s_deg) &&
                        std::isfinite(m.phi_s_deg) && std::isfinite(m.brdf_per_sr);
    if (!finite || !(m.wavelength_um > 0) || !(m.theta_i_deg >= 0 && m.theta_i_deg < 90) ||
        !(m.theta_s_deg >= 0 && m.theta_s_deg < 90) || !(m.brdf_per_sr >= 0) ||
        (set.has_sigma && !(m.sigma_per_sr > 0 && std::isfinite(m.sigma_per_sr))))
      property_failed("measurements: a good row breaks the row rules", std::to_string(m.line));
    (void)fit::signed_in_plane_theta_s_deg(m);
  }
  std::ostringstream out;
  fit::write_measurements_csv(out, set.rows, set.has_sigma, {"round trip"});
  fit::MeasurementSet back;
  try {
    back = fit::parse_measurements_csv(out.str(), "fuzz-rewritten.csv");
  } catch (const phys::InputError& e) {
    property_failed("measurements: the written rows are refused", e.what());
  }
  if (!back.bad.empty() || back.rows.size() != set.rows.size() || back.has_sigma != set.has_sigma)
    property_failed("measurements: the written rows read back differently", out.str());
  for (std::size_t i = 0; i < set.rows.size(); ++i) {
    const fit::Measurement &a = set.rows[i], &b = back.rows[i];
    if (!same_bits(a.wavelength_um, b.wavelength_um) || !same_bits(a.theta_i_deg, b.theta_i_deg) ||
        !same_bits(a.phi_i_deg, b.phi_i_deg) || !same_bits(a.theta_s_deg, b.theta_s_deg) ||
        !same_bits(a.phi_s_deg, b.phi_s_deg) || !same_bits(a.brdf_per_sr, b.brdf_per_sr) ||
        (set.has_sigma && !same_bits(a.sigma_per_sr, b.sigma_per_sr)))
      property_failed("measurements: a row does not round-trip exactly", std::to_string(a.line));
  }
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
