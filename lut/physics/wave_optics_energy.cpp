// The coherent part of the MBK family and its energy renormalization K (wave_optics.h).
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <memory>
#include <mutex>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/fresnel.h"
#include "lut/physics/reflectance.h"
#include "lut/physics/wave_optics.h"

namespace brdf::phys {

namespace {

using cd = std::complex<double>;

// x / (1 - exp(-x)), 1 at x = 0 (the ratio g_s / (1 - exp(-g_s)) of the sigma_s -> 0 limit).
double x_over_one_minus_exp(double x) { return x > 0.0 ? x / -std::expm1(-x) : 1.0; }

}  // namespace

double mbk_coherent_reflectance(double sigma_s_um, double wavelength_um, double theta_rad,
                                cd index) {
  const double t = std::clamp(theta_rad, 0.0, 0.5 * kPi);
  const double c = t == 0.5 * kPi ? 0.0 : std::cos(t);
  // decision 1: exp(-g_s) F(theta), g_s of eq 110 at specular
  return std::exp(-mbk_specular_roughness_g(sigma_s_um, wavelength_um, c)) *
         fresnel_unpolarized(c, index);
}

cd mbk_lossless_reference_index(cd index) { return {0.0, std::abs(index)}; }

double mbk_normalized_asf(MbkForm form, const MbkSurface& s, double wavelength_um,
                          const ScatterGeometry& g) {
  const double ci = g.cos_theta_i, cs = g.cos_theta_s;
  const double gs = mbk_specular_roughness_g(s.sigma_s_um, wavelength_um, ci);
  const double l = s.lc_um / wavelength_um;
  const double a = mbk_lobe_exponent(s.lc_um, wavelength_um, g.eta_r);
  // g / g_s = ((c_i + c_s) / (2 c_i))^2, exact (eq 110), free of sigma_s.
  const double ratio = (ci + cs) / (2.0 * ci);
  const double g_over_gs = ratio * ratio;
  switch (form) {
    case MbkForm::kPolished:
      // eq 141 / Q over (1 - exp(-g_s)): g pi l^2 exp(-a) / (1 - exp(-g_s))
      return g_over_gs * x_over_one_minus_exp(gs) * kPi * l * l * std::exp(-a);
    case MbkForm::kVeryRough: return mbk_very_rough_asf(s, g) / -std::expm1(-gs);
    case MbkForm::kSeries:
    default: {
      // Limit sigma_s -> 0: the series is g exp(-a) (1 + O(g)); ASF / (1 - exp(-g_s)) ->
      // (g / g_s) pi l^2 exp(-a).
      if (!(gs > 0.0)) return g_over_gs * kPi * l * l * std::exp(-a);
      const double rough = mbk_roughness_g(s.sigma_s_um, wavelength_um, ci, cs);
      const double log_series = mbk_series_log(rough, a).log_value;
      // eq 113 / (1 - exp(-g_s)), in logs (log(1 - exp(-g_s)) without cancellation)
      return kPi * l * l * std::exp(log_series - std::log(-std::expm1(-gs)));
    }
  }
}

MbkEnergyIntegral mbk_incoherent_energy(MbkForm form, const MbkSurface& s, double wavelength_um,
                                        double theta_i_rad, cd reference_index, double rel_tol) {
  auto f = [&](const ScatterGeometry& g) {
    return mbk_normalized_asf(form, s, wavelength_um, g) * 0.5 *
           polarization_factor(g, reference_index);
  };
  ReflectanceOptions o;
  o.rel_tol = rel_tol;
  o.abs_tol = 0.0;
  const ReflectanceResult r =
      dhr(f, mbk_lobe_width_rad(form, s, wavelength_um, theta_i_rad), theta_i_rad, 0.0, o);
  return {r.value, r.error_estimate, r.evaluations, r.converged};
}

// Relative accuracy of the energy integral behind each K (K to ~1e-8).
constexpr double kEnergyRelTol = 1e-8;

double mbk_energy_K(MbkForm form, const MbkSurface& s, double wavelength_um, double theta_i_rad,
                    cd reference_index) {
  // Guard: grazing incidence, g_s = 0 while the lobe keeps energy: 1 - exp(-g_s) = 0 and K = 0
  // (the surface is a mirror there); also the limit of K as theta_i -> 90 deg.
  if (!(theta_i_rad < 0.5 * kPi)) return 0.0;
  const MbkEnergyIntegral e =
      mbk_incoherent_energy(form, s, wavelength_um, theta_i_rad, reference_index, kEnergyRelTol);
  // decision 2: exp(-g_s) + K (1 - exp(-g_s)) E = 1
  return e.value > 0.0 ? 1.0 / e.value : 0.0;
}

// ---------------------------------------------------------------------------------------------
// The on-demand table

namespace {

constexpr int kBasePanels = 6;
constexpr int kNodes = 9;  // Chebyshev-Lobatto nodes per panel (the even ones: 5-node subset)
// Absolute tolerance on the 5-node interpolant; the 9-node one used is far better (measured
// 4e-7 to 8e-7 at this setting where the 5-node error is 1e-3; tests enforce 2e-6).
constexpr double kPanelTolerance = 1e-3;
constexpr double kMinPanelWidthRad = 1e-4;

// Lobatto node j of [a, b] (j = 0 at a).
double lobatto_node(double a, double b, int j, int n) {
  return 0.5 * (a + b) - 0.5 * (b - a) * std::cos(kPi * j / (n - 1));
}

// Barycentric interpolation on n Chebyshev-Lobatto nodes of [a, b] (weights (-1)^j, halved at
// the ends), values v[0..n-1].
double lobatto_interpolate(double a, double b, const double* v, int n, double x) {
  double num = 0.0, den = 0.0;
  for (int j = 0; j < n; ++j) {
    const double xj = lobatto_node(a, b, j, n);
    const double d = x - xj;
    if (d == 0.0) return v[j];
    double w = (j % 2 == 0) ? 1.0 : -1.0;
    if (j == 0 || j == n - 1) w *= 0.5;
    num += w / d * v[j];
    den += w / d;
  }
  return num / den;
}

struct Panel {
  double a = 0, b = 0;
  std::array<double, kNodes> v{};
};

}  // namespace

struct MbkEnergyKTable::Impl {
  Impl(MbkForm f, MbkSurface s, double w, cd n)
      : form(f), surface(s), wavelength_um(w), reference_index(n) {}
  MbkForm form;
  MbkSurface surface;
  double wavelength_um;
  cd reference_index;
  std::array<std::once_flag, kBasePanels> once;
  std::array<std::vector<Panel>, kBasePanels> panels;  // leaves, in order
  mutable std::mutex count_mutex;
  long computed = 0;

