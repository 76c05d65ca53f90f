#include "lut/physics/wave_optics.h"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <limits>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/fresnel.h"

namespace brdf::phys {

namespace {

using cd = std::complex<double>;

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kLogMaxDouble = 709.782712893384;  // log(DBL_MAX), rounded down

// Guard against overflow of formulas with a diverging factor near the horizon: the value is
// computed from its logarithm and clamped to the largest double, so it is large but finite.
double clamped_exp(double log_value) {
  if (log_value >= kLogMaxDouble) return std::numeric_limits<double>::max();
  return std::exp(log_value);
}

// sqrt(n~^2 - sin^2) on the branch Re >= 0, Im >= 0 (the same branch as fresnel.cpp).
cd transmitted_cosine_factor(double sin2, cd index) {
  cd a = index * index - sin2;
  // n~^2 has Im = 2 n kappa >= 0; a -0.0 imaginary part from rounding would flip the principal
  // square root to the growing branch.
  if (a.imag() == 0.0) a = {a.real(), 0.0};
  cd w = std::sqrt(a);
  if (w.imag() < 0.0) w = -w;
  return w;
}

// ---- Poisson weights in log space (Loader 2000, "Fast and accurate computation of binomial
// probabilities"): log(exp(-g) g^m / m!) = -log(2 pi m)/2 - stirlerr(m) - bd0(m, g), free of the
// cancellation between m log g, log m! and g that costs ~eps*m log m in the direct form.

// stirlerr(n) = log(n!) - (n + 1/2) log n + n - log(sqrt(2 pi)), n = 0..15, to 20 digits.
constexpr std::array<double, 16> kStirlingErrorSmall = {
    0.0,
    0.08106146679532725822,
    0.041340695955409294094,
    0.027677925684998339149,
    0.020790672103765093112,
    0.016644691189821192163,
    0.013876128823070747999,
    0.011896709945891770095,
    0.010411265261972096497,
    0.0092554621827127329177,
    0.0083305634333628712565,
    0.007573675487951840795,
    0.0069428401072095298657,
    0.0064089941880042070684,
    0.0059513701127588477356,
    0.005554733551962801371,
};

// Stirling-series remainder of log(n!), absolute error < 1e-17 for every integer n >= 1.
double stirling_error(double n) {
  if (n <= 15.0) return kStirlingErrorSmall[static_cast<std::size_t>(n)];
  constexpr double S0 = 1.0 / 12, S1 = 1.0 / 360, S2 = 1.0 / 1260, S3 = 1.0 / 1680, S4 = 1.0 / 1188;
  const double nn = n * n;
  if (n > 500) return (S0 - S1 / nn) / n;
  if (n > 80) return (S0 - (S1 - S2 / nn) / nn) / n;
  if (n > 35) return (S0 - (S1 - (S2 - S3 / nn) / nn) / nn) / n;
  return (S0 - (S1 - (S2 - (S3 - S4 / nn) / nn) / nn) / nn) / n;
}

// bd0(x, mu) = x log(x/mu) + mu - x >= 0 ("deviance"), accurate also for x ~ mu.
double deviance_bd0(double x, double mu) {
  if (std::fabs(x - mu) < 0.1 * (x + mu)) {
    double v = (x - mu) / (x + mu);
    double s = (x - mu) * v;
    double ej = 2.0 * x * v;
    const double v2 = v * v;
    for (int j = 1; j < 1000; ++j) {
      ej *= v2;
      const double s1 = s + ej / (2 * j + 1);
      if (s1 == s) return s1;
      s = s1;
    }
    return s;
  }
  return x * std::log(x / mu) + mu - x;
}

// log of the Poisson weight exp(-g) g^m / m! for integer m >= 1, g > 0.
double log_poisson_weight(double m, double g) {
  return -0.5 * std::log(kTwoPi * m) - stirling_error(m) - deviance_bd0(m, g);
}

// log of series term m of eq 113: Poisson(m; g) / m * exp(-a/m).
double log_series_term(double m, double g, double a) {
  return log_poisson_weight(m, g) - std::log(m) - a / m;
}

// L(m+1) - L(m) for the log-terms above. Decreasing in m (the terms are discretely concave:
// -log(m+1) - log(1 + 1/m) = -log((m+1)^2/m) and a / (m (m+1)) both decrease), so the first m
// with a non-positive difference is the largest term.
double log_term_step(double m, double log_g, double a) {
  return log_g - std::log(m + 1.0) - std::log1p(1.0 / m) + a / (m * (m + 1.0));
}

// Relative size of the neglected tail at which summation stops.
constexpr double kSeriesTailTolerance = 1e-17;

// ---- Adaptive Gauss-Kronrod (7-15) quadrature, global error control (QUADPACK qag style).

constexpr std::array<double, 8> kXgk = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.000000000000000000000000000000000};
constexpr std::array<double, 8> kWgk = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr std::array<double, 4> kWg = {
    0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
    0.381830050505118944950369775488975, 0.417959183673469387755102040816327};

struct QuadPiece {
  double a, b, value, error;
};

// QUADPACK qk15: the Kronrod 15-point value and its error estimate, (200 |K15 - G7| / I_asc)^1.5
// scaled (the raw |K15 - G7| is the error of the 7-point rule, far larger than that of K15).
template <class F>
QuadPiece gauss_kronrod_15(const F& f, double a, double b) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  std::array<double, 15> fv;
  fv[7] = f(c);
  for (std::size_t j = 0; j < 7; ++j) {
    const double x = h * kXgk[j];
    fv[j] = f(c - x);
    fv[14 - j] = f(c + x);
  }
  double k = fv[7] * kWgk[7], gs = fv[7] * kWg[3], k_abs = std::fabs(fv[7]) * kWgk[7];
  for (std::size_t j = 0; j < 7; ++j) {
    k += kWgk[j] * (fv[j] + fv[14 - j]);
    k_abs += kWgk[j] * (std::fabs(fv[j]) + std::fabs(fv[14 - j]));
    if (j % 2 == 1) gs += kWg[j / 2] * (fv[j] + fv[14 - j]);
  }
  const double mean = 0.5 * k;
  double asc = kWgk[7] * std::fabs(fv[7] - mean);
  for (std::size_t j = 0; j < 7; ++j)
    asc += kWgk[j] * (std::fabs(fv[j] - mean) + std::fabs(fv[14 - j] - mean));
  const double ah = std::fabs(h);
  double err = std::fabs((k - gs) * h);
  asc *= ah;
  if (asc != 0.0 && err != 0.0) err = asc * std::min(1.0, std::pow(200.0 * err / asc, 1.5));
  constexpr double kEps = std::numeric_limits<double>::epsilon();
  err = std::max(err, 50.0 * kEps * k_abs * ah);
  return {a, b, k * h, err};
}

