// Independent long-double reference of the `brdf eval` catalogue (see reference_models.h).
// Every formula cites the seed equation it implements; where the seed is ambiguous the
// decision documented in `brdf eval --help` is followed and named in a comment.
#include "tests/crosscheck/reference_models.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace brdf::xcheck {
namespace {

constexpr Real kDegToRad = kPiL / 180;

// sin of r in [-90, 90] deg: direct below 45 deg, through the cosine of the complement above
// (whose argument 90 - |r| is exact), so that both ends keep full relative accuracy.
Real sin_deg_reduced(Real r) {
  if (std::fabs(r) <= 45) return std::sin(r * kDegToRad);
  const Real c = std::cos((90 - std::fabs(r)) * kDegToRad);
  return r < 0 ? -c : c;
}

Real sq(Real x) { return x * x; }

}  // namespace

Real sin_deg(Real angle_deg) {
  Real r = std::fmod(angle_deg, 360.0L);  // exact
  if (r > 180) r -= 360;
  if (r <= -180) r += 360;
  if (r > 90) r = 180 - r;
  if (r < -90) r = -180 - r;
  return sin_deg_reduced(r);
}

Real cos_deg(Real angle_deg) {
  Real r = std::fmod(std::fabs(angle_deg), 360.0L);
  if (r > 180) r = 360 - r;
  // cos(r) = sin(90 - r), 90 - r in [-90, 90]
  return sin_deg_reduced(90 - r);
}

// ---------------------------------------------------------------------------------------
// Geometry (eqs 33-35, 98-99, 146 in half-angle form)
// ---------------------------------------------------------------------------------------

RefGeometry RefGeometry::from_degrees(Real theta_i_deg, Real phi_i_deg, Real theta_s_deg,
                                      Real phi_s_deg) {
  RefGeometry g;
  g.sin_i = sin_deg(theta_i_deg);
  g.cos_i = cos_deg(theta_i_deg);
  g.sin_s = sin_deg(theta_s_deg);
  g.cos_s = cos_deg(theta_s_deg);
  g.cos_phi_i = cos_deg(phi_i_deg);
  g.sin_phi_i = sin_deg(phi_i_deg);
  // relative azimuth reduced to (-180, 180]
  Real phi = std::fmod(phi_s_deg - phi_i_deg, 360.0L);
  if (phi > 180) phi -= 360;
  if (phi <= -180) phi += 360;
  g.cos_phi = cos_deg(phi);
  g.sin_phi = sin_deg(phi);
  const Real cos_half_phi = cos_deg(std::fabs(phi) / 2);  // 0 at exact forward scatter
  const Real sin_half_phi = sin_deg(std::fabs(phi) / 2);  // 0 at exact backscatter
  const Real half_sum = (theta_i_deg + theta_s_deg) / 2;
  const Real half_diff = (theta_i_deg - theta_s_deg) / 2;
  // sin_i - sin_s = 2 cos((t_i + t_s)/2) sin((t_i - t_s)/2)
  const Real sin_diff = 2 * cos_deg(half_sum) * sin_deg(half_diff);
  // h_x = sin_i + sin_s cos(phi) = (sin_i - sin_s) + 2 sin_s cos^2(phi/2)
  g.hx = sin_diff + 2 * g.sin_s * sq(cos_half_phi);
  g.hy = g.sin_s * g.sin_phi;
  g.hz = g.cos_i + g.cos_s;
  // d_x = sin_i - sin_s cos(phi) = (sin_i - sin_s) + 2 sin_s sin^2(phi/2)
  g.dx = sin_diff + 2 * g.sin_s * sq(sin_half_phi);
  g.dy = -g.hy;
  // cos_i - cos_s = -2 sin((t_i + t_s)/2) sin((t_i - t_s)/2)
  g.dz = -2 * sin_deg(half_sum) * sin_deg(half_diff);
  return g;
}

RefGeometry RefGeometry::from_half_vector(Real theta_i_rad, Real theta_h_rad, Real phi_h_rad) {
  RefGeometry g;
  g.sin_i = std::sin(theta_i_rad);
  g.cos_i = std::cos(theta_i_rad);
  const Real sh = std::sin(theta_h_rad), ch = std::cos(theta_h_rad);
  const Real sp = std::sin(phi_h_rad), cp = std::cos(phi_h_rad);
  const Real cos_d = g.sin_i * sh * cp + g.cos_i * ch;  // w_i . h
  const Real wsx = 2 * cos_d * sh * cp - g.sin_i;
  const Real wsy = 2 * cos_d * sh * sp;
  // w_s.z = sin_i sin(2 theta_h) cos(phi_h) + cos_i cos(2 theta_h), without the cancellation
  // of 2 cos_d cos_h - cos_i near the horizon
  g.cos_s = g.sin_i * std::sin(2 * theta_h_rad) * cp + g.cos_i * std::cos(2 * theta_h_rad);
  g.sin_s = std::hypot(wsx, wsy);
  if (g.sin_s > 0) {
    g.cos_phi = wsx / g.sin_s;
    g.sin_phi = wsy / g.sin_s;
  }
  g.hx = 2 * cos_d * sh * cp;
  g.hy = 2 * cos_d * sh * sp;
  g.hz = 2 * cos_d * ch;
  g.dx = g.sin_i - wsx;
  g.dy = -wsy;
  g.dz = g.cos_i - g.cos_s;
  return g;
}

Real RefGeometry::cos_h() const { return hz / std::sqrt(hz * hz + eta_r2()); }
Real RefGeometry::theta_h_rad() const { return std::atan2(std::sqrt(eta_r2()), hz); }
Real RefGeometry::cos_d() const { return std::sqrt(hx * hx + hy * hy + hz * hz) / 2; }
Real RefGeometry::sin2_d() const { return (dx * dx + dy * dy + dz * dz) / 4; }
Real RefGeometry::theta_d_rad() const {
  return std::atan2(std::sqrt(dx * dx + dy * dy + dz * dz), std::sqrt(hx * hx + hy * hy + hz * hz));
}
Real RefGeometry::h_surface_x() const { return cos_phi_i * hx - sin_phi_i * hy; }
Real RefGeometry::h_surface_y() const { return sin_phi_i * hx + cos_phi_i * hy; }

