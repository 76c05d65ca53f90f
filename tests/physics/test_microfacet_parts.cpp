// Parts of the microfacet form (eq 38): distributions (eqs 41-50), sigma (37), geometric
// attenuation (52-57), volumetric terms (58-59) and pre-factors (60-63), each alone against
// normalization identities, hand-derived limits and the seed's statements.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/fresnel.h"
#include "lut/physics/geometry.h"
#include "lut/physics/microfacet.h"

namespace brdf::phys {
namespace {

// ---------------------------------------------------------------------------------------
// Adaptive Gauss-Kronrod (7/15) quadrature, written for these tests.
// ---------------------------------------------------------------------------------------
constexpr double kXgk[8] = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
constexpr double kWgk[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                           0.381830050505118944950369775488975,
                           0.417959183673469387755102040816327};

using Fn = std::function<double(double)>;

double adaptive_gk(const Fn& f, double a, double b, double abs_tol, int depth = 0) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  const double fc = f(c);
  double rk = fc * kWgk[7], rg = fc * kWg[3];
  for (int j = 0; j < 7; ++j) {
    const double x = h * kXgk[j];
    const double s = f(c - x) + f(c + x);
    rk += kWgk[j] * s;
    if (j % 2 == 1) rg += kWg[j / 2] * s;
  }
  const double result = rk * h, err = std::fabs((rk - rg) * h);
  if (err <= std::max(abs_tol, 1e-15 * std::fabs(result)) || depth >= 30) return result;
  return adaptive_gk(f, a, c, 0.5 * abs_tol, depth + 1) +
         adaptive_gk(f, c, b, 0.5 * abs_tol, depth + 1);
}

// Integral over [a, b] split at width * 2^j (j = -3...), so that a lobe of that width at a
// (and its tails) are resolved however narrow it is.
double integrate_lobe(const Fn& f, double a, double b, double width, double abs_tol) {
  std::vector<double> pts = {a};
  for (double d = width / 8; a + d < b; d *= 2.0) pts.push_back(a + d);
  pts.push_back(b);
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i)
    sum += adaptive_gk(f, pts[i], pts[i + 1], abs_tol / static_cast<double>(pts.size()));
  return sum;
}

// eq 41 for an isotropic D given as a function of (cos, sin) of theta_h.
double eq41_isotropic(const std::function<double(double, double)>& D, double width) {
  const Fn integrand = [&](double t) {
    return D(std::cos(t), std::sin(t)) * std::cos(t) * std::sin(t);
  };
  return kTwoPi * integrate_lobe(integrand, 0.0, kPi / 2, width, 1e-13);
}

// eq 41 for an anisotropic D(cos, sin, phi_h).
double eq41_anisotropic(const std::function<double(double, double, double)>& D, double width) {
  const Fn outer = [&](double phi) {
    const Fn inner = [&](double t) {
      return D(std::cos(t), std::sin(t), phi) * std::cos(t) * std::sin(t);
    };
    return integrate_lobe(inner, 0.0, kPi / 2, width, 1e-13);
  };
  return adaptive_gk(outer, 0.0, kTwoPi, 1e-12);
}

// ---------------------------------------------------------------------------------------
// eq 41: normalized distributions integrate to 1
// ---------------------------------------------------------------------------------------

// Tolerance for every eq 41 check: 1e-9 absolute (the quadrature reaches ~1e-12).
constexpr double kEq41Tol = 1e-9;

TEST(MicrofacetParts, Eq41BeckmannIntegratesToOneFromNarrowToWide) {
  for (double m : {0.001, 0.005, 0.05, 0.5, 2.0}) {
    const double I = eq41_isotropic([m](double c, double s) { return beckmann_D(c, s, m); }, m);
    EXPECT_NEAR(I, 1.0, kEq41Tol) << "m = " << m;
  }
}

TEST(MicrofacetParts, Eq41CosineLobeIntegratesToOneForKFrom0To1e5) {
  for (double k : {0.0, 1.0, 10.0, 1e3, 1e5}) {
    const double w = std::sqrt(2.0 / (k + 2.0));
    const double I = eq41_isotropic([k](double c, double s) { return cosine_lobe_D(c, s, k); }, w);
    EXPECT_NEAR(I, 1.0, kEq41Tol) << "k = " << k;
  }
}

TEST(MicrofacetParts, Eq41GaussianIntegratesToOne) {
  for (double sg : {0.002, 0.1, 0.5}) {
    const double I = eq41_isotropic([sg](double c, double s) { return gaussian_D(c, s, sg); }, sg);
    EXPECT_NEAR(I, 1.0, kEq41Tol) << "sigma_g = " << sg;
  }
}

