#include "lut/physics/microfacet.h"

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"

namespace brdf::phys {

namespace {

// log(cos(theta)) from cos and sin without loss at either end: near theta = 0 the cosine
// carries no information about theta^2 beyond rounding, so use log1p(-sin^2)/2 there; near
// 90 deg 1 - sin^2 cancels, so use log(cos) there. Requires cos > 0.
double log_cos(double cos_theta, double sin_theta) {
  if (cos_theta >= 0.5) return 0.5 * std::log1p(-sin_theta * sin_theta);
  return std::log(cos_theta);
}

// tan^2 from cos and sin; +inf when cos^2 underflows (the callers then return exp(-inf) = 0).
double tan_squared(double cos_theta, double sin_theta) {
  const double t = sin_theta / cos_theta;
  return t * t;
}

}  // namespace

// ---------------------------------------------------------------------------------------
// Distributions
// ---------------------------------------------------------------------------------------

double cosine_lobe_D(double cos_theta_h, double sin_theta_h, double k) {
  const double norm = (k + 2.0) / (2.0 * kPi);
  // k = 0 is the uniform lobe; cos^0 = 1 even at cos = 0 (0 * log 0 would be NaN).
  if (k == 0.0) return norm;
  if (cos_theta_h <= 0.0) return 0.0;
  // eq 42
  return norm * std::exp(k * log_cos(cos_theta_h, sin_theta_h));
}

double beckmann_D(double cos_theta_h, double sin_theta_h, double m) {
  // theta_h = 90 deg: exp(-tan^2/m^2) vanishes faster than cos^4; the limit is 0.
  if (cos_theta_h <= 0.0) return 0.0;
  const double t2 = tan_squared(cos_theta_h, sin_theta_h);
  // eq 43 (Beckmann), as exp(-tan^2/m^2 - 4 log cos) / (pi m^2)
  return std::exp(-t2 / (m * m) - 4.0 * log_cos(cos_theta_h, sin_theta_h)) / (kPi * m * m);
}

double gaussian_D(double cos_theta_h, double sin_theta_h, double sigma_g) {
  if (cos_theta_h <= 0.0) return 0.0;  // limit 0, as for eq 43
  const double t2 = tan_squared(cos_theta_h, sin_theta_h);
  const double two_var = 2.0 * sigma_g * sigma_g;
  // eq 44 (Priest Gaussian)
  return std::exp(-t2 / two_var - 4.0 * log_cos(cos_theta_h, sin_theta_h)) / (kPi * two_var);
}

double hyper_cauchy_D(double cos_theta_h, double sin_theta_h, double s, double q) {
  // theta_h = 90 deg needs both directions on the horizon (see header).
  if (cos_theta_h <= 0.0) return 0.0;
  double c = cos_theta_h, sn = sin_theta_h;
  if (c < kHyperCauchyMinCos) {  // overflow guard of cos^(2q-4), see header
    c = kHyperCauchyMinCos;
    sn = 1.0;
  }
  const double a = 2.0 * s * s;  // (s sqrt 2)^2
  // eq 45 (Hyper-Cauchy) rewritten with cos^4 (a + tan^2)^q = a^q cos^(4-2q) (cos^2 + sin^2/a)^q:
  //   D = (q - 1) / (pi a) * cos^(2q-4) * (cos^2 + sin^2/a)^(-q),
  // so the peak (q-1)/(2 pi s^2) is exact and no tan appears.
  const double log_b =
      (c >= 0.5) ? std::log1p(sn * sn * (1.0 / a - 1.0)) : std::log(c * c + sn * sn / a);
  const double log_d =
      std::log(q - 1.0) - std::log(kPi * a) - (4.0 - 2.0 * q) * log_cos(c, sn) - q * log_b;
  return std::exp(log_d);
}

double modified_cauchy_D(double cos_theta_h, double sin_theta_h, double B, double s) {
  if (cos_theta_h <= 0.0) return 0.0;  // limit B cos / sin^2 -> 0
  // eq 46 (modified Cauchy), B / (cos (s^2 + tan^2)) = B cos / (s^2 cos^2 + sin^2)
  return B * cos_theta_h / (s * s * cos_theta_h * cos_theta_h + sin_theta_h * sin_theta_h);
}

BistaticDistribution::BistaticDistribution(std::vector<double> theta_h_rad,
                                           std::vector<double> rho_fs_per_sr, double F0)
    : theta_h_rad_(std::move(theta_h_rad)), rho_fs_per_sr_(std::move(rho_fs_per_sr)), F0_(F0) {
  const std::string who = "bistatic distribution (eq 47): ";
  if (theta_h_rad_.size() < 2 || theta_h_rad_.size() != rho_fs_per_sr_.size())
    throw InputError(who + "needs >= 2 nodes and as many rho_fs values as theta_h values");
  if (!(F0_ > 0.0 && F0_ <= 1.0))
    throw InputError(who + "F(0) = " + std::to_string(F0_) + " is outside (0, 1]");
  if (std::fabs(theta_h_rad_.front()) > 1e-9 || std::fabs(theta_h_rad_.back() - kPi / 2) > 1e-9)
    throw InputError(who + "theta_h must run from 0 to pi/2 rad (the bistatic scan)");
  for (std::size_t i = 0; i < theta_h_rad_.size(); ++i) {
    if (!std::isfinite(rho_fs_per_sr_[i]) || rho_fs_per_sr_[i] < 0.0)
      throw InputError(who + "rho_fs must be finite and >= 0");
    if (i > 0 && !(theta_h_rad_[i] > theta_h_rad_[i - 1]))
      throw InputError(who + "theta_h must be strictly increasing");
  }
}

double BistaticDistribution::D(double theta_h_rad) const {
  const double t = std::clamp(theta_h_rad, theta_h_rad_.front(), theta_h_rad_.back());
  auto it = std::upper_bound(theta_h_rad_.begin(), theta_h_rad_.end(), t);
  std::size_t j = static_cast<std::size_t>(it - theta_h_rad_.begin());
  j = std::clamp<std::size_t>(j, 1, theta_h_rad_.size() - 1);
  const double t0 = theta_h_rad_[j - 1], t1 = theta_h_rad_[j];
  const double w = (t - t0) / (t1 - t0);
  const double rho_fs = (1.0 - w) * rho_fs_per_sr_[j - 1] + w * rho_fs_per_sr_[j];
  const double c = std::cos(t);
  // eq 47 (bistatic scan)
  return 4.0 * rho_fs * c * c / F0_;
}

double trowbridge_reitz_D_unnormalized(double cos_theta_h, double sin_theta_h, double c) {
  // eq 48 (Trowbridge-Reitz); the denominator is >= min(c^2, 1) > 0
  return 1.0 / (c * c * cos_theta_h * cos_theta_h + sin_theta_h * sin_theta_h);
}

double trowbridge_reitz_squared_D_unnormalized(double cos_theta_h, double sin_theta_h, double c) {
  const double e = trowbridge_reitz_D_unnormalized(cos_theta_h, sin_theta_h, c);
  return e * e;
}

double trowbridge_reitz_D(double cos_theta_h, double sin_theta_h, double c) {
  // squared eq 48 with the eq 41 normalization c^2 / pi
  return c * c / kPi * trowbridge_reitz_squared_D_unnormalized(cos_theta_h, sin_theta_h, c);
}

double beckmann_anisotropic_D(double cos_theta_h, double sin_theta_h, double phi_h_rad, double m_x,
                              double m_y) {
  if (cos_theta_h <= 0.0) return 0.0;  // limit 0, as for eq 43
  const double cp = std::cos(phi_h_rad), sp = std::sin(phi_h_rad);
  const double t2 = tan_squared(cos_theta_h, sin_theta_h);
  const double w = cp * cp / (m_x * m_x) + sp * sp / (m_y * m_y);
  // eq 49 (anisotropic Beckmann)
  return std::exp(-t2 * w - 4.0 * log_cos(cos_theta_h, sin_theta_h)) / (kPi * m_x * m_y);
}

double cosine_lobe_anisotropic_D(double cos_theta_h, double sin_theta_h, double phi_h_rad,
                                 double k_x, double k_y) {
  const double norm = std::sqrt((k_x + 2.0) * (k_y + 2.0)) / (2.0 * kPi);
  const double cp = std::cos(phi_h_rad), sp = std::sin(phi_h_rad);
  const double exponent = k_x * cp * cp + k_y * sp * sp;
  if (exponent == 0.0) return norm;  // cos^0 = 1, as for eq 42 with k = 0
  if (cos_theta_h <= 0.0) return 0.0;
  // eq 50 (anisotropic cosine lobe)
  return norm * std::exp(exponent * log_cos(cos_theta_h, sin_theta_h));
}

double torrance_sparrow_D_unnormalized(double theta_h_rad, double c_per_rad) {
  const double x = c_per_rad * theta_h_rad;
  // eq 71 (Torrance-Sparrow distribution)
  return std::exp(-x * x);
}

// ---------------------------------------------------------------------------------------
// sigma and G
// ---------------------------------------------------------------------------------------

double cross_section_conversion(double cos_theta_i, double cos_theta_s) {
  if (cos_theta_i < kHorizonCosine || cos_theta_s < kHorizonCosine) return 0.0;  // horizon
  // eq 37
  return 1.0 / (4.0 * cos_theta_i * cos_theta_s);
}

double cook_torrance_G(const ScatterGeometry& g) {
  // w_i = -w_s on the horizon: no facet reflects one into the other.
  if (g.degenerate_half_vector || !(g.cos_theta_d > 0.0)) return 0.0;
  const double two_ch_over_cd = 2.0 * g.cos_theta_h / g.cos_theta_d;
  // eq 56 (Blinn / Cook-Torrance)
  return std::min({1.0, two_ch_over_cd * g.cos_theta_s, two_ch_over_cd * g.cos_theta_i});
}

double sigma_times_cook_torrance_G(const ScatterGeometry& g) {
  const double ci = g.cos_theta_i, cs = g.cos_theta_s;
  if (ci < kHorizonCosine || cs < kHorizonCosine) return 0.0;  // horizon
  // Here cos_d = |w_i + w_s|/2 >= (cos_i + cos_s)/2 > 0.
  const double half_ch_over_cd = 0.5 * g.cos_theta_h / g.cos_theta_d;
  // eq 37 x eq 56, each branch of the min multiplied through by sigma
  return std::min({0.25 / (ci * cs), half_ch_over_cd / ci, half_ch_over_cd / cs});
}

namespace {

// Unit horizontal direction u of h: the groove plane is spanned by z and u.
struct GroovePlane {
  double ux = 1.0, uy = 0.0;
};
GroovePlane groove_plane(const ScatterGeometry& g) {
  GroovePlane p;
  const double hxy = std::hypot(g.h.x, g.h.y);
  if (hxy > 0.0) {
    p.ux = g.h.x / hxy;
    p.uy = g.h.y / hxy;
  } else {
    // Exact specular (theta_h = 0): the limit u = -w_i,xy (eq 54's 0/0, see header).
    const double rxy = std::hypot(g.wi.x, g.wi.y);
    if (rxy > 0.0) {
      p.ux = -g.wi.x / rxy;
      p.uy = -g.wi.y / rxy;
    }
  }
  return p;
}

}  // namespace

TorranceSparrowAngles torrance_sparrow_projected_angles(const ScatterGeometry& g) {
  const GroovePlane p = groove_plane(g);
  TorranceSparrowAngles a;
  // eq 54 in the unfolded form tan(psi_p) = -cos(phi_h - phi_i) tan(theta_i)
  a.psi_p_rad = std::atan2(-(g.wi.x * p.ux + g.wi.y * p.uy), g.wi.z);
  // eq 55
  a.theta_p_rad = a.psi_p_rad + 2.0 * g.theta_h_rad;
  return a;
}

// Reduction of eqs 52-53 (with the corrections in the header). Write h = theta_h =
// (theta_p - psi_p)/2 and p = theta_p. Then
//   den = cos^2 h - cos(2h) sin^2 p = cos^2 h cos^2 p + sin^2 h sin^2 p,
//   1 - A = 2 cos^2 h cos^2 p / den,   1 + A = 2 sin^2 h sin^2 p / den,
//   sqrt(1 - A^2) = 2 |cos h cos p sin h sin p| / den,
// and with sin h sin p >= 0 (p > 0 whenever A > 0 for directions above the horizon)
//   G = ((1 - A) + sqrt(1 - A^2)) / (1 + sqrt(1 - A^2))
//     = 2 cos h cos p (cos h cos p + sin h sin p) / (cos h cos p + sin h sin p)^2
//     = 2 cos(theta_h) cos(theta_p) / cos(theta_p - theta_h),
// the masking of a symmetric V-groove in the projection plane. Because that plane contains h,
// cos(theta_p)/cos(theta_p - theta_h) = cos(theta_s)/cos(theta_d) (both are ratios of
// components of the same projected vector), so G_T = eq 56's masking branch exactly.
double torrance_sparrow_A(double psi_p_rad, double theta_p_rad) {
  const double h = 0.5 * (theta_p_rad - psi_p_rad);
  const double ch = std::cos(h), sh = std::sin(h);
  const double cp = std::cos(theta_p_rad), sp = std::sin(theta_p_rad);
  const double num = sp * sp - ch * ch;
  // cos^2((p - psi)/2) - cos(p - psi) sin^2 p in its non-negative form (see above)
  const double den = ch * ch * cp * cp + sh * sh * sp * sp;
  // Exact specular on the horizon: the limit along the horizon is complete masking.
  if (!(den > 0.0)) return 1.0;
  // eq 53 (corrected numerator sin^2 theta_p)
  return num / den;
}

double torrance_sparrow_G_of_A(double A) {
  if (A <= 0.0) return 1.0;  // not masked
  if (A >= 1.0) return 0.0;  // theta_p = 90 deg (or rounding beyond): completely masked
  // eq 52 (with sqrt(1 - A^2)), as 1 - A / (1 + sqrt(1 - A^2)): no 0/0 as A -> 0
  return 1.0 - A / (1.0 + std::sqrt((1.0 - A) * (1.0 + A)));
}

namespace {

// One side of the groove: eqs 52-53 for facet angle theta_h and the projected exit
// direction (cos theta_p, sin theta_p), with 1 - A and 1 + A taken from their closed forms
// above instead of being formed from A. Forming 1 - A from A cancels as theta_p -> 90 deg
// (A -> 1), where G ~ sqrt(2(1 - A)) would lose half its digits; here every term is a
// product of non-negative factors.
double vgroove_side(double cos_h, double sin_h, double cos_p, double sin_p) {
  // A <= 0 (numerator of eq 53 <= 0): the exit ray is not masked
  if (sin_p * sin_p <= cos_h * cos_h) return 1.0;
  const double den = cos_h * cos_h * cos_p * cos_p + sin_h * sin_h * sin_p * sin_p;
  if (!(den > 0.0)) return 0.0;  // exact specular on the horizon (see torrance_sparrow_A)
  const double one_minus_A_den = 2.0 * cos_h * cos_h * cos_p * cos_p;      // (1 - A) den
  const double root_den = 2.0 * std::fabs(cos_h * cos_p * sin_h * sin_p);  // sqrt(1-A^2) den
  // eq 52, G = ((1 - A) + sqrt(1 - A^2)) / (1 + sqrt(1 - A^2)), multiplied through by den
  return std::clamp((one_minus_A_den + root_den) / (den + root_den), 0.0, 1.0);
}

// Exit direction w projected into the groove plane, positive towards u: theta_p of eq 55 for
// w = w_s, and -psi_p (the exit angle of the reversed path) for w = w_i. Taken from the
// vector components rather than from the angles so that cos(theta_p) keeps full relative
// accuracy near the horizon and G_T is exactly symmetric in (w_i, w_s).
double vgroove_side_for(const ScatterGeometry& g, const GroovePlane& p, Vec3 w) {
  const double a = w.x * p.ux + w.y * p.uy, c = w.z;
  const double L = std::hypot(a, c);
  if (!(L > 0.0)) return 0.0;  // w horizontal and perpendicular to the groove plane: grazing
  return vgroove_side(g.cos_theta_h, g.sin_theta_h, c / L, a / L);
}

}  // namespace

double torrance_sparrow_G(const ScatterGeometry& g) {
  if (g.degenerate_half_vector) return 0.0;  // both on the horizon, as eq 56
  const GroovePlane p = groove_plane(g);
  const double masking = vgroove_side_for(g, p, g.ws);
  // The reversed path (w_s incident) has psi_p' = -theta_p and theta_p' = -psi_p.
  const double shadowing = vgroove_side_for(g, p, g.wi);
  return std::min(masking, shadowing);
}

double beard_maxwell_G(double theta_h_rad, double theta_d_rad, double omega_rad, double tau_rad) {
  const double r = omega_rad / (omega_rad + theta_h_rad);  // 1 / (1 + theta_h/Omega)
  // eq 57 (modified Beard-Maxwell), (1 + x e) / (1 + x) = r + (1 - r) e
  return r + (1.0 - r) * std::exp(-2.0 * theta_d_rad / tau_rad);
}

// ---------------------------------------------------------------------------------------
// V and P
// ---------------------------------------------------------------------------------------

double beard_maxwell_V(double cos_theta_i, double cos_theta_s) {
  // Both on the horizon: the limit is infinite; no reflection at 90 deg (seed 3.4).
  if (cos_theta_i < kHorizonCosine && cos_theta_s < kHorizonCosine) return 0.0;
  // eq 58
  return 2.0 / (cos_theta_i + cos_theta_s);
}

double sandford_robertson_V(double cos_theta_i, double cos_theta_s, double b,
                            SandfordRobertsonNormalization norm) {
  // eq 59
  return fresnel_sandford_robertson(cos_theta_i, b, norm) *
         fresnel_sandford_robertson(cos_theta_s, b, norm) / kPi;
}

double ashikhmin_shirley_P(const ScatterGeometry& g, double k) {
  const double cmax = std::max(g.cos_theta_i, g.cos_theta_s);
  if (cmax < kHorizonCosine) return 0.0;  // both on the horizon
  // cos_d >= cmax/2 > 0 here (|w_i + w_s| >= cos_i + cos_s).
  // eq 60 (Ashikhmin-Shirley)
  return (k + 1.0) / (4.0 * (k + 2.0)) / (g.cos_theta_d * cmax);
}

double ward_duer_P(double cos_theta_h) {
  const double c2 = cos_theta_h * cos_theta_h;
  // eq 61 (Ward-Duer)
  return c2 * c2;
}

double sandford_robertson_Ne(double cos_theta_i, double c) {
  const double a = (1.0 - c) * (1.0 + c);  // 1 - c^2
  const double c2 = c * c;
  const double ac = a * cos_theta_i;
  // eq 63
  return 2.0 * c2 / (ac + (2.0 * c2 + ac * ac) / std::sqrt(ac * ac + 4.0 * c2));
}

double sandford_robertson_P(double cos_theta_i, double cos_theta_s, double c, double b,
                            double rho_v, double epsilon0, SandfordRobertsonNormalization norm) {
  if (cos_theta_s < kHorizonCosine) return 0.0;  // 1/cos(theta_s) diverges: horizon
  const double Fs_i = fresnel_sandford_robertson(cos_theta_i, b, norm);
  // eq 62
  return sandford_robertson_Ne(cos_theta_i, c) / (4.0 * kPi * cos_theta_s) *
         (1.0 - rho_v * Fs_i - epsilon0 * Fs_i);
}

}  // namespace brdf::phys