// ---------------------------------------------------------------------------------------
// Materials
// ---------------------------------------------------------------------------------------

NkTable::NkTable(const std::string& yaml_path) {
  std::ifstream in(yaml_path);
  if (!in) throw std::runtime_error("cannot open " + yaml_path);
  std::string line;
  bool in_nk = false, in_data = false;
  while (std::getline(in, line)) {
    if (line.find("type:") != std::string::npos) {
      in_nk = line.find("tabulated nk") != std::string::npos;
      in_data = false;
      continue;
    }
    if (in_nk && line.find("data:") != std::string::npos) {
      in_data = true;
      continue;
    }
    if (!in_data) continue;
    std::istringstream row(line);
    Real lambda = 0, n = 0, k = 0;
    if (!(row >> lambda >> n >> k)) {
      in_data = false;
      in_nk = false;
      continue;
    }
    rows_.push_back({lambda, n, k});
  }
  if (rows_.size() < 2) throw std::runtime_error("no tabulated nk rows in " + yaml_path);
  std::sort(rows_.begin(), rows_.end());
}

Complex NkTable::at(Real wavelength_um) const {
  if (wavelength_um < min_um() || wavelength_um > max_um())
    throw std::runtime_error("wavelength outside the nk table");
  auto hi = std::lower_bound(rows_.begin(), rows_.end(), wavelength_um,
                             [](const std::vector<Real>& r, Real w) { return r[0] < w; });
  if (hi == rows_.begin()) return {(*hi)[1], (*hi)[2]};
  const auto lo = hi - 1;
  const Real t = (wavelength_um - (*lo)[0]) / ((*hi)[0] - (*lo)[0]);
  return {(*lo)[1] + t * ((*hi)[1] - (*lo)[1]), (*lo)[2] + t * ((*hi)[2] - (*lo)[2])};
}

// ---------------------------------------------------------------------------------------
// Fresnel (eqs 19-22) and polarization factor (eqs 100-104)
// ---------------------------------------------------------------------------------------

Real fresnel_unpolarized(Complex n_c, Real cos_t, Real sin2_t) {
  const Complex n2 = n_c * n_c;
  // principal root: Im(n^2 - sin^2) = 2 n kappa >= 0, so Im(w) >= 0 (the decaying wave)
  const Complex w = std::sqrt(n2 - sin2_t);
  // eq 20
  const Complex r_s = (cos_t - w) / (cos_t + w);
  // eq 19 multiplied through by n: (n^2 cos - sqrt(n^2 - sin^2)) / (n^2 cos + ...)
  const Complex r_p = (n2 * cos_t - w) / (n2 * cos_t + w);
  // eqs 21-22
  return (std::norm(r_s) + std::norm(r_p)) / 2;
}

Real polarization_factor_Q(Complex n_c, const RefGeometry& g) {
  const Complex n2 = n_c * n_c;
  const Complex w_i = std::sqrt(n2 - g.sin_i * g.sin_i);
  const Complex w_s = std::sqrt(n2 - g.sin_s * g.sin_s);
  const Complex n2m1 = n2 - Real(1);
  // cos(phi_s - pi) = -cos(phi), sin(phi_s - pi) = -sin(phi)
  const Real c = -g.cos_phi, s = -g.sin_phi;
  // eq 100
  const Real q_ss = std::norm(n2m1 * c / ((g.cos_i + w_i) * (g.cos_s + w_s)));
  // eq 101
  const Real q_sp = std::norm(n2m1 * w_s * s / ((g.cos_i + w_i) * (n2 * g.cos_s + w_s)));
  // eq 102
  const Real q_ps = std::norm(n2m1 * w_i * s / ((n2 * g.cos_i + w_i) * (g.cos_s + w_s)));
  // eq 103
  const Real q_pp = std::norm(n2m1 * (w_i * w_s * c - n2 * g.sin_i * g.sin_s) /
                              ((n2 * g.cos_i + w_i) * (n2 * g.cos_s + w_s)));
  // eq 104
  return q_ss + q_sp + q_ps + q_pp;
}

// ---------------------------------------------------------------------------------------
// MBK series (eq 113) and renormalization (eq 114)
// ---------------------------------------------------------------------------------------

Real mbk_series(Real g, Real c) {
  if (g <= 0) return 0;
  const Real lg = std::log(g);
  auto t = [&](Real m) { return m * lg - std::lgamma(m + 1) - std::log(m) - c / m - g; };
  // t(m + 1) - t(m), strictly decreasing in m (every term is)
  auto step = [&](Real m) { return lg - std::log(m + 1) - std::log1p(1 / m) + c / (m * (m + 1)); };
  Real mode = 1;
  if (step(1) > 0) {
    Real lo = 1, hi = 2;
    while (step(hi) > 0) {
      lo = hi;
      hi *= 2;
    }
    // step(lo) > 0 >= step(hi): the mode is the smallest m with step(m) <= 0
    while (hi - lo > 1) {
      const Real mid = std::floor((lo + hi) / 2);
      (step(mid) > 0 ? lo : hi) = mid;
    }
    mode = hi;
  }
  const Real t0 = t(mode);
  Real sum = 1;
  // upwards: terms decrease with ratio exp(step(m)) < 1, itself decreasing; stop when the
  // geometric bound of the tail is below 1e-24 of the sum
  for (Real m = mode + 1;; m += 1) {
    const Real term = std::exp(t(m) - t0);
    sum += term;
    const Real r = std::exp(step(m));
    if (term * r / (1 - r) < 1e-24L * sum) break;
  }
  // downwards to m = 1: ratios exp(-step(m - 1)) decrease as m falls
  for (Real m = mode - 1; m >= 1; m -= 1) {
    const Real term = std::exp(t(m) - t0);
    sum += term;
    if (m > 1) {
      const Real r = std::exp(-step(m - 1));
      if (r < 1 && term * r / (1 - r) < 1e-24L * sum) break;
    }
  }
  return std::exp(t0) * sum;
}

