#include "lut/physics/fresnel.h"

#include <algorithm>
#include <cmath>

namespace brdf::phys {

namespace {

// sqrt(n~^2 - sin^2) on the decaying branch (see header), from n~^2 - 1 (accurate: see
// fresnel_amplitudes) and cos^2: n~^2 - sin^2 = (n~^2 - 1) + cos^2 does not cancel near index
// matching, so w^2 agrees with the rationalized numerators below to rounding.
std::complex<double> transmitted_cosine_factor(double cos_theta, std::complex<double> n2m1) {
  std::complex<double> a = n2m1 + cos_theta * cos_theta;
  // n~^2 has Im = 2 n kappa >= 0 for n, kappa >= 0; a -0.0 imaginary part from rounding would
  // flip the principal square root to the growing branch.
  if (a.imag() == 0.0) a = {a.real(), 0.0};
  std::complex<double> w = std::sqrt(a);
  if (w.imag() < 0.0) w = -w;
  return w;
}

}  // namespace

FresnelAmplitudes fresnel_amplitudes(double cos_theta, std::complex<double> index) {
  const double c = std::clamp(cos_theta, 0.0, 1.0);
  // n~^2 - 1 as (n~ - 1)(n~ + 1): exact to rounding also near index matching (n~ -> 1, e.g. a
  // dielectric at its Christiansen wavelength), where n~^2 - 1 would cancel.
  const std::complex<double> n2m1 = (index - 1.0) * (index + 1.0);
  const std::complex<double> w = transmitted_cosine_factor(c, n2m1);
  const std::complex<double> n2 = index * index;
  const std::complex<double> n2c = n2 * c;
  FresnelAmplitudes r;
  // eq 20, r_s = (c - w) / (c + w), with the numerator rationalized: c^2 - w^2 = 1 - n~^2
  // (c^2 + sin^2 = 1), so r_s = (1 - n~^2) / (c + w)^2. The literal numerator cancels as
  // n~ -> 1 (c - w -> 0) and loses 1e-16 / |n~ - 1| of relative accuracy; this form keeps it.
  const std::complex<double> cw = c + w;
  r.r_s = -n2m1 / (cw * cw);
  // eq 19 (multiplied through by n~): (n~^2 c - w) / (n~^2 c + w), rationalized the same way:
  // n~^4 c^2 - w^2 = (n~^2 - 1)((n~^2 + 1) c^2 - 1). Zero at Brewster's angle
  // ((n~^2 + 1) c^2 = 1, real n~) and at index matching, both without cancellation of the
  // (n~^2 - 1) factor.
  const std::complex<double> pw = n2c + w;
  r.r_p = n2m1 * ((n2 + 1.0) * (c * c) - 1.0) / (pw * pw);
  return r;
}

double fresnel_unpolarized(double cos_theta, std::complex<double> index) {
  const FresnelAmplitudes r = fresnel_amplitudes(cos_theta, index);
  // eqs 21-22
  return 0.5 * (std::norm(r.r_s) + std::norm(r.r_p));
}

double fresnel_schlick(double cos_theta, double R0) {
  const double x = 1.0 - std::clamp(cos_theta, 0.0, 1.0);
  const double x2 = x * x;
  // eq 39
  return R0 + (1.0 - R0) * x2 * x2 * x;
}

double sandford_robertson_inv_Gs(double b, SandfordRobertsonNormalization norm) {
  if (b <= 0.0) return 1.0;
  const double a = (1.0 - b) * (1.0 + b);  // 1 - b^2 without cancellation near b = 1
  double denom;                            // 1 - b^2 + 2 b^2 ln b
  if (a < 1e-3) {
    // 2 b^2 ln b = (1-a) ln(1-a) = -a + a^2/2 + a^3/6 + a^4/12 + ... (series of (1-a)ln(1-a))
    denom = a * a * (0.5 + a * (1.0 / 6.0 + a * (1.0 / 12.0 + a / 20.0)));
  } else {
    denom = a + 2.0 * b * b * std::log(b);
  }
  const double num = (norm == SandfordRobertsonNormalization::kEnergyConserving)
                         ? a * a
                         : (1.0 - b) * (1.0 - b) * (1.0 + b);
  return num / denom;
}

double fresnel_sandford_robertson(double cos_theta, double b, SandfordRobertsonNormalization norm) {
  const double c = std::clamp(cos_theta, 0.0, 1.0);
  const double c2 = c * c;
  const double s2 = (1.0 - c) * (1.0 + c);
  const double den = c2 + b * b * s2;
  // eq 40, g_s = 1/(1 + b^2 tan^2) = cos^2/(cos^2 + b^2 sin^2)
  const double gs = den > 0.0 ? c2 / den : 1.0;  // den = 0 only for b = 0 at 90 deg: g_s = 1
  return gs * sandford_robertson_inv_Gs(b, norm);
}

}  // namespace brdf::phys