// Seed, after eq 43: Priest's Gaussian is Beckmann with m = sigma_g sqrt(2). 1e-12 relative:
// the exponent tan^2/m^2 reaches ~700 and its rounding (1e-16 relative) becomes ~1e-13 in D.
TEST(MicrofacetParts, GaussianIsBeckmannWithMEqualToSigmaGRoot2) {
  for (double sg : {0.003, 0.07, 0.4}) {
    for (double t : {0.0, 0.001, 0.05, 0.3, 1.0, 1.5}) {
      const double c = std::cos(t), s = std::sin(t);
      const double b = beckmann_D(c, s, sg * std::sqrt(2.0));
      const double gg = gaussian_D(c, s, sg);
      if (b == 0.0) {
        EXPECT_EQ(gg, 0.0);
      } else {
        EXPECT_NEAR(gg / b, 1.0, 1e-12) << sg << " " << t;
      }
    }
  }
}

// Hyper-Cauchy (eq 45) in the variable v = ln(1 + tan^2(theta_h) / a), a = 2 s^2, which
// spreads the heavy tail evenly: with theta = atan(sqrt(t)), t = a (e^v - 1),
//   cos(theta) sin(theta) dtheta = a e^v / (2 (1 + t)^2) dv   (calculus of the substitution).
// Returns 2 pi int_0^V D cos sin dtheta.
double hyper_cauchy_mass_to(double s, double q, double v_max) {
  const double a = 2.0 * s * s;
  const Fn integrand = [&](double v) {
    const double t = a * std::expm1(v);
    const double one_plus_t = 1.0 + t;
    const double c = 1.0 / std::sqrt(one_plus_t);
    const double sn = std::sqrt(t / one_plus_t);
    const double jac = (a * std::exp(v) / one_plus_t) / (2.0 * one_plus_t);
    return kTwoPi * hyper_cauchy_D(c, sn, s, q) * jac;
  };
  return integrate_lobe(integrand, 0.0, v_max, 1.0, 1e-13);
}

// The cut-off where cos(theta_h) = 1e-140, the smallest angle from 90 deg these integrals use
// (above the 1e-150 overflow guard of hyper_cauchy_D).
double v_at_cos_1e140(double s) { return std::log1p(1e280 / (2.0 * s * s)); }

TEST(MicrofacetParts, Eq41HyperCauchyIntegratesToOne) {
  for (double s : {0.05, 0.3}) {
    for (double q : {1.5, 2.0, 5.0}) {
      // The mass beyond cos(theta_h) = 1e-140 is below 1e-100 for q >= 1.5.
      EXPECT_NEAR(hyper_cauchy_mass_to(s, q, v_at_cos_1e140(s)), 1.0, kEq41Tol)
          << "s = " << s << " q = " << q;
    }
  }
}

// q -> 1: the factor (q - 1) -> 0 and the mass moves towards theta_h = 90 deg. For
// q = 1.001 about half of it lies within 1e-140 rad of 90 deg, which no double angle
// resolves, so normalization is checked through the cumulative mass: the hand integral of
// eq 45 gives CDF(V) = 1 - (a / (a + tan^2))^(q-1) = 1 - exp(-(q-1) V), which -> 1.
// The numerical CDF must match it at every cut to 1e-10 relative.
TEST(MicrofacetParts, HyperCauchyNearQEqualsOneStaysNormalized) {
  for (double q : {1.001, 1.01, 1.1}) {
    const double s = 0.1;
    for (double V : {1.0, 10.0, 100.0, v_at_cos_1e140(s)}) {
      const double expected = -std::expm1(-(q - 1.0) * V);
      EXPECT_NEAR(hyper_cauchy_mass_to(s, q, V) / expected, 1.0, 1e-10)
          << "q = " << q << " V = " << V;
    }
  }
}

TEST(MicrofacetParts, Eq41NormalizedSquaredTrowbridgeReitzIntegratesToOne) {
  for (double c : {0.01, 0.3, 0.9}) {
    const double I =
        eq41_isotropic([c](double cs, double s) { return trowbridge_reitz_D(cs, s, c); }, c);
    EXPECT_NEAR(I, 1.0, kEq41Tol) << "c = " << c;
  }
}

TEST(MicrofacetParts, Eq41AnisotropicBeckmannIntegratesToOne) {
  for (auto [mx, my] : {std::pair{0.05, 0.2}, std::pair{0.01, 0.5}, std::pair{0.3, 0.3}}) {
    const double I = eq41_anisotropic(
        [mx, my](double c, double s, double p) { return beckmann_anisotropic_D(c, s, p, mx, my); },
        std::min(mx, my));
    EXPECT_NEAR(I, 1.0, kEq41Tol) << mx << " " << my;
  }
}