Real gaussian_fraction_in_unit_circle(Real beta, Real d) {
  // Guard: the disk of radius 1 - d about the centre lies inside the unit circle, and a 2-D
  // Gaussian puts exp(-beta r^2) outside radius r, so the outside share is below e^-80 here.
  if (beta * sq(1 - d) > 80) return 1;
  const Real sb = std::sqrt(beta);
  std::vector<Real> breaks{0};
  for (Real t = 0.25L / sb; t < kPiL / 2; t *= 2) breaks.push_back(t);
  const Real t_edge = std::acos(d);  // where the chord's upper end crosses the centre
  if (t_edge > 0 && t_edge < kPiL / 2) breaks.push_back(t_edge);
  breaks.push_back(kPiL / 2);
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  // chord at alpha = sin t: |beta_s| <= cos t; across it the Gaussian integrates to erf/erfc
  if (beta >= 1) {
    // narrow: the outside share, then 1 - it (no cancellation: the share is <= ~1/2 here)
    auto out = [&](Real t) {
      const Real ct = std::cos(t);
      return std::exp(-beta * sq(std::sin(t))) *
             (std::erfc(sb * (ct - d)) + std::erfc(sb * (ct + d))) * ct;
    };
    const Real outside =
        std::erfc(sb) + sb / std::sqrt(kPiL) * integrate(out, breaks, 1e-17L, 1e-26L);
    return 1 - outside;
  }
  // wide: the inside share directly (it can be small)
  auto in = [&](Real t) {
    const Real ct = std::cos(t);
    return std::exp(-beta * sq(std::sin(t))) * (std::erf(sb * (ct - d)) + std::erf(sb * (ct + d))) *
           ct;
  };
  return sb / std::sqrt(kPiL) * integrate(in, breaks, 1e-17L);
}

Real mbk_K_series(Real g0, Real a, Real sin_i) {
  if (g0 <= 0) return 1;
  const Real lg = std::log(g0);
  auto log_w = [&](Real m) { return m * lg - std::lgamma(m + 1) - g0; };  // Poisson(m; g0)
  const Real mode = std::max<Real>(1, std::floor(g0));
  const Real l0 = log_w(mode);
  Real sum_w = 0, sum_wp = 0;
  auto add = [&](Real m) {
    const Real w = std::exp(log_w(m) - l0);
    sum_w += w;
    sum_wp += w * gaussian_fraction_in_unit_circle(a / m, sin_i);
    return w;
  };
  add(mode);
  for (Real m = mode + 1;; m += 1)
    if (add(m) < 1e-24L * sum_w && m > g0 + 1) break;
  for (Real m = mode - 1; m >= 1; m -= 1)
    if (add(m) < 1e-24L * sum_w) break;
  // numerator: the whole-plane integral, 1 - exp(-g0), in units of exp(l0)
  const Real whole = -std::expm1(-g0) / std::exp(l0);
  return whole / sum_wp;
}

// ---------------------------------------------------------------------------------------
// Parts
// ---------------------------------------------------------------------------------------

Real sandford_robertson_Ne(Real c, Real cos_i) {
  const Real c2 = c * c, u = 1 - c2;
  // eq 63
  return 2 * c2 /
         (u * cos_i + (2 * c2 + u * u * cos_i * cos_i) / std::sqrt(u * u * cos_i * cos_i + 4 * c2));
}

Real sandford_robertson_inv_Gs(Real b, bool energy_conserving) {
  const Real b2 = b * b;
  // b^2 ln b -> 0 as b -> 0 (guard: ln 0)
  const Real den = b > 0 ? 1 - b2 + 2 * b2 * std::log(b) : 1;
  // eq 40 as printed: (1 - b)^2 (1 + b); energy-conserving: (1 - b)^2 (1 + b)^2 = (1 - b^2)^2
  return (energy_conserving ? sq(1 - b2) : sq(1 - b) * (1 + b)) / den;
}

Real cook_torrance_G(const RefGeometry& g) {
  const Real ch = g.cos_h(), cd = g.cos_d();
  // eq 56
  return std::min({Real(1), 2 * ch * g.cos_s / cd, 2 * ch * g.cos_i / cd});
}

namespace {

// eqs 52-53 (corrected) for projected angles (psi, theta) of a groove with half angle
// h = (theta - psi)/2: A = (sin^2 theta - cos^2 h) / (cos^2 h - cos(2h) sin^2 theta) and
// G = 1 - (1 - sqrt(1 - A^2)) / A = ((1 - A) + sqrt(1 - A^2)) / (1 + sqrt(1 - A^2)).
// Near the horizon A -> 1 and forming 1 - A from A loses every digit (G ~ 1e-10 at
// theta_i = 89.999, theta_s = 89.99999 deg rounds to 0), so 1 - A and 1 + A are taken from
// eq 53's own numerator and denominator, den - num and den + num, written as products:
//   den - num = 2 cos^2 h - sin^2 theta (1 + cos 2h) = 2 cos^2 h cos^2 theta,
//   den + num = sin^2 theta (1 - cos 2h)              = 2 sin^2 h sin^2 theta,
// and sqrt(1 - A^2) = sqrt((den - num)(den + num)) / den.
Real groove_G(Real psi, Real theta) {
  const Real h = (theta - psi) / 2;
  const Real ch2 = sq(std::cos(h)), st2 = sq(std::sin(theta));
  const Real num = st2 - ch2;
  // A <= 0: not masked (eq 52 would exceed 1)
  if (num <= 0) return 1;
  const Real one_minus = 2 * ch2 * sq(std::cos(theta));  // (1 - A) den
  const Real one_plus = 2 * sq(std::sin(h)) * st2;       // (1 + A) den
  const Real den = (one_minus + one_plus) / 2;           // = cos^2 h - cos(2h) sin^2 theta
  // den = 0 only for h = 0 with theta = 90 deg (exact specular on the horizon)
  if (!(den > 0)) return 0;
  const Real root = std::sqrt(one_minus * one_plus);  // sqrt(1 - A^2) den
  return (one_minus + root) / (den + root);
}

}  // namespace

