// The cross-check's reference must itself be right: each of its delicate pieces is checked here
// against closed forms and against a second, differently derived computation (no library code).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "tests/crosscheck/reference_models.h"

namespace brdf::xcheck {
namespace {

Real rel(Real a, Real b) { return std::fabs(a - b) / std::fabs(b); }

TEST(ReferenceSelfCheck, GaussLegendreIsExactForPolynomialsOfDegree39) {
  // 20 nodes integrate degree <= 39 exactly; tolerance 1e-18 relative
  const Real v = integrate([](Real x) { return std::pow(x, 39); }, {0, 1}, 1e-19L);
  EXPECT_LT(rel(v, 1.0L / 40), 1e-18L);
}

TEST(ReferenceSelfCheck, GaussianFractionCentredIsOneMinusExp) {
  // centred disk: 1 - exp(-beta) exactly; tolerance 1e-16 relative
  for (Real beta : {1e-4L, 0.1L, 1.0L, 7.0L, 1e3L, 1e6L}) {
    EXPECT_LT(rel(gaussian_fraction_in_unit_circle(beta, 0), -std::expm1(-beta)), 1e-16L) << beta;
  }
}

TEST(ReferenceSelfCheck, GaussianFractionMatchesPolarRings) {
  // Second derivation: rings about the centre; a ring of radius r = 1 - d + x lies inside the
  // circle along an arc 2 acos(c), c = (r^2 + d^2 - 1) / (2 r d), for 0 < x < 2d. The arc is
  // taken as 4 atan2(sqrt(1 - c), sqrt(1 + c)) with 1 + c = x (x + 2) / (2 r d) and
  // 1 - c = (2d - x)(2 - 2d + x) / (2 r d) in factored form, so that c near -1 and 1 (the
  // square-root ends of the arc) keeps full accuracy; formed from r^2 + d^2 - 1 it would carry
  // rounding noise of 1e-19 / (2 r d) into a square root. Tolerance 1e-15 relative.
  for (Real beta : {0.05L, 1.0L, 30.0L, 2e4L})
    for (Real d : {0.1L, 0.5L, 0.9L, 0.999L}) {
      const Real full = -std::expm1(-beta * (1 - d) * (1 - d));
      auto ring = [&](Real x) {
        const Real r = 1 - d + x;
        const Real one_plus = x * (x + 2);                     // (1 + c) 2 r d = (r + d)^2 - 1
        const Real one_minus = (2 * d - x) * (2 - 2 * d + x);  // (1 - c) 2 r d = 1 - (r - d)^2
        const Real arc = 4 * std::atan2(std::sqrt(std::max(one_minus, Real(0))),
                                        std::sqrt(std::max(one_plus, Real(0))));
        return beta / kPiL * std::exp(-beta * r * r) * arc * r;
      };
      std::vector<Real> br{0};
      const Real w = 1 / std::sqrt(beta);
      for (Real x = w / 8; x < 2 * d; x += w / 2) br.push_back(x);
      br.push_back(2 * d);
      const Real rings = full + integrate(ring, br, 1e-17L);
      EXPECT_LT(rel(gaussian_fraction_in_unit_circle(beta, d), rings), 1e-15L) << beta << " " << d;
    }
}

TEST(ReferenceSelfCheck, MbkSeriesAgainstDirectSumAndEiAsymptotics) {
  // direct forward sum of every term (same term formula, no mode search or truncation), 1e-16 rel.
  for (auto [g, c] :
       {std::pair<Real, Real>{1e-4L, 0.0L}, {0.5L, 2.0L}, {5.0L, 1e4L}, {30.0L, 3.0L}}) {
    Real direct = 0, term_log = 0;
    for (int m = 1; m < 40000; ++m) {
      term_log = m * std::log(g) - std::lgamma(Real(m) + 1) - std::log(Real(m)) - c / m - g;
      direct += std::exp(term_log);
    }
    EXPECT_LT(rel(mbk_series(g, c), direct), 1e-16L) << g << " " << c;
  }
  // c = 0: S = exp(-g) (Ei(g) - gamma - ln g) -> (1/g) sum_k k!/g^k for large g
  const Real g = 2000;
  Real asym = 0, t = 1 / g;
  for (int k = 0; k < 60; ++k) {
    asym += t;
    t *= (k + 1) / g;
  }
  // long double: the exponents m ln g and lgamma(m + 1) are ~1.5e4 at the mode, so each term
  // carries ~1e-15 absolute error in its exponent; tolerance 1e-15 relative
  EXPECT_LT(rel(mbk_series(g, 0), asym), 1e-15L);
}

TEST(ReferenceSelfCheck, MbkKCentredHasClosedFormTerms) {
  // d = 0: P_m = 1 - exp(-a/m); K = (1 - e^-g0) / sum_m Poisson(m; g0) (1 - e^(-a/m)). 1e-15 rel.
  for (Real g0 : {1e-4L, 1.0L, 50.0L, 2000.0L})
    for (Real a : {0.3L, 40.0L, 5e4L}) {
      Real den = 0;
      for (int m = 1; m < 6000; ++m)
        den += std::exp(m * std::log(g0) - std::lgamma(Real(m) + 1) - g0) * -std::expm1(-a / m);
      EXPECT_LT(rel(mbk_K_series(g0, a, 0), -std::expm1(-g0) / den), 1e-15L) << g0 << " " << a;
    }
}

TEST(ReferenceSelfCheck, QEqualsTwoFAtExactSpecular) {
  // seed below eq 104: theta_i = theta_s, phi_s = 180 deg gives Q = F_s + F_p = 2F. 1e-17 rel.
  for (Complex n : {Complex(4, 10), Complex(0.25L, 3), Complex(1.4L, 0), Complex(1.5L, 1)})
    for (Real t : {0.0L, 20.0L, 56.3L, 80.0L, 89.999L}) {
      const RefGeometry g = RefGeometry::from_degrees(t, 0, t, 180);
      const Real F = fresnel_unpolarized(n, g.cos_i, g.sin_i * g.sin_i);
      EXPECT_LT(rel(polarization_factor_Q(n, g), 2 * F), 1e-17L) << n << " " << t;
    }
  // normal incidence |(n - 1)/(n + 1)|^2, and F_p = 0 at Brewster for kappa = 0
  EXPECT_LT(rel(fresnel_unpolarized(Complex(4, 10), 1, 0),
                std::norm((Complex(4, 10) - Real(1)) / (Complex(4, 10) + Real(1)))),
            1e-18L);
  const Real tb = std::atan(1.5L);
  const Real Fb = fresnel_unpolarized(Complex(1.5L, 0), std::cos(tb), std::sin(tb) * std::sin(tb));
  const Real rs = (std::cos(tb) - std::sqrt(2.25L - std::sin(tb) * std::sin(tb))) /
                  (std::cos(tb) + std::sqrt(2.25L - std::sin(tb) * std::sin(tb)));
  EXPECT_LT(rel(Fb, rs * rs / 2), 1e-17L);
}

TEST(ReferenceSelfCheck, HalfAngleGeometryAgreesWithEqs34And35) {
  // where the acos forms are well conditioned (theta_d, theta_h > 0.05 rad): 1e-15 absolute
  std::mt19937_64 rng(7);
  auto u = [&] { return static_cast<Real>(rng() >> 11) * 0x1p-53L; };
  for (int k = 0; k < 2000; ++k) {
    const Real ti = 89 * u(), ts = 89 * u(), ps = 360 * u(), pi = 360 * u();
    const RefGeometry g = RefGeometry::from_degrees(ti, pi, ts, ps);
    const Real cphi = cos_deg(ps - pi);
    // eq 34
    const Real td = std::acos(g.cos_i * g.cos_s + g.sin_i * g.sin_s * cphi) / 2;
    // eq 35
    const Real th = std::acos((g.cos_i + g.cos_s) / (2 * std::cos(td)));
    if (td < 0.05L || th < 0.05L) continue;
    EXPECT_NEAR(static_cast<double>(g.theta_d_rad()), static_cast<double>(td), 1e-15);
    EXPECT_NEAR(static_cast<double>(g.theta_h_rad()), static_cast<double>(th), 1e-15);
    // eq 146: tan^2 theta_h = eta_r^2 / (cos_i + cos_s)^2 with eq 99's eta_r
    const Real eta2 = g.sin_i * g.sin_i + g.sin_s * g.sin_s + 2 * g.sin_i * g.sin_s * cphi;
    EXPECT_LT(rel(std::tan(th) * std::tan(th), eta2 / (g.hz * g.hz)), 1e-12L);
  }
}

TEST(ReferenceSelfCheck, CorrectedTorranceSparrowGEqualsBlinnG) {
  // the documented claim (G_T of corrected eqs 52-55 is identically eq 56), from the
  // projected-angle evaluation, including 1e-7 rad from the horizon where G ~ 1e-10. Relative
  // 1e-11: the projected angle theta_p = psi_p + 2 theta_h carries ~1e-19 rad of rounding,
  // which is 1e-19 / cos(theta_p) relative in cos(theta_p) (measured worst 1.7e-12)
  std::mt19937_64 rng(11);
  auto u = [&] { return static_cast<Real>(rng() >> 11) * 0x1p-53L; };
  Real worst = 0;
  for (int k = 0; k < 20000; ++k) {
    const Real ti = k % 10 == 0 ? 89.999L : 90 * u(), ts = k % 7 == 0 ? 89.99999L : 90 * u();
    const RefGeometry g = RefGeometry::from_degrees(ti, 0, ts, 360 * u());
    const Real ct = cook_torrance_G(g);
    ASSERT_GT(ct, 0) << ti << " " << ts;
    worst = std::max(worst, std::fabs(torrance_sparrow_G(g) - ct) / ct);
  }
  EXPECT_LT(worst, 1e-11L);
}

TEST(ReferenceSelfCheck, SandfordRobertsonEnergyConservingNormalization) {
  // rho_v = epsilon0 = 0: DHR = N_e int D_e / (4 pi) d omega_s = 1 exactly when eq 63 normalizes
  // the squared distribution (documented); as printed (eq 48 unsquared) it falls short.
  for (Real c : {0.05L, 0.5L}) {
    RefSpec s{"sandford-robertson",
              {{"rho_v", 0}, {"epsilon0", 0}, {"b", 0.5L}, {"c", c}},
              {{"normalization", "energy-conserving"}},
              {},
              ""};
    const RefModel ec(s);
    s.opt["normalization"] = "as-printed";
    const RefModel ap(s);
    for (Real t : {0.0L, 85.0L}) {
      EXPECT_LT(rel(reference_dhr(ec, 10, t, c, 1e-11L), 1), 1e-10L) << c << " " << t;
      EXPECT_LT(reference_dhr(ap, 10, t, c, 1e-8L), 0.999L) << c << " " << t;
    }
  }
  // hemispherical mean of F_s with the energy-conserving 1/G_s: (1/pi) int F_s cos d omega = 1
  for (Real b : {0.0L, 0.3L, 0.9L}) {
    const Real inv = sandford_robertson_inv_Gs(b, true);
    auto f = [&](Real t) {
      const Real c = std::cos(t), s = std::sin(t);
      return 2 * c * c / (c * c + b * b * s * s) * inv * c * s;
    };
    EXPECT_LT(rel(integrate(f, {0, 0.5L, 1, 1.3L, kPiL / 2}, 1e-18L), 1), 1e-17L) << b;
  }
}

}  // namespace
}  // namespace brdf::xcheck