template <class F>
double integrate_adaptive(const F& f, const std::vector<double>& breaks, double abs_tol) {
  std::vector<QuadPiece> pieces;
  for (std::size_t i = 0; i + 1 < breaks.size(); ++i)
    if (breaks[i + 1] > breaks[i]) pieces.push_back(gauss_kronrod_15(f, breaks[i], breaks[i + 1]));
  constexpr int kMaxPieces = 2000;
  while (static_cast<int>(pieces.size()) < kMaxPieces) {
    double total_error = 0;
    std::size_t worst = 0;
    for (std::size_t i = 0; i < pieces.size(); ++i) {
      total_error += pieces[i].error;
      if (pieces[i].error > pieces[worst].error) worst = i;
    }
    if (total_error <= abs_tol || pieces.empty()) break;
    const QuadPiece p = pieces[worst];
    const double mid = 0.5 * (p.a + p.b);
    if (!(mid > p.a && mid < p.b)) break;  // interval at the resolution of double
    pieces[worst] = gauss_kronrod_15(f, p.a, mid);
    pieces.push_back(gauss_kronrod_15(f, mid, p.b));
  }
  double sum = 0;
  for (const auto& p : pieces) sum += p.value;
  return sum;
}

// One isotropic Gaussian component of the frozen lobe: weight and 1/(2 variance).
struct LobeComponent {
  double weight, inv_two_var;
};

// Distance from the lobe centre (at distance d = sin theta_i from the origin) to the unit circle
// along the direction making angle psi with the outward radial direction. With
// 1 - d^2 sin^2 psi = cos_i^2 + d^2 cos^2 psi, both branches are free of cancellation.
double distance_to_rim(double d, double cos_i_sq, double cos_psi) {
  const double q = std::sqrt(cos_i_sq + d * d * cos_psi * cos_psi);
  if (cos_psi >= 0.0) {
    const double den = d * cos_psi + q;
    // den = 0 only for d = 1 (grazing incidence, the centre on the rim) at psi = 90 deg, where
    // the rim passes through the centre: distance 0.
    return den > 0.0 ? cos_i_sq / den : 0.0;
  }
  return q - d * cos_psi;
}