Real torrance_sparrow_G(const RefGeometry& g) {
  const Real eta2 = g.eta_r2();
  // theta_h = 0: A = -1 for any groove direction (not masked)
  if (eta2 == 0) return 1;
  const Real cos_phi_h = g.hx / std::sqrt(eta2);
  // eq 54 unfolded: tan psi_p = -cos(phi_h) tan theta_i
  const Real psi_p = std::atan2(-g.sin_i * cos_phi_h, g.cos_i);
  // eq 55
  const Real theta_p = psi_p + 2 * g.theta_h_rad();
  // masking with (psi_p, theta_p); shadowing is the reversed path (-theta_p, -psi_p)
  return std::min(groove_G(psi_p, theta_p), groove_G(-theta_p, -psi_p));
}

// ---------------------------------------------------------------------------------------
// Quadrature
// ---------------------------------------------------------------------------------------

namespace {

constexpr int kGaussN = 20;

struct GaussRule {
  std::array<Real, kGaussN> x{}, w{};
  GaussRule() {
    for (int k = 0; k < kGaussN; ++k) {
      Real z = std::cos(kPiL * (k + 0.75L) / (kGaussN + 0.5L));
      Real dp = 0;
      for (int it = 0; it < 100; ++it) {
        Real p0 = 1, p1 = z;
        for (int j = 2; j <= kGaussN; ++j) {
          const Real p2 = ((2 * j - 1) * z * p1 - (j - 1) * p0) / j;
          p0 = p1;
          p1 = p2;
        }
        dp = kGaussN * (z * p1 - p0) / (z * z - 1);
        const Real dz = p1 / dp;
        z -= dz;
        if (std::fabs(dz) < 1e-21L) break;
      }
      // recompute the derivative at the converged node
      Real p0 = 1, p1 = z;
      for (int j = 2; j <= kGaussN; ++j) {
        const Real p2 = ((2 * j - 1) * z * p1 - (j - 1) * p0) / j;
        p0 = p1;
        p1 = p2;
      }
      dp = kGaussN * (z * p1 - p0) / (z * z - 1);
      x[k] = z;
      w[k] = 2 / ((1 - z * z) * dp * dp);
    }
  }
};

const GaussRule& gauss() {
  static const GaussRule rule;
  return rule;
}

Real gauss_panel(const std::function<Real(Real)>& f, Real a, Real b) {
  const GaussRule& r = gauss();
  const Real mid = (a + b) / 2, half = (b - a) / 2;
  Real s = 0;
  for (int k = 0; k < kGaussN; ++k) s += r.w[k] * f(mid + half * r.x[k]);
  return s * half;
}

struct Panel {
  Real a, b, halves, err;  // halves: left + right half-panel rules; err: |halves - whole|
  bool operator<(const Panel& o) const { return err < o.err; }  // max-heap on err
};

Panel make_panel(const std::function<Real(Real)>& f, Real a, Real b) {
  const Real m = (a + b) / 2;
  const Real whole = gauss_panel(f, a, b);
  const Real halves = gauss_panel(f, a, m) + gauss_panel(f, m, b);
  return {a, b, halves, std::fabs(halves - whole)};
}

}  // namespace

// Globally adaptive: the panel with the largest error estimate is bisected until the summed
// estimate meets the request or falls to the rounding floor of the panel sums (256 ulp of the
// sum of |panel|: a request below what the integrand's own rounding allows cannot be met, and
// local bisection would split without end there), or a budget of 4000 panels is spent. The
// work is bounded whatever the integrand.
Real integrate(const std::function<Real(Real)>& f, const std::vector<Real>& breaks, Real rel_tol,
               Real abs_tol) {
  constexpr size_t kMaxPanels = 4000;
  std::vector<Panel> heap;
  for (size_t k = 0; k + 1 < breaks.size(); ++k)
    if (breaks[k + 1] > breaks[k]) heap.push_back(make_panel(f, breaks[k], breaks[k + 1]));
  std::make_heap(heap.begin(), heap.end());
  const Real eps = std::numeric_limits<Real>::epsilon();
  Real sum = 0;
  while (!heap.empty()) {
    sum = 0;
    Real err = 0, mag = 0;
    for (const Panel& p : heap) {
      sum += p.halves;
      err += p.err;
      mag += std::fabs(p.halves);
    }
    if (err <= std::max({abs_tol, rel_tol * std::fabs(sum), 256 * eps * mag})) break;
    if (heap.size() >= kMaxPanels) break;
    std::pop_heap(heap.begin(), heap.end());
    const Panel worst = heap.back();
    const Real m = (worst.a + worst.b) / 2;
    if (!(m > worst.a && m < worst.b)) break;  // cannot be split further
    heap.back() = make_panel(f, worst.a, m);
    std::push_heap(heap.begin(), heap.end());
    heap.push_back(make_panel(f, m, worst.b));
    std::push_heap(heap.begin(), heap.end());
  }
  return sum;
}

// ---------------------------------------------------------------------------------------
// Models
// ---------------------------------------------------------------------------------------

RefModel::RefModel(RefSpec spec) : spec_(std::move(spec)) {
  if (!spec_.nk_file.empty()) nk_.emplace_back(spec_.nk_file);
}

Real RefModel::p(const std::string& name) const {
  const auto it = spec_.num.find(name);
  if (it == spec_.num.end())
    throw std::runtime_error("reference model '" + spec_.model + "' needs parameter " + name);
  return it->second;
}