  double K(double t) {
    {
      std::lock_guard<std::mutex> lock(count_mutex);
      ++computed;
    }
    return mbk_energy_K(form, surface, wavelength_um, t, reference_index);
  }

  // Panel [a, b] with its end values known; bisected while the nested 5-node interpolant
  // misses the other 4 nodes by more than the tolerance.
  void build(double a, double b, double ka, double kb, std::vector<Panel>& out) {
    Panel p;
    p.a = a;
    p.b = b;
    p.v[0] = ka;
    p.v[kNodes - 1] = kb;
    for (int j = 1; j < kNodes - 1; ++j) p.v[j] = K(lobatto_node(a, b, j, kNodes));
    std::array<double, 5> even{};
    for (int j = 0; j < 5; ++j) even[j] = p.v[2 * j];
    double err = 0.0;
    for (int j = 1; j < kNodes; j += 2)
      err = std::max(
          err, std::fabs(lobatto_interpolate(a, b, even.data(), 5, lobatto_node(a, b, j, kNodes)) -
                         p.v[j]));
    if (err <= kPanelTolerance || b - a <= kMinPanelWidthRad) {
      out.push_back(p);
      return;
    }
    const double mid = 0.5 * (a + b);
    // The centre node (j = 4) is the midpoint: reuse it.
    build(a, mid, ka, p.v[kNodes / 2], out);
    build(mid, b, p.v[kNodes / 2], kb, out);
  }

  const std::vector<Panel>& base(int k) {
    std::call_once(once[k], [&] {
      const double w = 0.5 * kPi / kBasePanels;
      const double a = k * w, b = (k + 1 == kBasePanels) ? 0.5 * kPi : (k + 1) * w;
      build(a, b, K(a), K(b), panels[k]);
    });
    return panels[k];
  }
};

MbkEnergyKTable::MbkEnergyKTable(MbkForm form, MbkSurface s, double wavelength_um,
                                 cd reference_index)
    : impl_(std::make_unique<Impl>(form, s, wavelength_um, reference_index)) {}

MbkEnergyKTable::~MbkEnergyKTable() = default;

double MbkEnergyKTable::operator()(double theta_i_rad) const {
  const double t = std::clamp(theta_i_rad, 0.0, 0.5 * kPi);
  const double w = 0.5 * kPi / kBasePanels;
  const int k = std::min(kBasePanels - 1, static_cast<int>(t / w));
  const std::vector<Panel>& leaves = impl_->base(k);
  auto it = std::upper_bound(leaves.begin(), leaves.end(), t,
                             [](double x, const Panel& p) { return x < p.b; });
  if (it == leaves.end()) it = std::prev(leaves.end());
  return std::max(0.0, lobatto_interpolate(it->a, it->b, it->v.data(), kNodes, t));
}

long MbkEnergyKTable::nodes_computed() const {
  std::lock_guard<std::mutex> lock(impl_->count_mutex);
  return impl_->computed;
}

}  // namespace brdf::phys