// Absolute tolerance of the psi integral (<= pi): 1e-13 is a few times the rounding floor of the
// Kronrod sums (50 eps int |f|), and gives K to ~1e-13 relative for K of order 1.
constexpr double kOutsideShareTolerance = 1e-13;

// Share of the lobe mixture outside the unit circle (the denominator of K is 1 minus this).
double outside_share(const std::vector<LobeComponent>& lobe, double d, double cos_i) {
  const double cos_i_sq = cos_i * cos_i;
  double max_var_inv = kInf;  // smallest 1/(2 var) = widest component
  for (const auto& c : lobe) max_var_inv = std::min(max_var_inv, c.inv_two_var);
  // Terms below exp(-40) = 4e-18 are irrelevant at the 1e-13 accuracy aimed at.
  constexpr double kCutExponent = 40.0;
  const double r_cut = std::sqrt(kCutExponent / max_var_inv);
  const double r_min = cos_i_sq / (1.0 + d);  // psi = 0, = 1 - d
  if (r_min >= r_cut) return 0.0;
  double psi_max = kPi;
  if (1.0 + d > r_cut) {  // d > 0 here: for d = 0 the rim distance is 1 for every psi
    const double c = (cos_i_sq - r_cut * r_cut) / (2.0 * r_cut * d);
    psi_max = std::acos(std::clamp(c, -1.0, 1.0));
  }
  auto integrand = [&](double psi) {
    const double r = distance_to_rim(d, cos_i_sq, std::cos(psi));
    const double r2 = r * r;
    double s = 0;
    for (const auto& c : lobe) s += c.weight * std::exp(-r2 * c.inv_two_var);
    return s;
  };
  // psi = 90 deg is where the rim distance changes fastest near grazing incidence (a kink at
  // d = 1); a break there keeps the quadrature efficient.
  std::vector<double> breaks = {0.0};
  if (psi_max > 0.5 * kPi) breaks.push_back(0.5 * kPi);
  breaks.push_back(psi_max);
  return integrate_adaptive(integrand, breaks, kOutsideShareTolerance) / kPi;
}

double cos_i_plus_cos_s(const ScatterGeometry& g) { return g.cos_theta_i + g.cos_theta_s; }

}  // namespace

// ---------------------------------------------------------------------------------------------

PolarizationFactor polarization_factor_terms(const ScatterGeometry& g, cd index) {
  const cd n2 = index * index;
  const cd n2m1 = n2 - 1.0;
  // Guard: n~ = 1 (no interface). The numerators carry n~^2 - 1 = 0 while the denominators
  // vanish at grazing (cos + sqrt(1 - sin^2) = 0); the limit is Q = 0 everywhere.
  // For every other index with kappa >= 0 no denominator can vanish (the branch of w keeps
  // Re, Im >= 0).
  if (n2m1 == cd(0.0, 0.0)) return {};
  const double ci = g.cos_theta_i, cs = g.cos_theta_s;
  const double si = g.sin_theta_i, ss = g.sin_theta_s;
  const cd wi = transmitted_cosine_factor(si * si, index);
  const cd ws = transmitted_cosine_factor(ss * ss, index);
  const double cos_phi = -g.cos_dphi;  // cos(phi_s - pi)
  const double sin_phi = -g.sin_dphi;  // sin(phi_s - pi)
  const cd den_s_i = ci + wi, den_s_s = cs + ws;
  const cd den_p_i = n2 * ci + wi, den_p_s = n2 * cs + ws;
  PolarizationFactor q;
  // eq 100
  q.ss = std::norm(n2m1 * cos_phi / (den_s_i * den_s_s));
  // eq 101
  q.sp = std::norm(n2m1 * ws * sin_phi / (den_s_i * den_p_s));
  // eq 102
  q.ps = std::norm(n2m1 * wi * sin_phi / (den_p_i * den_s_s));
  // eq 103
  q.pp = std::norm(n2m1 * (wi * ws * cos_phi - n2 * si * ss) / (den_p_i * den_p_s));
  return q;
}

double polarization_factor(const ScatterGeometry& g, cd index) {
  // eq 104
  return polarization_factor_terms(g, index).total();
}