const std::string& RefModel::o(const std::string& name) const {
  const auto it = spec_.opt.find(name);
  if (it == spec_.opt.end())
    throw std::runtime_error("reference model '" + spec_.model + "' needs option " + name);
  return it->second;
}

Complex RefModel::index_at(Real wavelength_um) const {
  if (!nk_.empty()) return nk_.front().at(wavelength_um);
  return {p("n"), p("kappa")};
}

namespace {

// Distributions, from tan^2(theta_h) and cos^4(theta_h) (eqs 42-50).
// eq 42
Real D_cosine(Real k, Real tan2_h) {
  return (k + 2) / (2 * kPiL) * std::exp(-k / 2 * std::log1p(tan2_h));
}
// eq 43
Real D_beckmann(Real m, Real tan2_h, Real cos4_h) {
  return std::exp(-tan2_h / (m * m)) / (kPiL * m * m * cos4_h);
}
// eq 44
Real D_gaussian(Real sigma_g, Real tan2_h, Real cos4_h) {
  return std::exp(-tan2_h / (2 * sigma_g * sigma_g)) / (2 * kPiL * sigma_g * sigma_g * cos4_h);
}
// eq 45: (q-1)(s sqrt2)^(2q-2) / (pi cos^4 ((s sqrt2)^2 + tan^2)^q)
//      = (q-1) / (pi cos^4 2 s^2) (1 + tan^2 / (2 s^2))^-q
Real D_hyper_cauchy(Real s, Real q, Real tan2_h, Real cos4_h) {
  const Real two_s2 = 2 * s * s;
  return (q - 1) / (kPiL * cos4_h * two_s2) * std::exp(-q * std::log1p(tan2_h / two_s2));
}
// eq 46 (unnormalized)
Real D_modified_cauchy(Real B, Real s, Real tan2_h, Real cos_h) {
  return B / (cos_h * (s * s + tan2_h));
}
// eq 48 squared and normalized by eq 41: int 2 pi cos sin / (c^2 cos^2 + sin^2)^2 = pi / c^2
Real D_trowbridge_reitz(Real c, Real tan2_h, Real cos4_h) {
  return c * c / (kPiL * cos4_h * sq(c * c + tan2_h));
}

// eq 40 with a given 1/G_s: F_s = 1/(1 + b^2 tan^2) / G_s = cos^2 / (cos^2 + b^2 sin^2) / G_s
Real F_sandford(Real b, Real inv_Gs, Real cos_t, Real sin2_t) {
  return cos_t * cos_t / (cos_t * cos_t + b * b * sin2_t) * inv_Gs;
}

// eq 57
Real G_beard_maxwell(Real theta_h, Real theta_d, Real omega, Real tau) {
  return (1 + theta_h / omega * std::exp(-2 * theta_d / tau)) / (1 + theta_h / omega);
}

}  // namespace

Real RefModel::eval(Real wavelength_um, const RefGeometry& g, const RefGeometry& k_geometry) const {
  const std::string& m = spec_.model;
  if (m == "mbk" || m == "mbk-polished" || m == "mbk-rough")
    return wave_optics(wavelength_um, g, k_geometry);
  return microfacet(wavelength_um, g);
}

