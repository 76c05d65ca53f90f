#pragma once
// A hand-built correction table whose every entry is known in closed form, for the runtime
// tests: three monochromatic bands, a Lambertian paint, a glossy material whose log2 solar
// term is a polynomial (so tricubic interpolation reproduces it exactly) with a linear
// emissivity in theta_s, and a material whose solar term is dropped. Planck and brightness
// temperature are computed here in long double, independently of lut/physics.
#include <cmath>
#include <vector>

#include "lut/runtime/correction_table.h"

namespace brdf::rt::testing {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr double kDeg = kPi / 180.0;

// eq 23 in long double: L_B = 2 h c^2 / lambda^5 / (exp(h c / (lambda k T)) - 1),
// W m^-2 sr^-1 um^-1 for lambda in um.
inline double planck_ld(double lambda_um, double T) {
  const long double h = 6.62607015e-34L, c = 299792458.0L, k = 1.380649e-23L;
  const long double l = lambda_um * 1e-6L;
  return static_cast<double>(2 * h * c * c / (l * l * l * l * l) /
                             std::expm1(h * c / (l * k * static_cast<long double>(T))) * 1e-6L);
}

// eq 5 in long double.
inline double bt_ld(double lambda_um, double L) {
  const long double h = 6.62607015e-34L, c = 299792458.0L, k = 1.380649e-23L;
  const long double l = lambda_um * 1e-6L;
  const long double c1 = 2 * h * c * c / (l * l * l * l * l) * 1e-6L;
  return static_cast<double>(h * c / (k * l) / std::log1p(c1 / static_cast<long double>(L)));
}

struct Fixture {
  CorrectionTable table;
  // Closed forms behind the tables.
  std::vector<double> tau = {0.9, 0.95, 0.85}, path = {0.4, 0.3, 0.5}, down = {3.0, 4.0, 5.0},
                      sun = {0.6, 0.3, 0.15}, sat = {40.0, 40.0, 40.0};
  std::vector<double> paint_rho = {0.05, 0.1, 0.08};
  std::vector<double> v0 = {1.0, 0.8, 0.6}, v1 = {0.5, 0.4, 0.3}, off = {1.0, 0.5, 0.0};
  double floor = 1e-8;
  double dropped_eps = 0.9;

  // Solar-table coordinates (p, q): half-vector slopes, the lobe centred on the specular
  // direction p = q = 0.
  static double c0(double /*theta_i*/, double p, double q) { return -8.0 * (p * p + q * q); }
  static double c1(double theta_i, double, double) { return theta_i; }
  double gloss_solar(std::size_t b, double ti, double aa, double bb) const {
    return std::exp2(off[b] + c0(ti, aa, bb) * v0[b] + c1(ti, aa, bb) * v1[b]) - floor;
  }
  static double gloss_eps(double theta_s) { return 0.03 + 0.02 * theta_s; }

  Fixture() {
    CorrectionTable& t = table;
    t.center_um = {8.0, 10.0, 12.0};
    t.fwhm_um = {0.0, 0.0, 0.0};
    t.theta_i_lo = 20 * kDeg;
    t.theta_i_hi = 50 * kDeg;
    t.theta_s_lo = 0;
    t.theta_s_hi = 40 * kDeg;
    t.glint_threshold = 0.1;
    const std::uint32_t nb = 3;
    std::vector<double> atm;
    for (std::uint32_t b = 0; b < nb; ++b)
      atm.insert(atm.end(), {tau[b], path[b], down[b], sun[b], sat[b]});
    t.atmosphere = ScaledColumns::encode(nb, kAtmosphereColumns, atm);

    // Brightness tables over 150..450 K, 64 segments per octave.
    t.bt.segment_shift = 17;
    t.bt.t_lo_K = 150;
    t.bt.t_hi_K = 450;
    for (std::uint32_t b = 0; b < nb; ++b) {
      std::uint32_t first = 0, count = 0;
      bt_node_range(static_cast<float>(planck_ld(t.center_um[b], 150)),
                    static_cast<float>(planck_ld(t.center_um[b], 450)), t.bt.segment_shift, &first,
                    &count);
      t.bt.first.push_back(first);
      t.bt.count.push_back(count);
      t.bt.offset.push_back(static_cast<std::uint32_t>(t.bt.values.size()));
      for (std::uint32_t j = 0; j < count; ++j) {
        const double L = bt_node_radiance(t.bt, b, j);
        t.bt.values.push_back(
            static_cast<std::uint32_t>(std::llround(bt_ld(t.center_um[b], L) * 65536.0)));
      }
    }

    MaterialTable paint;
    paint.name = "paint";
    paint.solar = SolarKind::kLambertian;
    std::vector<double> lam, eps;
    for (std::uint32_t b = 0; b < nb; ++b) {
      lam.push_back(sun[b] * paint_rho[b] / kPi);
      eps.push_back(1.0 - paint_rho[b]);
    }
    paint.lambertian = ScaledColumns::encode(1, nb, lam);
    paint.eps = ScaledColumns::encode(1, nb, eps);
    t.materials.push_back(paint);

    MaterialTable gloss;
    gloss.name = "gloss";
    gloss.solar = SolarKind::kTable;
    gloss.axis_theta_i = {t.theta_i_lo, t.theta_i_hi, 4};
    // Linear axes: tricubic interpolation is exact for c0 (degree 2) and c1 (degree 1).
    const SlopeBox box = slope_box(t.theta_i_lo, t.theta_i_hi, t.theta_s_hi);
    gloss.axis_p = {box.p_lo, box.p_hi, 9};
    gloss.axis_q = {0, box.q_hi, 5};
    std::vector<double> basis;
    for (std::uint32_t i = 0; i < 4; ++i)
      for (std::uint32_t j = 0; j < 9; ++j)
        for (std::uint32_t k = 0; k < 5; ++k) {
          const double ti = gloss.axis_theta_i.node(i), aa = gloss.axis_p.node(j),
                       bb = gloss.axis_q.node(k);
          basis.push_back(c0(ti, aa, bb));
          basis.push_back(c1(ti, aa, bb));
        }
    gloss.basis = ScaledColumns::encode(4 * 9 * 5, 2, basis);
    std::vector<double> w = v0;
    w.insert(w.end(), v1.begin(), v1.end());
    gloss.weights = ScaledColumns::encode(2, nb, w);
    gloss.offset = ScaledColumns::encode(1, nb, off);
    gloss.floor_radiance = floor;
    gloss.emissivity = EmissivityKind::kTable;
    gloss.axis_theta_s = {0, t.theta_s_hi, 5};
    std::vector<double> ge;
    for (std::uint32_t j = 0; j < 5; ++j)
      for (std::uint32_t b = 0; b < nb; ++b) ge.push_back(gloss_eps(gloss.axis_theta_s.node(j)));
    gloss.eps = ScaledColumns::encode(5, nb, ge);
    t.materials.push_back(gloss);

    MaterialTable dropped;
    dropped.name = "dropped";
    dropped.solar = SolarKind::kNone;
    dropped.eps = ScaledColumns::encode(1, nb, {dropped_eps, dropped_eps, dropped_eps});
    t.materials.push_back(dropped);
  }
};

}  // namespace brdf::rt::testing
