#pragma once
// Fuzz feed: `brdf fit` spec files (lut/fit/fit_spec.h): a model file with [param.NAME] tables,
// read (parse_fit_spec: syntax, keys) and then planned on a small fixed measurement set the way
// `brdf fit` plans it before solving (make_fit_problem: parameter names, laws, starts and
// bounds, e.g. min > max). Both refuse with phys::InputError; no solver runs.
#include <string>
#include <vector>

#include "lut/fit/fit_spec.h"
#include "lut/fit/measurements.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

// Three LWIR wavelengths (a table or power law has nodes to span), two geometries each.
inline const std::vector<fit::Measurement>& fit_spec_data() {
  static const std::vector<fit::Measurement> data = [] {
    std::vector<fit::Measurement> d;
    for (double w : {8.0, 10.0, 12.0})
      for (double ts : {20.0, 50.0}) {
        fit::Measurement m;
        m.wavelength_um = w;
        m.theta_i_deg = 30.0;
        m.theta_s_deg = ts;
        m.phi_s_deg = 180.0;
        m.brdf_per_sr = 0.05;
        d.push_back(m);
      }
    return d;
  }();
  return data;
}

inline Outcome feed_fit_spec(Bytes data) {
  try {
    const fit::FitSpec spec = fit::parse_fit_spec(as_text(data), "fuzz.toml", data_dir());
    (void)fit::make_fit_problem(spec, fit_spec_data());
  } catch (const phys::InputError&) { return Outcome::kRejected; }
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