Real RefModel::microfacet(Real wavelength_um, const RefGeometry& g) const {
  const std::string& m = spec_.model;
  const Real ci = g.cos_i, cs = g.cos_s;
  const Real tan2 = g.tan2_h(), cos2 = g.cos2_h(), cos4 = cos2 * cos2, cosh = g.cos_h();
  const Real cos_d = g.cos_d(), sin2_d = g.sin2_d();
  // eq 37
  const Real sigma = 1 / (4 * ci * cs);
  auto F_exact_d = [&] { return fresnel_unpolarized(index_at(wavelength_um), cos_d, sin2_d); };

  if (m == "lambertian") return p("rho_d") / kPiL;  // eq 31
  if (m == "phong") {
    // eq 64 about the mirror direction (documented): base = mirror(w_i) . w_s,
    // 1 - base = |mirror(w_i) - w_s|^2 / 2 = (h_x^2 + h_y^2 + (cos_i - cos_s)^2) / 2; clamped at 0
    const Real one_minus_base = (g.eta_r2() + g.dz * g.dz) / 2;
    const Real k = p("k");
    const Real lobe = one_minus_base >= 1 ? 0 : std::exp(k * std::log1p(-one_minus_base));
    return p("rho_s") * (k + 2) / (2 * kPiL) * lobe + p("rho_d") / kPiL;
  }
  if (m == "blinn-phong") return p("rho_s") * D_cosine(p("k"), tan2) + p("rho_d") / kPiL;  // eq 65
  if (m == "ashikhmin-shirley") {
    const Real k = p("k");
    // eqs 66, 60
    return p("rho_s") * (k + 1) / (4 * (k + 2)) * D_cosine(k, tan2) * F_exact_d() /
               (cos_d * std::max(ci, cs)) +
           p("rho_d") / kPiL;
  }
  if (m == "priest")  // eq 67
    return p("rho_s") * sigma * D_gaussian(p("sigma_g"), tan2, cos4) * F_exact_d();
  if (m == "ward-duer")  // eq 68 (P_w = cos^4 theta_h, eq 61)
    return p("rho_s") * sigma * D_beckmann(p("m"), tan2, cos4) * cos4 + p("rho_d") / kPiL;
  if (m == "torrance-sparrow") {
    const Real th = g.theta_h_rad();
    const Real dist = std::exp(-sq(p("c") * th));
    const Real GT = torrance_sparrow_G(g);
    if (o("form") == "alternate")  // eq 71
      return p("rho_s") * sigma * GT * dist * F_exact_d() + p("rho_d") / kPiL;
    // eq 69: B (rho_s G_T / cos_s exp(-c^2 th^2) F(th_d) + cos_i) / (rho_s F(th_i) / cos_i + cos_i)
    const Real rho_s = p("rho_s");
    const Real F_i = fresnel_unpolarized(index_at(wavelength_um), ci, g.sin_i * g.sin_i);
    return p("B") * (rho_s * GT / cs * dist * F_exact_d() + ci) / (rho_s * F_i / ci + ci);
  }
  if (m == "cook-torrance")  // eq 72
    return 4 * p("rho_s") * sigma * D_beckmann(p("m"), tan2, cos4) * F_exact_d() *
               cook_torrance_G(g) +
           p("rho_d") / kPiL;
  if (m == "cook-torrance-hyper-cauchy")  // eq 138
    return p("rho_s") * D_hyper_cauchy(p("s"), p("q"), tan2, cos4) * cook_torrance_G(g) * sigma *
               F_exact_d() +
           p("rho_d") / kPiL;
  if (m == "wellems")  // Table 3.1: P = 1, D_h, G_T
    return p("rho_s") * sigma * D_hyper_cauchy(p("s"), p("q"), tan2, cos4) * F_exact_d() *
               torrance_sparrow_G(g) +
           p("rho_d") / kPiL;
  if (m == "beard-maxwell") {
    // eq 74 (+ rho_d as printed, 1/sr), D_bm,u eq 46, G_bm eq 57, V_bm eq 58
    const Real G = G_beard_maxwell(g.theta_h_rad(), g.theta_d_rad(), p("omega"), p("tau"));
    return p("rho_s") * sigma * D_modified_cauchy(p("B"), p("s"), tan2, cosh) * G * F_exact_d() +
           p("rho_v") * 2 / (ci + cs) + p("rho_d");
  }
  if (m == "sandford-robertson") {
    const bool ec = o("normalization") == "energy-conserving";
    const Real b = p("b"), c = p("c"), rho_v = p("rho_v"), eps0 = p("epsilon0");
    const Real inv_Gs = sandford_robertson_inv_Gs(b, ec);
    const Real Fs_i = F_sandford(b, inv_Gs, ci, g.sin_i * g.sin_i);
    const Real Fs_s = F_sandford(b, inv_Gs, cs, g.sin_s * g.sin_s);
    // eq 48: c^2 cos^2 + sin^2 = cos^2 (c^2 + tan^2); energy-conserving: its square
    const Real De_u = 1 / (cos2 * (c * c + tan2));
    const Real De = ec ? De_u * De_u : De_u;
    // eqs 73, 62, 63, 59
    return sandford_robertson_Ne(c, ci) * De / (4 * kPiL * cs) * (1 - rho_v * Fs_i - eps0 * Fs_i) +
           rho_v * Fs_i * Fs_s / kPiL;
  }
  if (m == "cook-torrance-volumetric")  // eq 75
    return p("rho_s") * sigma * D_beckmann(p("m"), tan2, cos4) * F_exact_d() * cook_torrance_G(g) +
           2 * p("rho_v") / (ci + cs) + p("rho_d") / kPiL;
  if (m == "cook-torrance-q")  // eq 156: rho_s Q D_b cos^4 / (2 (cos_i + cos_s)^2)
    return p("rho_s") * polarization_factor_Q(index_at(wavelength_um), g) *
           D_beckmann(p("m"), tan2, cos4) * cos4 / (2 * g.hz * g.hz);
  if (m == "microfacet") {
    // eq 38: rho_s P sigma D F G + rho_v V + rho_d / pi
    const std::string& dist = o("distribution");
    Real D = 0;
    if (dist == "beckmann")
      D = D_beckmann(p("m"), tan2, cos4);
    else if (dist == "gaussian")
      D = D_gaussian(p("sigma_g"), tan2, cos4);
    else if (dist == "cosine-lobe")
      D = D_cosine(p("k"), tan2);
    else if (dist == "hyper-cauchy")
      D = D_hyper_cauchy(p("s"), p("q"), tan2, cos4);
    else if (dist == "trowbridge-reitz")
      D = D_trowbridge_reitz(p("c"), tan2, cos4);
    else if (dist == "modified-cauchy")
      D = D_modified_cauchy(p("B"), p("s"), tan2, cosh);
    else if (dist == "beckmann-anisotropic") {
      // eq 49 with tan^2 cos^2 phi_h = h_X^2 / h_z^2, tan^2 sin^2 phi_h = h_Y^2 / h_z^2
      const Real mx = p("m_x"), my = p("m_y");
      const Real X = g.h_surface_x() / g.hz, Y = g.h_surface_y() / g.hz;
      D = std::exp(-(X * X / (mx * mx) + Y * Y / (my * my))) / (kPiL * mx * my * cos4);
    } else if (dist == "cosine-lobe-anisotropic") {
      // eq 50: exponent k_x cos^2 phi_h + k_y sin^2 phi_h (any value at theta_h = 0)
      const Real kx = p("k_x"), ky = p("k_y");
      const Real eta2 = g.eta_r2();
      const Real e = eta2 > 0 ? (kx * sq(g.h_surface_x()) + ky * sq(g.h_surface_y())) / eta2 : kx;
      D = std::sqrt(kx + 2) * std::sqrt(ky + 2) / (2 * kPiL) * std::exp(-e / 2 * std::log1p(tan2));
    } else {
      throw std::runtime_error("unknown distribution " + dist);
    }
    const Real inv_Gs_ec = spec_.num.count("b") ? sandford_robertson_inv_Gs(p("b"), true) : 0;
    const std::string& fres = o("fresnel");
    Real F = 1;
    if (fres == "exact")
      F = F_exact_d();
    else if (fres == "schlick")  // eq 39, 1 - cos = sin^2 / (1 + cos)
      F = p("R0") + (1 - p("R0")) * std::pow(sin2_d / (1 + cos_d), 5);
    else if (fres == "sandford-robertson")
      F = F_sandford(p("b"), inv_Gs_ec, cos_d, sin2_d);
    else if (fres != "none")
      throw std::runtime_error("unknown fresnel " + fres);
    const std::string& geo = o("geometry");
    Real G = 1;
    if (geo == "cook-torrance")
      G = cook_torrance_G(g);
    else if (geo == "torrance-sparrow")
      G = torrance_sparrow_G(g);
    else if (geo == "beard-maxwell")
      G = G_beard_maxwell(g.theta_h_rad(), g.theta_d_rad(), p("omega"), p("tau"));
    else if (geo != "none")
      throw std::runtime_error("unknown geometry " + geo);
    const std::string& pre = o("prefactor");
    Real P = 1;
    if (pre == "4")
      P = 4;
    else if (pre == "ward-duer")
      P = cos4;                           // eq 61
    else if (pre == "ashikhmin-shirley")  // eq 60
      P = (p("k") + 1) / (4 * (p("k") + 2)) / (cos_d * std::max(ci, cs));
    else if (pre != "1")
      throw std::runtime_error("unknown prefactor " + pre);
    const Real sig = o("sigma") == "cross-section" ? sigma : 1;
    const std::string& vol = o("volumetric");
    Real V = 0;
    if (vol == "beard-maxwell")
      V = 2 / (ci + cs);                   // eq 58
    else if (vol == "sandford-robertson")  // eq 59
      V = F_sandford(p("b"), inv_Gs_ec, ci, g.sin_i * g.sin_i) *
          F_sandford(p("b"), inv_Gs_ec, cs, g.sin_s * g.sin_s) / kPiL;
    else if (vol != "none")
      throw std::runtime_error("unknown volumetric " + vol);
    return p("rho_s") * P * sig * D * F * G + p("rho_v") * V + p("rho_d") / kPiL;
  }
  throw std::runtime_error("no reference for model " + m);
}

