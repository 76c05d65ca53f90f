#pragma once
// Fuzz feed: spectral atmosphere files (lut/io/atmosphere_csv.h), then the band quadrature of a
// band in the middle of the accepted file's range (lut/io/atmosphere_bands.h), as a scene does.
// Properties of an accepted file: one value per sample in every column, the axis strictly
// increasing and positive, transmission in [0, 1], radiances >= 0; the band's weights sum to 1
// and its integrals are finite and >= 0.
#include <cmath>
#include <string>

#include "lut/io/atmosphere_bands.h"
#include "lut/io/atmosphere_csv.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline Outcome feed_atmosphere_csv(Bytes data) {
  io::AtmosphereSpectrum s;
  try {
    s = io::parse_atmosphere_csv(as_text(data), "fuzz.csv");
  } catch (const phys::InputError&) { return Outcome::kRejected; }
  const std::size_t n = s.size();
  if (n < 2 || s.tau.size() != n || s.path.values.size() != n || s.down.values.size() != n ||
      s.line.size() != n || (s.sun.present() && s.sun.values.size() != n))
    property_failed("atmosphere csv: columns of different lengths");
  for (std::size_t i = 0; i < n; ++i) {
    if (!(s.x[i] > 0) || (i > 0 && !(s.x[i] > s.x[i - 1])))
      property_failed("atmosphere csv: axis not positive and increasing");
    if (!(s.tau[i] >= 0 && s.tau[i] <= 1)) property_failed("atmosphere csv: tau outside [0, 1]");
    if (!(s.path.values[i] >= 0) || !(s.down.values[i] >= 0))
      property_failed("atmosphere csv: negative radiance accepted");
  }
  const double lo = s.lambda_lo_um(), hi = s.lambda_hi_um();
  const phys::SpectralBand band{0.5 * (lo + hi), (hi - lo) / 8.0};
  if (!(band.center_um - 3 * band.fwhm_um > 0) || !std::isfinite(band.fwhm_um))
    return Outcome::kAccepted;
  try {
    const io::BandQuadrature q = io::band_quadrature(s, band, 0);
    double sum = 0;
    for (const double w : q.weight) sum += w;
    if (!(std::fabs(sum - 1) < 1e-9)) property_failed("atmosphere band: weights do not sum to 1");
    for (const double v : {q.path_radiance(), q.tau_downwelling(), q.tau_planck(300.0)})
      if (!(v >= 0) || !std::isfinite(v)) property_failed("atmosphere band: integral not finite");
  } catch (const phys::InputError&) {
    // A band the file does not cover (rounding at the ends): the documented refusal.
  }
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