TEST(MicrofacetParts, Eq41AnisotropicCosineLobeIntegratesToOne) {
  for (auto [kx, ky] : {std::pair{10.0, 1000.0}, std::pair{1.0, 50.0}, std::pair{0.0, 200.0}}) {
    const double I =
        eq41_anisotropic([kx, ky](double c, double s,
                                  double p) { return cosine_lobe_anisotropic_D(c, s, p, kx, ky); },
                         std::sqrt(2.0 / (std::max(kx, ky) + 2.0)));
    EXPECT_NEAR(I, 1.0, kEq41Tol) << kx << " " << ky;
  }
}

// Seed after eqs 49 and 51: equal widths give the isotropic forms. 1e-12 relative (exponents
// up to ~700, as above).
TEST(MicrofacetParts, AnisotropicFormsReduceToIsotropicOnes) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> th(0.0, 1.5), ph(0.0, kTwoPi);
  for (int i = 0; i < 500; ++i) {
    const double t = th(rng), p = ph(rng), c = std::cos(t), s = std::sin(t);
    const double b = beckmann_D(c, s, 0.4);
    const double ba = beckmann_anisotropic_D(c, s, p, 0.4, 0.4);
    EXPECT_NEAR(ba, b, 1e-12 * b + 1e-300);
    const double cl = cosine_lobe_D(c, s, 30.0);
    const double cla = cosine_lobe_anisotropic_D(c, s, p, 30.0, 30.0);
    EXPECT_NEAR(cla, cl, 1e-12 * cl + 1e-300);
  }
}

// ---------------------------------------------------------------------------------------
// Distributions: peaks, limits, literal equations
// ---------------------------------------------------------------------------------------

// m = 0.001: peak 1/(pi m^2) = 3.2e5 1/sr exact to rounding; 100 widths away exp underflows
// to exactly 0 (no NaN); theta_h = 90 deg and cos = 1e-300 give 0.
TEST(MicrofacetParts, NarrowBeckmannPeakIsExactAndTailsUnderflowToZero) {
  const double m = 0.001;
  EXPECT_NEAR(beckmann_D(1.0, 0.0, m) / (1.0 / (kPi * m * m)), 1.0, 1e-15);
  EXPECT_EQ(beckmann_D(std::cos(0.1), std::sin(0.1), m), 0.0);
  EXPECT_EQ(beckmann_D(0.0, 1.0, m), 0.0);
  EXPECT_EQ(beckmann_D(1e-300, 1.0, m), 0.0);
  // One width off the peak, tan^2(m)/m^2 = 1 + 2m^2/3 + ...: D/D(0) = e^-1 to 1e-6.
  EXPECT_NEAR(beckmann_D(std::cos(m), std::sin(m), m) * kPi * m * m, std::exp(-1.0), 1e-6);
  // A very rough surface (m = 10) near 90 deg: finite, tending to 0.
  for (double c : {1e-3, 1e-100, 1e-300}) {
    const double v = beckmann_D(c, std::sqrt(1.0 - c * c), 10.0);
    EXPECT_TRUE(std::isfinite(v));
    EXPECT_GE(v, 0.0);
  }
}

TEST(MicrofacetParts, CosineLobePeakAndHorizon) {
  for (double k : {0.0, 1.0, 1e5}) EXPECT_DOUBLE_EQ(cosine_lobe_D(1.0, 0.0, k), (k + 2) / kTwoPi);
  EXPECT_EQ(cosine_lobe_D(0.0, 1.0, 5.0), 0.0);
  EXPECT_DOUBLE_EQ(cosine_lobe_D(0.0, 1.0, 0.0), 1.0 / kPi);  // uniform lobe, no 0 * log 0
  // cos^k at theta = 1e-3 with k = 1e5: exp(k ln cos) = exp(-k theta^2/2 (1 + theta^2/6 ...)).
  const double t = 1e-3;
  EXPECT_NEAR(cosine_lobe_D(std::cos(t), std::sin(t), 1e5) / ((1e5 + 2) / kTwoPi),
              std::exp(1e5 * std::log(std::cos(t))), 1e-12);
}

// Eq 45 literally (long double, tan) against the implementation's rewritten form where the
// literal one is well conditioned. 1e-12 relative. Peak (q-1)/(2 pi s^2) by hand.
TEST(MicrofacetParts, HyperCauchyMatchesLiteralEq45AndPeak) {
  for (double q : {1.001, 1.5, 2.0, 5.0, 40.0}) {
    for (double s : {0.02, 0.2, 2.0}) {
      EXPECT_NEAR(hyper_cauchy_D(1.0, 0.0, s, q) / ((q - 1) / (kTwoPi * s * s)), 1.0, 1e-14);
      for (long double t : {0.001L, 0.1L, 0.7L, 1.3L}) {
        const long double a = 2.0L * s * s, tn = std::tan(t), c = std::cos(t);
        const long double lit = (q - 1) * std::pow(a, static_cast<long double>(q) - 1) /
                                (3.14159265358979323846264338327950288L * c * c * c * c *
                                 std::pow(a + tn * tn, static_cast<long double>(q)));
        const double v = hyper_cauchy_D(std::cos(static_cast<double>(t)),
                                        std::sin(static_cast<double>(t)), s, q);
        if (lit < 1e-290L) continue;
        EXPECT_NEAR(v / static_cast<double>(lit), 1.0, 1e-12) << q << " " << s << " " << t;
      }
    }
  }
}

