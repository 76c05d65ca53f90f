#pragma once
// Spectral interpolation of a BRDF known at a few wavelengths (seed section 3.7):
//
//   eq 92 (DHR scaling from the nearest known wavelength lambda_0):
//     f(w_i, w_s, lambda) = rho(w_i, lambda) / rho(w_i, lambda_0) * f(w_i, w_s, lambda_0)
//   eq 93 (linear interpolation between lambda_k < lambda < lambda_j, DHR-normalized at w_i'):
//     f(lambda) = rho(w_i', lambda) [ (lambda_j - lambda) / (lambda_j - lambda_k)
//                                       * f(lambda_k) / rho(w_i', lambda_k)
//                                   + (lambda - lambda_k) / (lambda_j - lambda_k)
//                                       * f(lambda_j) / rho(w_i', lambda_j) ]
//     with w_i' "fixed" at theta_i' = 20 deg, phi_i' = 0 (the NEF convention), or "variable"
//     w_i' = w_i.
//
// rho is the directional-hemispherical reflectance (DHR, eq 28). Two DHRs enter: that of the
// known BRDF at the known wavelengths (from its integral, reflectance.h), and the target
// DHR spectrum rho(w_i, lambda) at any wavelength (typically measured, as the NEF database's
// DHR from 0.4 to 12 um). Both schemes are exact for a BRDF whose angular shape does not
// change with wavelength (f = a(lambda) g(w_i, w_s)) when the target DHR is its own.
//
// Conventions: local surface frame, phi_i = 0 for isotropic materials; angles in radians;
// wavelengths in micrometres; BRDF in 1/sr.
#include <functional>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "lut/physics/reflectance.h"

namespace brdf::phys {

// eq 92 on values. A zero DHR at lambda_0 means the BRDF is zero everywhere there (f >= 0);
// the result is then 0.
double eq92_scaled_brdf(double brdf_at_lambda0, double dhr_at_lambda, double dhr_at_lambda0);

// eq 93 on values (lambda_k < lambda_j; lambda outside [lambda_k, lambda_j] extrapolates).
// A zero reference DHR makes its term 0, for the same reason as in eq92_scaled_brdf.
double eq93_interpolated_brdf(double wavelength_um, double lambda_k_um, double brdf_k,
                              double dhr_ref_k, double lambda_j_um, double brdf_j, double dhr_ref_j,
                              double dhr_ref_target);

enum class ReferenceIncidence { fixed, variable };

struct Eq93Reference {
  ReferenceIncidence mode = ReferenceIncidence::fixed;
  double theta_i_rad = 20.0 * kDegToRad;  // used by "fixed"
  double phi_i_rad = 0.0;                 // used by "fixed"
};

// A BRDF that can be evaluated at the known wavelengths, f(geometry, wavelength_um) in 1/sr.
using BrdfAtWavelength = std::function<double(const ScatterGeometry&, double wavelength_um)>;
// A DHR spectrum rho(theta_i, phi_i, wavelength_um), unitless.
using DhrSpectrum =
    std::function<double(double theta_i_rad, double phi_i_rad, double wavelength_um)>;

class SpectralInterpolator {
 public:
  // known_brdf / known_dhr are called only at known_wavelengths_um (strictly increasing,
  // positive; at least one, two for eq 93); target_dhr at the requested wavelength. For the
  // fixed reference incidence the reference DHRs at the known wavelengths are computed once
  // here. Throws InputError for an empty, unsorted or non-positive wavelength list.
  SpectralInterpolator(BrdfAtWavelength known_brdf, DhrSpectrum known_dhr,
                       std::vector<double> known_wavelengths_um, DhrSpectrum target_dhr,
                       Eq93Reference reference = {});

  // From a model evaluated at the known wavelengths; its DHRs come from dhr() (reflectance.h)
  // with the given options. The model must outlive the interpolator.
  static SpectralInterpolator from_model(const BrdfModel& model,
                                         std::vector<double> known_wavelengths_um,
                                         DhrSpectrum target_dhr, Eq93Reference reference = {},
                                         ReflectanceOptions options = {});

  // eq 92 from the nearest known wavelength (on a tie, the shorter). Any wavelength > 0.
  // Costs two DHR evaluations at w_i (known and target).
  double eq92(const ScatterGeometry& geometry, double wavelength_um) const;

  // eq 93 between the two known wavelengths that bracket lambda. InputError outside
  // [first, last] known wavelength (eq 93 interpolates; use eq 92 there) or with fewer than two.
  double eq93(const ScatterGeometry& geometry, double wavelength_um) const;

  const std::vector<double>& known_wavelengths_um() const { return wavelengths_; }
  const Eq93Reference& reference() const { return reference_; }

 private:
  BrdfAtWavelength brdf_;
  DhrSpectrum known_dhr_;
  std::vector<double> wavelengths_;
  DhrSpectrum target_dhr_;
  Eq93Reference reference_;
  std::vector<double> fixed_reference_dhr_;  // rho(w_i', lambda_k) when mode == fixed
};

}  // namespace brdf::phys