double s_factor(const ScatterGeometry& g) {
  const double sum = cos_i_plus_cos_s(g);
  // Guard: both directions on the horizon. Then h_z = 0 and cos theta_h = 0 while
  // 4 c_i c_s / (c_i + c_s)^2 stays in [0, 1]: the limit is 0.
  if (sum <= 0.0) return 0.0;
  const double c2 = g.cos_theta_h * g.cos_theta_h;
  // eq 149
  return 4.0 * g.cos_theta_i * g.cos_theta_s * c2 * c2 / (sum * sum);
}

double s_factor_half_angles(const ScatterGeometry& g) {
  // Guard: cos theta_d = 0 only for w_s = -w_i (both on the horizon); S = 0 there (eq 149).
  if (g.cos_theta_d <= 0.0) return 0.0;
  // eq 155 (S = 1 / (cos^2 theta_d / (c_i c_s cos^2 theta_h)))
  return g.cos_theta_i * g.cos_theta_s * g.cos_theta_h * g.cos_theta_h /
         (g.cos_theta_d * g.cos_theta_d);
}

double beckmann_geometric_factor_sq(const ScatterGeometry& g) {
  const double num = 1.0 + dot(g.wi, g.ws);
  const double den = g.cos_theta_i * cos_i_plus_cos_s(g);
  // Guard: cos_i = 0 (division by cos_i (cos_i + cos_s)); F_bk^2 diverges unless the
  // numerator vanishes too (w_s = -w_i).
  if (den <= 0.0) return num > 0.0 ? kInf : 0.0;
  const double r = num / den;
  // eq 107
  return r * r;
}

double beckmann_geometric_factor_sq_half_angles(const ScatterGeometry& g) {
  const double den = g.cos_theta_i * g.cos_theta_h;
  // Guard: as beckmann_geometric_factor_sq.
  if (den <= 0.0) return g.cos_theta_d > 0.0 ? kInf : 0.0;
  // eq 154
  return g.cos_theta_d * g.cos_theta_d / (den * den);
}

// ---------------------------------------------------------------------------------------------

double mbk_roughness_g(double sigma_s_um, double wavelength_um, double cos_theta_i,
                       double cos_theta_s) {
  const double k = kTwoPi * sigma_s_um / wavelength_um * (cos_theta_i + cos_theta_s);
  // eq 110
  return k * k;
}

double mbk_specular_roughness_g(double sigma_s_um, double wavelength_um, double cos_theta_i) {
  return mbk_roughness_g(sigma_s_um, wavelength_um, cos_theta_i, cos_theta_i);
}

double mbk_lobe_exponent(double lc_um, double wavelength_um, double eta_r) {
  // eq 113 with eq 99: nu_xy^2 l_c^2 / 4, nu_xy = 2 pi eta_r / lambda
  const double x = kPi * lc_um * eta_r / wavelength_um;
  return x * x;
}

double sigma_g_very_rough(double sigma_s_um, double lc_um) {
  // eq 147
  return sigma_s_um * std::sqrt(2.0) / lc_um;
}

double sigma_g_polished(double wavelength_um, double lc_um) {
  // eq 153
  return wavelength_um / (kPi * lc_um * std::sqrt(2.0));
}

// ---------------------------------------------------------------------------------------------