// q near 1 and theta_h near 90 deg: D grows like cos^(2q-4) but stays finite (guard at
// 1e-150); cos = 0 gives 0 (both directions on the horizon).
TEST(MicrofacetParts, HyperCauchyIsFiniteUpToTheHorizon) {
  for (double q : {1.001, 1.5, 2.0, 5.0}) {
    for (double c : {1e-10, 1e-100, 1e-149, 1e-160, 1e-300, 0.0}) {
      const double v = hyper_cauchy_D(c, 1.0, 0.1, q);
      EXPECT_TRUE(std::isfinite(v)) << q << " " << c;
      EXPECT_GE(v, 0.0);
    }
    EXPECT_EQ(hyper_cauchy_D(0.0, 1.0, 0.1, q), 0.0);
  }
}

TEST(MicrofacetParts, ModifiedCauchyPeakLimitAndLiteralEq46) {
  const double B = 0.1141, s = 0.2051;  // Table 3.2, 0886UUUPNT at 3.39 um
  EXPECT_NEAR(modified_cauchy_D(1.0, 0.0, B, s), B / (s * s), 1e-15 * B / (s * s));
  EXPECT_EQ(modified_cauchy_D(0.0, 1.0, B, s), 0.0);
  const double t = 0.5, tn = std::tan(t);
  EXPECT_NEAR(modified_cauchy_D(std::cos(t), std::sin(t), B, s),
              B / (std::cos(t) * (s * s + tn * tn)), 1e-14);
}

TEST(MicrofacetParts, BistaticDistributionEq47) {
  const std::vector<double> th = {0.0, 0.2, 0.6, kPi / 2};
  const std::vector<double> rho = {2.0, 1.0, 0.1, 0.0};
  const double F0 = 0.05;
  const BistaticDistribution d(th, rho, F0);
  for (std::size_t i = 0; i < th.size(); ++i)
    EXPECT_NEAR(d.D(th[i]), 4.0 * rho[i] * std::cos(th[i]) * std::cos(th[i]) / F0, 1e-12);
  // linear in rho_fs between nodes
  EXPECT_NEAR(d.D(0.1), 4.0 * 1.5 * std::cos(0.1) * std::cos(0.1) / F0, 1e-12);
  EXPECT_NEAR(d.D(-1e-17), d.D(0.0), 1e-12);  // rounding below 0 clamps
  EXPECT_THROW(BistaticDistribution({0.0, 1.0}, {1.0, 1.0}, F0), InputError);  // not to 90 deg
  EXPECT_THROW(BistaticDistribution({0.0, 0.0, kPi / 2}, {1, 1, 1}, F0), InputError);
  EXPECT_THROW(BistaticDistribution({0.0, kPi / 2}, {1.0, -1.0}, F0), InputError);
  EXPECT_THROW(BistaticDistribution({0.0, kPi / 2}, {1.0, 1.0}, 0.0), InputError);
  EXPECT_THROW(BistaticDistribution({0.0, kPi / 2}, {1.0}, F0), InputError);
}

TEST(MicrofacetParts, TrowbridgeReitzForms) {
  const double c = 0.3;
  EXPECT_DOUBLE_EQ(trowbridge_reitz_D_unnormalized(1.0, 0.0, c), 1.0 / (c * c));
  EXPECT_DOUBLE_EQ(trowbridge_reitz_D_unnormalized(0.0, 1.0, c), 1.0);
  EXPECT_DOUBLE_EQ(trowbridge_reitz_squared_D_unnormalized(1.0, 0.0, c), 1.0 / (c * c * c * c));
  EXPECT_DOUBLE_EQ(trowbridge_reitz_D(1.0, 0.0, c), 1.0 / (kPi * c * c));
}

TEST(MicrofacetParts, TorranceSparrowDistribution) {
  EXPECT_EQ(torrance_sparrow_D_unnormalized(0.0, 10.0), 1.0);
  EXPECT_NEAR(torrance_sparrow_D_unnormalized(0.1, 10.0), std::exp(-1.0), 1e-16);
  EXPECT_EQ(torrance_sparrow_D_unnormalized(1.0, 0.0), 1.0);
}

// ---------------------------------------------------------------------------------------
// sigma and G
// ---------------------------------------------------------------------------------------