Real RefModel::asf(Real wavelength_um, const RefGeometry& g) const {
  const std::string& m = spec_.model;
  const Real sigma_s = p("sigma_s_um"), lc = p("lc_um"), lambda = wavelength_um;
  const Real hz = g.hz, eta2 = g.eta_r2();
  if (m == "mbk") {
    // eq 110
    const Real gg = sq(2 * kPiL * sigma_s / lambda) * hz * hz;
    // nu_xy^2 l_c^2 / 4 = (2 pi eta_r / lambda)^2 l_c^2 / 4 = (pi l_c eta_r / lambda)^2
    const Real c = sq(kPiL * lc / lambda) * eta2;
    // eq 113 (without K)
    return kPiL * lc * lc / (lambda * lambda) * mbk_series(gg, c);
  }
  if (m == "mbk-polished")
    // eq 141 / Q: 4 pi^3 l_c^2 sigma_s^2 (cos_i + cos_s)^2 / lambda^4 exp(-(pi l_c eta_r/lambda)^2)
    return 4 * kPiL * kPiL * kPiL * lc * lc * sigma_s * sigma_s * hz * hz / sq(lambda * lambda) *
           std::exp(-sq(kPiL * lc / lambda) * eta2);
  // eq 142 / (K Q)
  return lc * lc / (4 * kPiL * sigma_s * sigma_s * hz * hz) *
         std::exp(-sq(lc / (2 * sigma_s)) * eta2 / (hz * hz));
}

std::string RefModel::renormalization() const {
  // docs/physics.md: renormalize = "energy" (default) | "frozen-g" | "none"; the first
  // release's booleans mean frozen-g (true) and none (false).
  const auto o = spec_.opt.find("renormalize");
  if (o != spec_.opt.end()) return o->second;
  const auto f = spec_.flag.find("renormalize");
  if (f != spec_.flag.end()) return f->second ? "frozen-g" : "none";
  return "energy";
}

Real RefModel::wave_optics(Real wavelength_um, const RefGeometry& g,
                           const RefGeometry& k_geometry) const {
  // sigma_s = 0: the whole reflection is the coherent delta, which has no BRDF value
  if (p("sigma_s_um") == 0) return 0;
  const Real Q = polarization_factor_Q(index_at(wavelength_um), g);
  const std::string r = renormalization();
  Real K = 1;
  if (r == "frozen-g") K = renormalization_K(wavelength_um, k_geometry);
  if (r == "energy") K = energy_K(wavelength_um, std::atan2(k_geometry.sin_i, k_geometry.cos_i));
  // BRDF = K x ASF x Q/2 (documented: the ASF equals the BRDF when F = 1 and Q -> 2F)
  return K * asf(wavelength_um, g) * Q / 2;
}

Real RefModel::coherent_reflectance(Real wavelength_um, Real theta_i_rad) const {
  // exp(-g_s) F(theta_i), g_s = (4 pi sigma_s cos theta_i / lambda)^2
  const Real c = std::cos(theta_i_rad), s = std::sin(theta_i_rad);
  return std::exp(-sq(4 * kPiL * p("sigma_s_um") * c / wavelength_um)) *
         fresnel_unpolarized(index_at(wavelength_um), c, s * s);
}