MbkSeriesSum mbk_series_log(double g, double a) {
  MbkSeriesSum out;
  // NaN or infinite roughness: no meaningful value (and the peak search would not end).
  if (std::isnan(a) || !std::isfinite(g)) {
    out.log_value = std::numeric_limits<double>::quiet_NaN();
    return out;
  }
  assert(g >= 0.0 && a >= 0.0);
  // Guard: a = inf (infinitely far in the wings): every term exp(-a/m) is 0.
  if (std::isinf(a)) {
    out.log_value = -kInf;
    return out;
  }
  // Guard: g = 0 (sigma_s = 0, or both directions on the horizon): every term is 0, no diffuse
  // scatter; log 0 = -inf, and exp of it is exactly 0 (no NaN).
  if (!(g > 0.0)) {
    out.log_value = -kInf;
    return out;
  }
  const double log_g = std::log(g);
  // Largest term: the first m with L(m+1) - L(m) <= 0 (unimodal sequence).
  double m_peak = 1.0;
  if (log_term_step(1.0, log_g, a) > 0.0) {
    double lo = 1.0, hi = 2.0;  // invariant: step(lo) > 0
    while (log_term_step(hi, log_g, a) > 0.0) {
      lo = hi;
      hi *= 2.0;
    }
    while (hi - lo > 1.0) {
      const double mid = std::floor(0.5 * (lo + hi));
      if (log_term_step(mid, log_g, a) > 0.0)
        lo = mid;
      else
        hi = mid;
    }
    m_peak = hi;
  }
  const double l_peak = log_series_term(m_peak, g, a);
  double sum = 1.0;
  std::int64_t terms = 1;
  // Walk down: the ratio of successive terms, exp(-step(m-1)), decreases as m decreases, so
  // t r / (1 - r) bounds everything not yet added.
  for (double m = m_peak - 1.0; m >= 1.0; m -= 1.0) {
    const double t = std::exp(log_series_term(m, g, a) - l_peak);
    sum += t;
    ++terms;
    if (m <= 1.0) break;
    const double r = std::exp(-log_term_step(m - 1.0, log_g, a));
    if (t == 0.0 || (r < 1.0 && t * r / (1.0 - r) < kSeriesTailTolerance * sum)) break;
  }
  // Walk up: the ratio exp(step(m)) decreases as m increases; same bound.
  for (double m = m_peak + 1.0;; m += 1.0) {
    const double t = std::exp(log_series_term(m, g, a) - l_peak);
    sum += t;
    ++terms;
    const double r = std::exp(log_term_step(m, log_g, a));
    if (t == 0.0 || (r < 1.0 && t * r / (1.0 - r) < kSeriesTailTolerance * sum)) break;
  }
  out.log_value = l_peak + std::log(sum);
  out.m_peak = static_cast<std::int64_t>(m_peak);
  out.terms = terms;
  return out;
}

double mbk_series(double g, double a) { return std::exp(mbk_series_log(g, a).log_value); }

// ---------------------------------------------------------------------------------------------

double mbk_asf(const MbkSurface& s, double wavelength_um, const ScatterGeometry& g) {
  const double rough = mbk_roughness_g(s.sigma_s_um, wavelength_um, g.cos_theta_i, g.cos_theta_s);
  const double a = mbk_lobe_exponent(s.lc_um, wavelength_um, g.eta_r);
  const double l = s.lc_um / wavelength_um;
  // eq 113 (without K)
  return kPi * l * l * mbk_series(rough, a);
}

double mbk_polished_asf(const MbkSurface& s, double wavelength_um, const ScatterGeometry& g) {
  const double rough = mbk_roughness_g(s.sigma_s_um, wavelength_um, g.cos_theta_i, g.cos_theta_s);
  const double a = mbk_lobe_exponent(s.lc_um, wavelength_um, g.eta_r);
  const double l = s.lc_um / wavelength_um;
  // eq 141 / Q: 4 pi^3 l_c^2 sigma_s^2 (c_i + c_s)^2 / lambda^4 exp(-a) = g pi l_c^2/lambda^2 e^-a
  return rough * kPi * l * l * std::exp(-a);
}

double mbk_very_rough_asf(const MbkSurface& s, const ScatterGeometry& g) {
  const double sum = cos_i_plus_cos_s(g);
  // Guard: both directions on the horizon, (c_i + c_s)^-2 diverges; no surface reflection.
  if (sum <= 0.0) return 0.0;
  // eq 146: tan theta_h = eta_r / (c_i + c_s)
  const double tan_h = g.eta_r / sum;
  const double u = s.lc_um / (2.0 * s.sigma_s_um);
  const double x = u * u * tan_h * tan_h;
  const double pre = s.lc_um * s.lc_um / (4.0 * kPi * s.sigma_s_um * s.sigma_s_um);
  // eq 142 / (K Q)
  return clamped_exp(std::log(pre) - 2.0 * std::log(sum) - x);
}

// ---------------------------------------------------------------------------------------------