TEST(MicrofacetParts, CrossSectionConversionEq37) {
  EXPECT_EQ(cross_section_conversion(1.0, 1.0), 0.25);  // normal incidence: 1/4
  EXPECT_DOUBLE_EQ(cross_section_conversion(0.5, 0.25), 2.0);
  EXPECT_EQ(cross_section_conversion(0.0, 1.0), 0.0);  // horizon: no surface reflection
  EXPECT_EQ(cross_section_conversion(1.0, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(cross_section_conversion(1e-20, 1.0), 2.5e19);  // near: large, finite
}

Vec3 random_upper(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0), ph(0.0, kTwoPi);
  const double c = u(rng);
  return direction_from_angles(std::acos(c), ph(rng));
}

// G_c = 1 when both directions are within 30 deg of the normal (2 cos_h cos_s / cos_d >= 1
// there); by hand: theta_i = 0, theta_s = 80 deg in plane gives theta_h = theta_d = 40 deg,
// G_c = 2 cos 80 deg; theta_s = 90 deg gives 0; backscatter at 60 deg gives 2 cos^2 60 = 1/2.
TEST(MicrofacetParts, CookTorranceGNearNormalAndAtGrazing) {
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> th(0.0, 30.0 * kDegToRad), ph(0.0, kTwoPi);
  for (int i = 0; i < 2000; ++i) {
    const auto g = make_scatter_geometry(direction_from_angles(th(rng), 0.0),
                                         direction_from_angles(th(rng), ph(rng)));
    EXPECT_EQ(cook_torrance_G(g), 1.0);
  }
  EXPECT_NEAR(cook_torrance_G(scatter_geometry_deg(0, 0, 80, 180)), 2.0 * std::cos(80 * kDegToRad),
              1e-14);
  EXPECT_EQ(cook_torrance_G(scatter_geometry_deg(0, 0, 90, 180)), 0.0);
  EXPECT_EQ(cook_torrance_G(scatter_geometry_deg(90, 0, 30, 180)), 0.0);
  EXPECT_NEAR(cook_torrance_G(scatter_geometry_deg(60, 0, 60, 0)), 0.5, 1e-15);
  EXPECT_EQ(cook_torrance_G(scatter_geometry_deg(89.9, 0, 89.9, 180)), 1.0);  // grazing specular
  EXPECT_EQ(cook_torrance_G(scatter_geometry_deg(90, 0, 90, 180)), 0.0);      // w_i + w_s = 0
}

// sigma * G_c in closed form equals the product wherever both are finite (1e-14 relative)
// and tends to the finite limit cos_h / (2 cos_d cos_i) as theta_s -> 90 deg.
TEST(MicrofacetParts, SigmaTimesCookTorranceGIsTheProductAndFiniteAtTheHorizon) {
  std::mt19937_64 rng(11);
  for (int i = 0; i < 5000; ++i) {
    const auto g = make_scatter_geometry(random_upper(rng), random_upper(rng));
    if (g.cos_theta_i < 1e-6 || g.cos_theta_s < 1e-6) continue;
    const double prod = cross_section_conversion(g.cos_theta_i, g.cos_theta_s) * cook_torrance_G(g);
    EXPECT_NEAR(sigma_times_cook_torrance_G(g), prod, 1e-14 * prod);
  }
  // theta_s = 90 deg - 1e-12 rad, in-plane forward from theta_i = 30 deg
  const auto g = make_scatter_geometry(direction_from_angles(30 * kDegToRad, 0.0),
                                       direction_from_angles(kPi / 2 - 1e-12, kPi));
  const double lim = g.cos_theta_h / (2.0 * g.cos_theta_d * g.cos_theta_i);
  EXPECT_NEAR(sigma_times_cook_torrance_G(g) / lim, 1.0, 1e-9);
  EXPECT_EQ(sigma_times_cook_torrance_G(scatter_geometry_deg(30, 0, 90, 180)), 0.0);
}

// Eq 55's theta_p = psi_p + 2 theta_h is the projection of w_s into the groove plane
// (1e-12 rad); in plane forward psi_p = theta_i, theta_p = theta_s; backscatter psi_p = -theta_i.
TEST(MicrofacetParts, TorranceSparrowProjectedAnglesEqs54And55) {
  std::mt19937_64 rng(5);
  for (int i = 0; i < 5000; ++i) {
    const auto g = make_scatter_geometry(random_upper(rng), random_upper(rng));
    const double hxy = std::hypot(g.h.x, g.h.y);
    if (hxy < 1e-6) continue;
    const double ux = g.h.x / hxy, uy = g.h.y / hxy;
    const auto a = torrance_sparrow_projected_angles(g);
    const double direct = std::atan2(g.ws.x * ux + g.ws.y * uy, g.ws.z);
    EXPECT_NEAR(a.theta_p_rad, direct, 1e-12);
  }
  auto a = torrance_sparrow_projected_angles(scatter_geometry_deg(20, 0, 50, 180));
  EXPECT_NEAR(a.psi_p_rad, 20 * kDegToRad, 1e-14);
  EXPECT_NEAR(a.theta_p_rad, 50 * kDegToRad, 1e-14);
  a = torrance_sparrow_projected_angles(scatter_geometry_deg(35, 0, 35, 180));  // exact specular
  EXPECT_NEAR(a.psi_p_rad, 35 * kDegToRad, 1e-15);
  EXPECT_NEAR(a.theta_p_rad, 35 * kDegToRad, 1e-15);
  a = torrance_sparrow_projected_angles(scatter_geometry_deg(35, 0, 35, 0));  // backscatter
  EXPECT_NEAR(a.psi_p_rad, -35 * kDegToRad, 1e-15);
  EXPECT_NEAR(a.theta_p_rad, 35 * kDegToRad, 1e-15);
  a = torrance_sparrow_projected_angles(scatter_geometry_deg(90, 0, 40, 120));  // theta_i = 90
  EXPECT_TRUE(std::isfinite(a.psi_p_rad) && std::isfinite(a.theta_p_rad));
}

// Seed after eq 70: G_T = 1 at theta_h = 0.
TEST(MicrofacetParts, TorranceSparrowGIsOneAtExactSpecular) {
  for (double ti : {0.0, 1e-6, 10.0, 45.0, 80.0, 89.9}) {
    for (double phi : {0.0, 77.0}) {
      const auto g = make_scatter_geometry(direction_from_deg(ti, phi),
                                           mirror_direction(direction_from_deg(ti, phi)));
      EXPECT_EQ(torrance_sparrow_G(g), 1.0) << ti;
    }
  }
}

// The V-groove function of eqs 52-55 (as corrected in microfacet.h) is Blinn's eq 56: the
// reduction is derived in microfacet.cpp. 1e-12 absolute over random directions.
TEST(MicrofacetParts, TorranceSparrowGEqualsCookTorranceG) {
  std::mt19937_64 rng(17);
  int masked = 0;
  for (int i = 0; i < 20000; ++i) {
    const auto g = make_scatter_geometry(random_upper(rng), random_upper(rng));
    const double gt = torrance_sparrow_G(g), gc = cook_torrance_G(g);
    EXPECT_NEAR(gt, gc, 1e-12);
    masked += gc < 1.0;
  }
  EXPECT_GT(masked, 1000);  // the masked/shadowed branches were exercised
  // Symmetric under exchange of w_i and w_s (shadowing <-> masking).
  const auto g1 = scatter_geometry_deg(20, 0, 80, 150), g2 = scatter_geometry_deg(80, 0, 20, -150);
  EXPECT_NEAR(torrance_sparrow_G(g1), torrance_sparrow_G(g2), 1e-14);
}

// Guards of eqs 52-53: A <= 0 unmasked; A -> 0 without 0/0 (G = 1 - A/2 - A^3/8 ...);
// A = 1 at theta_p = 90 deg; A > 1 clamped to 0; exact specular on the horizon (0/0 in eq 53).
TEST(MicrofacetParts, TorranceSparrowEq52And53Guards) {
  EXPECT_EQ(torrance_sparrow_G_of_A(-1.0), 1.0);
  EXPECT_EQ(torrance_sparrow_G_of_A(0.0), 1.0);
  EXPECT_EQ(torrance_sparrow_G_of_A(1e-300), 1.0);
  EXPECT_NEAR(torrance_sparrow_G_of_A(1e-8), 1.0 - 5e-9, 1e-16);
  EXPECT_NEAR(torrance_sparrow_G_of_A(0.6), 2.0 / 3.0, 1e-15);  // 1 - 0.6/(1 + 0.8)
  EXPECT_NEAR(torrance_sparrow_G_of_A(0.5), 1.0 - (1.0 - std::sqrt(0.75)) / 0.5, 1e-15);
  EXPECT_EQ(torrance_sparrow_G_of_A(1.0), 0.0);
  EXPECT_EQ(torrance_sparrow_G_of_A(1.0 + 1e-15), 0.0);
  EXPECT_NEAR(torrance_sparrow_A(0.3, 0.3), -1.0, 1e-15);  // theta_h = 0: A = -1
  const double h = 0.2, p = kPi / 2;
  EXPECT_NEAR(torrance_sparrow_A(p - 2 * h, p), 1.0, 1e-15);  // theta_p = 90 deg
  // h = 0 with theta_p = fl(pi/2): den = cos^2(fl(pi/2)) ~ 4e-33, still > 0; finite.
  EXPECT_TRUE(std::isfinite(torrance_sparrow_A(kPi / 2, kPi / 2)));
  // Masking value against eq 56's form in projected angles: h = 0.3, theta_p = 1.4.
  const double tp = 1.4, th = 0.3;
  EXPECT_NEAR(torrance_sparrow_G_of_A(torrance_sparrow_A(tp - 2 * th, tp)),
              2 * std::cos(th) * std::cos(tp) / std::cos(tp - th), 1e-14);
}

// Why eqs 52-53 are corrected: as printed (numerator sin^2 psi_p, sqrt(1 - A)), theta_h = 0
// gives A = -1 and G = 2 - sqrt(2), contradicting the seed's own "G_T = 1" at specular.
TEST(MicrofacetParts, SeedPrintedEqs52And53ContradictGTEqualsOneAtSpecular) {
  const double psi = 0.4, tp = psi;  // theta_h = 0
  const double c2 = std::cos(0.5 * (tp - psi)) * std::cos(0.5 * (tp - psi));
  const double A_printed = (std::sin(psi) * std::sin(psi) - c2) /
                           (c2 - std::cos(tp - psi) * std::sin(tp) * std::sin(tp));
  const double G_printed = 1.0 - (1.0 - std::sqrt(1.0 - A_printed)) / A_printed;
  EXPECT_NEAR(A_printed, -1.0, 1e-15);
  EXPECT_NEAR(G_printed, 2.0 - std::sqrt(2.0), 1e-15);
  EXPECT_EQ(torrance_sparrow_G_of_A(torrance_sparrow_A(psi, tp)), 1.0);
}

TEST(MicrofacetParts, BeardMaxwellGEq57) {
  EXPECT_EQ(beard_maxwell_G(0.0, 0.7, 0.1, 0.5), 1.0);            // theta_h = 0
  EXPECT_EQ(beard_maxwell_G(0.7, 0.0, 0.1, 0.5), 1.0);            // theta_d = 0
  EXPECT_NEAR(beard_maxwell_G(0.7, 0.5, 1e12, 0.5), 1.0, 1e-12);  // Omega -> inf
  // tau -> 0: 1/(1 + theta_h/Omega)
  EXPECT_NEAR(beard_maxwell_G(0.2, 0.3, 0.1, 1e-300), 1.0 / 3.0, 1e-15);
  // by hand: (1 + 2 e^-1.2) / 3
  EXPECT_NEAR(beard_maxwell_G(0.2, 0.3, 0.1, 0.5), (1.0 + 2.0 * std::exp(-1.2)) / 3.0, 1e-15);
  EXPECT_TRUE(std::isfinite(beard_maxwell_G(1.5, 0.5, 1e-300, 0.5)));
}

// ---------------------------------------------------------------------------------------
// V and P
// ---------------------------------------------------------------------------------------

TEST(MicrofacetParts, BeardMaxwellVEq58) {
  EXPECT_EQ(beard_maxwell_V(1.0, 1.0), 1.0);
  EXPECT_EQ(beard_maxwell_V(0.0, 1.0), 2.0);
  EXPECT_EQ(beard_maxwell_V(0.0, 0.0), 0.0);  // both on the horizon (documented)
  EXPECT_DOUBLE_EQ(beard_maxwell_V(1e-20, 1e-20), 1e20);
}

// (1/pi) int F_s cos dw = 1 with the energy-conserving 1/G_s, so the cosine-weighted
// hemispherical integral of V_s over w_s is F_s(theta_i). 1e-11 relative.
TEST(MicrofacetParts, SandfordRobertsonVIntegratesToFsOfThetaI) {
  const auto norm = SandfordRobertsonNormalization::kEnergyConserving;
  for (double b : {0.0, 0.2, 0.5, 0.9}) {
    const double ci = std::cos(0.6);
    const Fn integrand = [&](double t) {
      return sandford_robertson_V(ci, std::cos(t), b, norm) * std::cos(t) * std::sin(t) * kTwoPi;
    };
    const double I = adaptive_gk(integrand, 0.0, kPi / 2, 1e-14);
    const double Fs = fresnel_sandford_robertson(ci, b, norm);
    EXPECT_NEAR(I / Fs, 1.0, 1e-11) << "b = " << b;
  }
}

TEST(MicrofacetParts, PrefactorsEq60And61) {
  const double k = 40.0;
  // normal incidence, exact specular: cos_d = cos_i = cos_s = 1
  EXPECT_DOUBLE_EQ(ashikhmin_shirley_P(scatter_geometry_deg(0, 0, 0, 0), k),
                   (k + 1) / (4 * (k + 2)));
  const auto g = scatter_geometry_deg(40, 0, 60, 150);
  EXPECT_DOUBLE_EQ(ashikhmin_shirley_P(g, k),
                   (k + 1) / (4 * (k + 2)) / (g.cos_theta_d * g.cos_theta_i));
  EXPECT_EQ(ashikhmin_shirley_P(scatter_geometry_deg(90, 0, 90, 180), k), 0.0);
  EXPECT_EQ(ashikhmin_shirley_P(scatter_geometry_deg(90, 0, 90, 0), k), 0.0);
  EXPECT_DOUBLE_EQ(ward_duer_P(0.5), 0.0625);
}

// ---------------------------------------------------------------------------------------
// Sandford-Robertson N_e (eq 63)
// ---------------------------------------------------------------------------------------

// (1/4 pi) int over the upper hemisphere of w_s of D(theta_h) dw_s, integrated in half-vector
// space (dw_s = 4 cos(theta_d) dw_h). For azimuth phi_h the scattered direction reaches the
// horizon at theta_h = pi/4 + delta/2, delta = atan2(sin_i cos phi_h, cos_i) (w_s.z =
// R cos(2 theta_h - delta)), so the domain has a smooth upper limit.
double hemispherical_H(const std::function<double(double, double)>& D, double theta_i,
                       double width) {
  const double si = std::sin(theta_i), ci = std::cos(theta_i);
  const Fn outer = [&](double phi) {
    const double tmax = 0.25 * kPi + 0.5 * std::atan2(si * std::cos(phi), ci);
    const Fn inner = [&](double t) {
      const double cd = si * std::sin(t) * std::cos(phi) + ci * std::cos(t);  // w_i . h
      return D(std::cos(t), std::sin(t)) * 4.0 * cd * std::sin(t);
    };
    return integrate_lobe(inner, 0.0, tmax, width, 1e-13);
  };
  // symmetric in phi_h -> -phi_h
  return 2.0 * adaptive_gk(outer, 0.0, kPi, 1e-12) / (4.0 * kPi);
}

// The numerical check the brief asks for: eq 63 normalizes the SQUARED Trowbridge-Reitz
// form exactly (1e-10 relative), at every theta_i including 90 deg. Hand values:
// N_e(0) = c^2 (1 + c^2) and N_e(90 deg) = 2c.
TEST(MicrofacetParts, SandfordRobertsonNeNormalizesTheSquaredTrowbridgeReitzForm) {
  for (double c : {0.05, 0.3, 0.8, 0.99}) {
    EXPECT_NEAR(sandford_robertson_Ne(1.0, c), c * c * (1 + c * c), 1e-15);
    EXPECT_NEAR(sandford_robertson_Ne(0.0, c), 2 * c, 1e-15);
    for (double ti_deg : {0.0, 30.0, 60.0, 85.0, 89.9, 90.0}) {
      const double ti = ti_deg * kDegToRad;
      const double H = hemispherical_H(
          [c](double cs, double s) { return trowbridge_reitz_squared_D_unnormalized(cs, s, c); },
          ti, c);
      EXPECT_NEAR(sandford_robertson_Ne(std::cos(ti), c) * H, 1.0, 1e-10)
          << "c = " << c << " theta_i = " << ti_deg;
    }
  }
}

// ... and does not normalize eq 48 itself: N_e * H differs from 1 by far more than rounding
// (c = 0.3, theta_i = 30 deg: N_e H = 0.20; the test requires it in (0.1, 0.9)).
TEST(MicrofacetParts, SandfordRobertsonNeDoesNotNormalizeEq48) {
  const double c = 0.3, ti = 30 * kDegToRad;
  const double H = hemispherical_H(
      [c](double cs, double s) { return trowbridge_reitz_D_unnormalized(cs, s, c); }, ti, c);
  const double r = sandford_robertson_Ne(std::cos(ti), c) * H;
  EXPECT_LT(r, 0.9);
  EXPECT_GT(r, 0.1);
}

TEST(MicrofacetParts, SandfordRobertsonPEq62) {
  const auto norm = SandfordRobertsonNormalization::kEnergyConserving;
  const double ci = std::cos(0.4), cs = std::cos(0.7), c = 0.2, b = 0.5, rv = 0.1, e0 = 0.4;
  const double Fs = fresnel_sandford_robertson(ci, b, norm);
  EXPECT_NEAR(sandford_robertson_P(ci, cs, c, b, rv, e0, norm),
              sandford_robertson_Ne(ci, c) / (4 * kPi * cs) * (1 - rv * Fs - e0 * Fs), 1e-15);
  EXPECT_EQ(sandford_robertson_P(ci, 0.0, c, b, rv, e0, norm), 0.0);  // theta_s = 90 deg
  EXPECT_TRUE(std::isfinite(sandford_robertson_P(0.0, cs, c, b, rv, e0, norm)));
}

}  // namespace
}  // namespace brdf::phys