// Energy K (docs/physics.md): exp(-g_s) + K J = 1, J = the integral over the unit disc of
// ASF Q_ref/2 d alpha d beta (= int ASF Q_ref/2 cos theta_s d omega_s over real directions),
// Q_ref of eqs 100-104 for the lossless conductor n_ref = i |n~|. Written independently of
// lut/physics: a fixed composite 20-node Gauss-Legendre rule in polar coordinates (r, psi)
// about the specular point (-sin theta_i, 0), psi in [0, pi] doubled by the mirror symmetry,
// radial panels graded geometrically out of the lobe centre and into the rim (down to 1e-8 of
// the rim distance; Q_ref ~ 1/cos^2 theta_s there, capped at ~|n~|^2 within 1/(2 |n~|^2)).
Real RefModel::energy_K(Real wavelength_um, Real theta_i_rad) const {
  const auto key = std::make_pair(wavelength_um, theta_i_rad);
  const auto hit = energy_k_cache_.find(key);
  if (hit != energy_k_cache_.end()) return hit->second;
  const Real lambda = wavelength_um, sigma_s = p("sigma_s_um"), lc = p("lc_um");
  const Real si = std::sin(theta_i_rad), ci = std::cos(theta_i_rad);
  const Real gs = sq(4 * kPiL * sigma_s * ci / lambda);
  const Complex n_ref(0, std::abs(index_at(lambda)));
  // lobe width in direction cosines, for the grading only
  Real w = std::sqrt(std::max<Real>(1, gs)) * lambda / (kPiL * lc * std::sqrt(Real(2)));
  if (spec_.model == "mbk-rough") w = 2 * ci * sigma_s * std::sqrt(Real(2)) / lc;
  w = std::min<Real>(w, 1);
  const Real theta_i_deg = theta_i_rad * 180 / kPiL;
  auto radial = [&](Real psi) {
    const Real ux = std::cos(psi), uy = std::sin(psi);
    const Real cu = -si * ux;
    const Real R = -cu + std::sqrt(cu * cu + ci * ci);
    std::vector<Real> br{0};
    for (Real r = w / 8; r < R / 2; r *= 2) br.push_back(r);
    for (Real d = R / 2; d > 1e-8L * R; d /= 2) br.push_back(R - d);
    br.push_back(R);
    Real sum = 0;
    for (size_t b = 0; b + 1 < br.size(); ++b)
      sum += gauss_panel(
          [&](Real r) {
            const Real x = -si + r * ux, y = r * uy;
            const Real rho = std::sqrt(x * x + y * y);
            const Real z = std::sqrt(std::max<Real>(0, 1 - rho * rho));
            const RefGeometry g = RefGeometry::from_degrees(
                theta_i_deg, 0, std::atan2(rho, z) * 180 / kPiL, std::atan2(y, x) * 180 / kPiL);
            return r * asf(lambda, g) * polarization_factor_Q(n_ref, g) / 2;
          },
          br[b], br[b + 1]);
    return sum;
  };
  Real J = 0;
  constexpr int kPsiPanels = 8;
  for (int k = 0; k < kPsiPanels; ++k)
    J += 2 * gauss_panel(radial, kPiL * k / kPsiPanels, kPiL * (k + 1) / kPsiPanels);
  const Real K = -std::expm1(-gs) / J;
  energy_k_cache_.emplace(key, K);
  return K;
}

Real RefModel::renormalization_K(Real wavelength_um, const RefGeometry& g) const {
  const auto key = std::make_pair(wavelength_um, g.sin_i);
  const auto hit = k_cache_.find(key);
  if (hit != k_cache_.end()) return hit->second;
  const std::string& m = spec_.model;
  const Real sigma_s = p("sigma_s_um"), lc = p("lc_um"), lambda = wavelength_um;
  const Real a = sq(kPiL * lc / lambda);
  Real K = 1;
  if (m == "mbk") {
    // g frozen at its specular value (documented): g0 = (4 pi sigma_s cos_i / lambda)^2
    K = mbk_K_series(sq(4 * kPiL * sigma_s * g.cos_i / lambda), a, g.sin_i);
  } else if (m == "mbk-polished") {
    // the m = 1 Gaussian exp(-a eta^2): whole-plane integral 1 (normalized)
    K = 1 / gaussian_fraction_in_unit_circle(a, g.sin_i);
  } else {
    // eq 142 with (cos_i + cos_s) -> 2 cos_i: exp(-(l_c / (2 sigma_s))^2 eta^2 / (2 cos_i)^2)
    K = 1 / gaussian_fraction_in_unit_circle(sq(lc / (4 * sigma_s * g.cos_i)), g.sin_i);
  }
  k_cache_.emplace(key, K);
  return K;
}

// ---------------------------------------------------------------------------------------
// DHR (eq 28)
// ---------------------------------------------------------------------------------------

Real reference_dhr(const RefModel& model, Real wavelength_um, Real theta_i_deg, Real lobe_rad,
                   Real rel_tol) {
  const Real ti = theta_i_deg * kDegToRad;
  const Real si = std::sin(ti), ci = std::cos(ti);
  // w_s.z = sin_i sin(2 th) cos(ph) + cos_i cos(2 th) > 0: all of phi_h up to
  // th = (pi/2 - ti)/2, none beyond th = (pi/2 + ti)/2
  const Real th_full = (kPiL / 2 - ti) / 2, th_max = (kPiL / 2 + ti) / 2;
  auto phi_max = [&](Real th) -> Real {
    const Real den = si * std::sin(2 * th);
    const Real num = -ci * std::cos(2 * th);
    if (den <= 0) return num < 0 ? kPiL : 0;
    const Real c0 = num / den;
    if (c0 <= -1) return kPiL;
    if (c0 >= 1) return 0;
    return std::acos(c0);
  };
  auto outer = [&](Real th) -> Real {
    const Real pm = phi_max(th);
    if (pm <= 0) return 0;
    auto inner = [&](Real ph) -> Real {
      const RefGeometry g = RefGeometry::from_half_vector(ti, th, ph);
      if (g.cos_s <= 0) return 0;
      // d omega_s = 4 cos(theta_d) d omega_h
      return model.eval(wavelength_um, g) * g.cos_s * 4 * g.cos_d();
    };
    // mirror symmetry phi_h -> -phi_h (isotropic, phi_i = 0)
    return 2 * std::sin(th) * integrate(inner, {0, pm / 4, pm / 2, 3 * pm / 4, pm}, rel_tol / 10);
  };
  std::vector<Real> breaks{0, th_max};
  for (Real t = lobe_rad / 4; t < th_max; t *= 2) breaks.push_back(t);
  if (th_full > 0) breaks.push_back(th_full);
  std::sort(breaks.begin(), breaks.end());
  breaks.erase(std::unique(breaks.begin(), breaks.end()), breaks.end());
  return integrate(outer, breaks, rel_tol);
}

}  // namespace brdf::xcheck