double mbk_renormalization_K(MbkForm form, const MbkSurface& s, double wavelength_um,
                             double theta_i_rad) {
  const double ti = std::clamp(theta_i_rad, 0.0, 0.5 * kPi);
  const double d = std::sin(ti);
  const double cos_i = (ti == 0.5 * kPi) ? 0.0 : std::cos(ti);
  const double l = s.lc_um / wavelength_um;
  // Per-axis variance of series term m in the direction-cosine plane: exp(-a/m) with
  // a = pi^2 l_c^2 eta^2 / lambda^2 is exp(-eta^2 / (2 s_m^2)), s_m^2 = m / (2 pi^2 (l_c/lambda)^2).
  const double inv_two_var_1 = kPi * kPi * l * l;  // 1 / (2 s_1^2)
  const double g0 = mbk_specular_roughness_g(s.sigma_s_um, wavelength_um, cos_i);
  std::vector<LobeComponent> lobe;
  switch (form) {
    case MbkForm::kPolished: lobe.push_back({1.0, inv_two_var_1}); break;
    case MbkForm::kVeryRough: {
      // s^2 = g0 s_1^2 = 8 sigma_s^2 cos_i^2 / l_c^2.
      // Guard: a zero-width lobe (g0 = 0 at theta_i = 90 deg): a point mass on the rim has half
      // of its neighbourhood outside (K = 2); inside the circle it is all inside (K = 1).
      if (!(g0 > 0.0)) return d >= 1.0 ? 2.0 : 1.0;
      lobe.push_back({1.0, inv_two_var_1 / g0});
      break;
    }
    case MbkForm::kSeries: {
      // Normalized weights Poisson(m; g0) / (1 - exp(-g0)), m >= 1.
      // Guard: g0 = 0 (sigma_s = 0 or theta_i = 90 deg): the limit of the weights is the m = 1
      // term alone.
      if (!(g0 > 0.0)) {
        lobe.push_back({1.0, inv_two_var_1});
        break;
      }
      const double log_norm = std::log(-std::expm1(-g0));
      const double mode = std::max(1.0, std::floor(g0));
      // Weights below 1e-18 (their total is below 1e-17) are dropped.
      constexpr double kMinLogWeight = -41.4;
      for (double m = mode; m >= 1.0; m -= 1.0) {
        const double lw = log_poisson_weight(m, g0) - log_norm;
        if (lw < kMinLogWeight) break;
        lobe.push_back({std::exp(lw), inv_two_var_1 / m});
      }
      for (double m = mode + 1.0;; m += 1.0) {
        const double lw = log_poisson_weight(m, g0) - log_norm;
        if (lw < kMinLogWeight) break;
        lobe.push_back({std::exp(lw), inv_two_var_1 / m});
      }
      break;
    }
  }
  const double p_out = outside_share(lobe, d, cos_i);
  // eq 114: whole plane / inside the unit circle, both normalized to the whole-plane integral.
  return 1.0 / (1.0 - p_out);
}

// ---------------------------------------------------------------------------------------------

double mbk_brdf(const MbkSurface& s, double wavelength_um, cd index, double K,
                const ScatterGeometry& g) {
  // eq 113 x Q/2 (printed forms use Q; see the header)
  return K * 0.5 * polarization_factor(g, index) * mbk_asf(s, wavelength_um, g);
}

double mbk_polished_brdf(const MbkSurface& s, double wavelength_um, cd index, double K,
                         const ScatterGeometry& g) {
  // eq 141 / 2
  return K * 0.5 * polarization_factor(g, index) * mbk_polished_asf(s, wavelength_um, g);
}

double mbk_very_rough_brdf(const MbkSurface& s, cd index, double K, const ScatterGeometry& g) {
  const double q = polarization_factor(g, index);
  const double asf = mbk_very_rough_asf(s, g);
  if (q == 0.0 || asf == 0.0 || K == 0.0) return 0.0;
  // eq 142 / 2, in logs so that a huge ASF near grazing specular cannot overflow the product
  return clamped_exp(std::log(0.5 * K * q) + std::log(asf));
}

double mbk_microfacet_brdf(const MbkSurface& s, double wavelength_um, cd index, double K,
                           const ScatterGeometry& g, double geometric_attenuation) {
  const double ci = g.cos_theta_i, cs = g.cos_theta_s;
  // Guard: 1 / (c_i c_s cos^4 theta_h) diverges on the horizon; no surface reflection there.
  if (ci <= 0.0 || cs <= 0.0) return 0.0;
  const double sum = ci + cs;
  const double F = fresnel_unpolarized(g.cos_theta_d, index);
  const double pre = kPi * F * geometric_attenuation * K * s.lc_um * s.lc_um /
                     (4.0 * wavelength_um * wavelength_um);
  const double rough = mbk_roughness_g(s.sigma_s_um, wavelength_um, ci, cs);
  const double x = kPi * s.lc_um * g.tan_theta_h * sum / wavelength_um;
  // eq 160 / 2 (exponent with the factor (2 pi)^2 restored, see the header)
  const double log_series = mbk_series_log(rough, x * x).log_value;
  if (!(pre > 0.0) || log_series == -kInf) return 0.0;
  return clamped_exp(std::log(pre) + 2.0 * std::log(sum) - std::log(ci) - std::log(cs) -
                     4.0 * std::log(g.cos_theta_h) + log_series);
}

