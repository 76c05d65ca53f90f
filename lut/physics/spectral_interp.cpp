#include "lut/physics/spectral_interp.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <tuple>
#include <utility>

#include "lut/physics/errors.h"

namespace brdf::phys {

namespace {

// Incidence angles of a geometry (phi_i = 0 when w_i is the normal).
std::pair<double, double> incidence_angles(const ScatterGeometry& g) {
  const double theta = std::atan2(g.sin_theta_i, g.cos_theta_i);
  const double phi = g.sin_theta_i > 0.0 ? std::atan2(g.wi.y, g.wi.x) : 0.0;
  return {theta, phi};
}

void check_wavelength(double wavelength_um) {
  if (!(wavelength_um > 0.0) || std::isinf(wavelength_um)) {
    std::ostringstream os;
    os << "spectral interpolation: wavelength " << wavelength_um << " um must be positive";
    throw InputError(os.str());
  }
}

// f / rho with the zero-DHR guard: rho = 0 means f = 0 everywhere at that wavelength.
double normalized_brdf(double brdf, double dhr) { return dhr > 0.0 ? brdf / dhr : 0.0; }

}  // namespace

double eq92_scaled_brdf(double brdf_at_lambda0, double dhr_at_lambda, double dhr_at_lambda0) {
  // eq 92
  return dhr_at_lambda * normalized_brdf(brdf_at_lambda0, dhr_at_lambda0);
}

double eq93_interpolated_brdf(double wavelength_um, double lambda_k_um, double brdf_k,
                              double dhr_ref_k, double lambda_j_um, double brdf_j, double dhr_ref_j,
                              double dhr_ref_target) {
  const double span = lambda_j_um - lambda_k_um;
  const double w_k = (lambda_j_um - wavelength_um) / span;
  const double w_j = (wavelength_um - lambda_k_um) / span;
  // eq 93
  return dhr_ref_target *
         (w_k * normalized_brdf(brdf_k, dhr_ref_k) + w_j * normalized_brdf(brdf_j, dhr_ref_j));
}

SpectralInterpolator::SpectralInterpolator(BrdfAtWavelength known_brdf, DhrSpectrum known_dhr,
                                           std::vector<double> known_wavelengths_um,
                                           DhrSpectrum target_dhr, Eq93Reference reference)
    : brdf_(std::move(known_brdf)),
      known_dhr_(std::move(known_dhr)),
      wavelengths_(std::move(known_wavelengths_um)),
      target_dhr_(std::move(target_dhr)),
      reference_(reference) {
  if (wavelengths_.empty()) throw InputError("spectral interpolation: no known wavelengths");
  for (std::size_t k = 0; k < wavelengths_.size(); ++k) {
    check_wavelength(wavelengths_[k]);
    if (k > 0 && !(wavelengths_[k] > wavelengths_[k - 1])) {
      std::ostringstream os;
      os << "spectral interpolation: known wavelengths must be strictly increasing ("
         << wavelengths_[k - 1] << " um then " << wavelengths_[k] << " um)";
      throw InputError(os.str());
    }
  }
  if (!brdf_ || !known_dhr_ || !target_dhr_)
    throw InputError("spectral interpolation: BRDF and DHR functions must be given");
  if (reference_.mode == ReferenceIncidence::fixed) {
    if (!(reference_.theta_i_rad >= 0.0 && reference_.theta_i_rad <= kPi / 2) ||
        !std::isfinite(reference_.phi_i_rad))
      throw InputError("spectral interpolation: fixed reference theta_i' must be in [0, 90] deg");
    for (double l : wavelengths_)
      fixed_reference_dhr_.push_back(known_dhr_(reference_.theta_i_rad, reference_.phi_i_rad, l));
  }
}

SpectralInterpolator SpectralInterpolator::from_model(const BrdfModel& model,
                                                      std::vector<double> known_wavelengths_um,
                                                      DhrSpectrum target_dhr,
                                                      Eq93Reference reference,
                                                      ReflectanceOptions options) {
  const BrdfModel* m = &model;
  return SpectralInterpolator([m](const ScatterGeometry& g, double l) { return m->eval(g, l); },
                              [m, options](double theta, double phi, double l) {
                                return dhr(*m, theta, phi, l, options).value;
                              },
                              std::move(known_wavelengths_um), std::move(target_dhr), reference);
}

double SpectralInterpolator::eq92(const ScatterGeometry& g, double wavelength_um) const {
  check_wavelength(wavelength_um);
  // Nearest known wavelength; on a tie the shorter one (the first found).
  std::size_t best = 0;
  for (std::size_t k = 1; k < wavelengths_.size(); ++k)
    if (std::fabs(wavelengths_[k] - wavelength_um) < std::fabs(wavelengths_[best] - wavelength_um))
      best = k;
  const double lambda0 = wavelengths_[best];
  const auto [theta_i, phi_i] = incidence_angles(g);
  return eq92_scaled_brdf(brdf_(g, lambda0), target_dhr_(theta_i, phi_i, wavelength_um),
                          known_dhr_(theta_i, phi_i, lambda0));
}

double SpectralInterpolator::eq93(const ScatterGeometry& g, double wavelength_um) const {
  check_wavelength(wavelength_um);
  if (wavelengths_.size() < 2)
    throw InputError("spectral interpolation: eq 93 needs at least two known wavelengths");
  if (wavelength_um < wavelengths_.front() || wavelength_um > wavelengths_.back()) {
    std::ostringstream os;
    os << "spectral interpolation: eq 93 interpolates; " << wavelength_um
       << " um is outside the known range [" << wavelengths_.front() << ", " << wavelengths_.back()
       << "] um (use eq 92 there)";
    throw InputError(os.str());
  }
  // Bracketing pair lambda_k <= lambda <= lambda_j (the last interval includes its end).
  std::size_t k = static_cast<std::size_t>(
      std::upper_bound(wavelengths_.begin(), wavelengths_.end(), wavelength_um) -
      wavelengths_.begin());
  k = std::min(k, wavelengths_.size() - 1);
  const std::size_t j = k;
  k = j - 1;
  const double lk = wavelengths_[k], lj = wavelengths_[j];

  double theta_ref = reference_.theta_i_rad, phi_ref = reference_.phi_i_rad;
  double rho_k = 0.0, rho_j = 0.0;
  if (reference_.mode == ReferenceIncidence::fixed) {
    rho_k = fixed_reference_dhr_[k];
    rho_j = fixed_reference_dhr_[j];
  } else {
    std::tie(theta_ref, phi_ref) = incidence_angles(g);
    rho_k = known_dhr_(theta_ref, phi_ref, lk);
    rho_j = known_dhr_(theta_ref, phi_ref, lj);
  }
  return eq93_interpolated_brdf(wavelength_um, lk, brdf_(g, lk), rho_k, lj, brdf_(g, lj), rho_j,
                                target_dhr_(theta_ref, phi_ref, wavelength_um));
}

}  // namespace brdf::phys