double mbk_polished_microfacet_brdf(const MbkSurface& s, double wavelength_um, cd index, double K,
                                    const ScatterGeometry& g, double geometric_attenuation) {
  const double ci = g.cos_theta_i, cs = g.cos_theta_s;
  // Guard: as mbk_microfacet_brdf.
  if (ci <= 0.0 || cs <= 0.0) return 0.0;
  const double sum = ci + cs;
  const double F = fresnel_unpolarized(g.cos_theta_d, index);
  const double l = s.lc_um / wavelength_um;
  const double sl = s.sigma_s_um / wavelength_um;
  // (2 pi)^3 / 8 = pi^3
  const double pre = kPi * kPi * kPi * F * geometric_attenuation * K * sl * sl * l * l;
  if (!(pre > 0.0)) return 0.0;
  const double x = kPi * l * g.tan_theta_h * sum;
  // eq 159 / 2
  return clamped_exp(std::log(pre) + 4.0 * std::log(sum) - std::log(ci) - std::log(cs) -
                     4.0 * std::log(g.cos_theta_h) - x * x);
}

double mbk_very_rough_microfacet_brdf(const MbkSurface& s, cd index, double K,
                                      const ScatterGeometry& g, double geometric_attenuation) {
  const double ci = g.cos_theta_i, cs = g.cos_theta_s;
  // Guard: as mbk_microfacet_brdf.
  if (ci <= 0.0 || cs <= 0.0) return 0.0;
  const double F = fresnel_unpolarized(g.cos_theta_d, index);
  const double pre = K * F * geometric_attenuation * s.lc_um * s.lc_um /
                     (8.0 * 2.0 * kPi * s.sigma_s_um * s.sigma_s_um);
  if (!(pre > 0.0)) return 0.0;
  const double u = s.lc_um / (2.0 * s.sigma_s_um) * g.tan_theta_h;
  // eq 158 / 2
  return clamped_exp(std::log(pre) - std::log(ci) - std::log(cs) - 4.0 * std::log(g.cos_theta_h) -
                     u * u);
}

double cook_torrance_q_brdf(double rho_s, double m, cd index, const ScatterGeometry& g) {
  const double sum = cos_i_plus_cos_s(g);
  // Guard: both directions on the horizon: (c_i + c_s)^-2 diverges while tan theta_h = inf
  // makes the distribution factor 0; no surface reflection at 90 deg.
  if (sum <= 0.0 || std::isinf(g.tan_theta_h)) return 0.0;
  const double q = polarization_factor(g, index);
  const double pre = rho_s * q / (2.0 * kPi * m * m);
  if (!(pre > 0.0)) return 0.0;
  const double t = g.tan_theta_h / m;
  // eq 156 with eq 43: D_b cos^4 theta_h = exp(-tan^2 theta_h / m^2) / (pi m^2)
  return clamped_exp(std::log(pre) - 2.0 * std::log(sum) - t * t);
}

double mbk_lobe_width_rad(MbkForm form, const MbkSurface& s, double wavelength_um,
                          double theta_i_rad) {
  const double cos_i = std::cos(std::clamp(theta_i_rad, 0.0, 0.5 * kPi));
  const double sum = 2.0 * cos_i;  // c_i + c_s at specular
  // The arguments below are widths in tan(theta_h); atan maps them to radians (at most pi/2,
  // reached at grazing incidence where sum -> 0).
  switch (form) {
    case MbkForm::kVeryRough: return std::atan(sigma_g_very_rough(s.sigma_s_um, s.lc_um));
    case MbkForm::kPolished: return std::atan(sigma_g_polished(wavelength_um, s.lc_um) / sum);
    case MbkForm::kSeries:
    default: {
      const double g0 = mbk_specular_roughness_g(s.sigma_s_um, wavelength_um, cos_i);
      const double m_eff = std::max(1.0, g0);
      return std::atan(std::sqrt(m_eff) * sigma_g_polished(wavelength_um, s.lc_um) / sum);
    }
  }
}

}  // namespace brdf::phys
