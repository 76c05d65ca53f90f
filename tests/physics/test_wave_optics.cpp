// Polarization factor Q (eqs 100-104), S (eqs 149, 155), F_bk^2 (eqs 107, 154), roughness g
// (eq 110, Table 6.2), sigma_g limits (eqs 147, 153), the microfacet rewrites (158-160) and
// eq 156. References: the seed's statements and table, closed-form limits derived from the
// printed equations, and identities between two printed forms.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <random>

#include "lut/physics/constants.h"
#include "lut/physics/fresnel.h"
#include "lut/physics/geometry.h"
#include "lut/physics/wave_optics.h"

namespace brdf::phys {
namespace {

using cd = std::complex<double>;

// The five indices of Figure 73 and Ni / fused silica at 3.39 um (Figures 71-72).
const cd kIndices[] = {{4.0, 10.0}, {1.5, 1.0},       {1.4, 0.0},   {1.7, 5.0},
                       {0.25, 3.0}, {4.0605, 12.497}, {1.4091, 0.0}};

TEST(WaveOpticsQ, EqualsTwiceFresnelAtExactSpecular) {
  // Seed section 3.8: theta_i = theta_s, phi_s = 180 deg reduces eqs 100-103 to Fresnel (eq 21),
  // Q = F_s + F_p = 2F. Tolerance 1e-13 relative (rounding in (n~^2-1)/(...)^2 near grazing).
  for (const cd n : kIndices) {
    for (double t : {0.0, 1e-4, 10.0, 30.0, 45.0, 60.0, 80.0, 89.0, 89.9}) {
      const ScatterGeometry g = scatter_geometry_deg(t, 0.0, t, 180.0);
      const FresnelAmplitudes r = fresnel_amplitudes(std::cos(t * kDegToRad), n);
      const PolarizationFactor q = polarization_factor_terms(g, n);
      const double F = fresnel_unpolarized(std::cos(t * kDegToRad), n);
      EXPECT_NEAR(q.total() / (2.0 * F), 1.0, 1e-13) << n << " " << t;
      EXPECT_NEAR(q.ss, std::norm(r.r_s), 1e-13 * std::norm(r.r_s)) << n << " " << t;
      EXPECT_NEAR(q.pp, std::norm(r.r_p), 1e-13 * std::norm(r.r_p) + 1e-300) << n << " " << t;
      EXPECT_EQ(q.sp, 0.0);
      EXPECT_EQ(q.ps, 0.0);
    }
  }
}

TEST(WaveOpticsQ, CrossPolarizedTermsVanishInPlane) {
  // Seed: "for in-plane scattering, Q_sp = Q_ps = 0" (forward and back, any theta_s).
  for (const cd n : kIndices)
    for (double ts = 0.0; ts <= 90.0; ts += 7.5)
      for (double ps : {0.0, 180.0}) {
        const PolarizationFactor q =
            polarization_factor_terms(scatter_geometry_deg(35.0, 0.0, ts, ps), n);
        EXPECT_EQ(q.sp, 0.0);
        EXPECT_EQ(q.ps, 0.0);
        EXPECT_GT(q.total(), 0.0);
      }
}

TEST(WaveOpticsQ, IsReciprocal) {
  // eqs 100-103: Q_ss and Q_pp are symmetric in (i, s) and Q_sp(i,s) = Q_ps(s,i).
  // Tolerance 1e-13 relative.
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> th(0.0, 90.0), ph(0.0, 360.0);
  for (const cd n : kIndices)
    for (int k = 0; k < 200; ++k) {
      const double ti = th(rng), ts = th(rng), ps = ph(rng);
      const Vec3 wi = direction_from_deg(ti, 0.0), ws = direction_from_deg(ts, ps);
      const PolarizationFactor a = polarization_factor_terms(make_scatter_geometry(wi, ws), n);
      const PolarizationFactor b = polarization_factor_terms(make_scatter_geometry(ws, wi), n);
      EXPECT_NEAR(a.total(), b.total(), 1e-13 * a.total());
      EXPECT_NEAR(a.sp, b.ps, 1e-13 * a.total());
    }
}

TEST(WaveOpticsQ, PerfectConductorLimitOfThePrintedEquations) {
  // |n~| -> inf in eqs 100-103 (w -> n~): Q_ss -> cos^2 p, Q_sp -> sin^2 p / c_s^2,
  // Q_ps -> sin^2 p / c_i^2, Q_pp -> ((cos p - s_i s_s) / (c_i c_s))^2 with p = phi_s - pi.
  // n~ = 1e5 (1 + i): corrections O(1/|n~|); tolerance 1e-4 relative. (theta_s > 0: at the
  // normal the scattered polarization basis is undefined and only the total is meaningful.)
  const cd n(1e5, 1e5);
  for (double ti : {10.0, 40.0, 70.0})
    for (double ts : {5.0, 25.0, 60.0})
      for (double ps : {180.0, 150.0, 90.0, 20.0}) {
        const ScatterGeometry g = scatter_geometry_deg(ti, 0.0, ts, ps);
        const double p = ps * kDegToRad - kPi;
        const double ci = std::cos(ti * kDegToRad), cs = std::cos(ts * kDegToRad);
        const double si = std::sin(ti * kDegToRad), ss = std::sin(ts * kDegToRad);
        const double c = std::cos(p), s = std::sin(p);
        const PolarizationFactor q = polarization_factor_terms(g, n);
        const double pp = (c - si * ss) / (ci * cs);
        EXPECT_NEAR(q.ss, c * c, 1e-4 * (c * c) + 1e-9);
        EXPECT_NEAR(q.sp, s * s / (cs * cs), 1e-4 * s * s / (cs * cs) + 1e-9);
        EXPECT_NEAR(q.ps, s * s / (ci * ci), 1e-4 * s * s / (ci * ci) + 1e-9);
        EXPECT_NEAR(q.pp, pp * pp, 1e-4 * pp * pp + 1e-9);
      }
}

TEST(WaveOpticsQ, FiniteAtGrazingAndZeroWithoutAnInterface) {
  // Guard: cos theta = 0 exactly is finite for every absorbing or dielectric index; n~ = 1
  // (numerator n~^2 - 1 = 0, denominators 0 at grazing) gives exactly 0.
  for (const cd n : kIndices) {
    for (const auto& g : {scatter_geometry_deg(90.0, 0.0, 90.0, 180.0),
                          scatter_geometry_deg(90.0, 0.0, 30.0, 100.0),
                          scatter_geometry_deg(0.0, 0.0, 90.0, 45.0)}) {
      const double q = polarization_factor(g, n);
      EXPECT_TRUE(std::isfinite(q)) << n;
      EXPECT_GE(q, 0.0);
    }
  }
  EXPECT_EQ(polarization_factor(scatter_geometry_deg(90.0, 0.0, 90.0, 180.0), cd(1.0, 0.0)), 0.0);
  EXPECT_EQ(polarization_factor(scatter_geometry_deg(20.0, 0.0, 50.0, 120.0), cd(1.0, 0.0)), 0.0);
  // Grazing specular of a dielectric: F = 1 there, Q = 2.
  EXPECT_NEAR(polarization_factor(scatter_geometry_deg(90.0, 0.0, 90.0, 180.0), cd(1.4, 0.0)), 2.0,
              1e-15);
}

// ---- S (eq 149), its microfacet form (eq 155) and F_bk^2 (eqs 107, 154)

TEST(WaveOpticsS, Eq149AndEq155AreTheSameFunction) {
  // Identity through eq 35 (c_i + c_s = 2 cos th cos td). Random geometries, 1e-13 absolute.
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> th(0.0, 90.0), ph(0.0, 360.0);
  for (int k = 0; k < 5000; ++k) {
    const ScatterGeometry g = scatter_geometry_deg(th(rng), 0.0, th(rng), ph(rng));
    EXPECT_NEAR(s_factor(g), s_factor_half_angles(g), 1e-13);
    EXPECT_GE(s_factor(g), 0.0);
    EXPECT_LE(s_factor(g), 1.0 + 1e-15);
  }
}

TEST(WaveOpticsS, ApproximatesTwoFOverQExactlyAtSpecularAndCloselyAtSmallAngles) {
  // eq 149-150 and Figure 73: R_d = |2F/Q - S| / (2F/Q) is 0 at specular and "generally small
  // when theta_i and theta_s are small". Measured maxima over phi_s, theta_s <= 30 deg, for the
  // five indices of Figure 73: 2.0% (theta_i = 15), 5.0% (30), 11.9% (45), 27.8% (60), all for
  // 4 + 10i; bounds below are those rounded up. Over the whole hemisphere R_d reaches 0.75-1.2
  // (grazing theta_s, where S -> 0 but 2F/Q stays finite).
  const double bound[] = {0.021, 0.051, 0.12, 0.28};
  const double theta_i[] = {15.0, 30.0, 45.0, 60.0};
  for (int k = 0; k < 5; ++k) {
    const cd n = kIndices[k];
    for (int j = 0; j < 4; ++j) {
      const ScatterGeometry spec = scatter_geometry_deg(theta_i[j], 0.0, theta_i[j], 180.0);
      const double F0 = fresnel_unpolarized(spec.cos_theta_d, n);
      EXPECT_NEAR(2.0 * F0 / polarization_factor(spec, n), s_factor(spec), 1e-13);
      double worst = 0.0, worst_all = 0.0;
      for (double ts = 0.0; ts <= 89.5; ts += 0.5)
        for (double ps = 0.0; ps <= 180.0; ps += 3.0) {
          const ScatterGeometry g = scatter_geometry_deg(theta_i[j], 0.0, ts, ps);
          const double ratio =
              2.0 * fresnel_unpolarized(g.cos_theta_d, n) / polarization_factor(g, n);
          const double rd = std::fabs(ratio - s_factor(g)) / ratio;
          if (ts <= 30.0) worst = std::max(worst, rd);
          worst_all = std::max(worst_all, rd);
        }
      EXPECT_LE(worst, bound[j]) << n << " theta_i " << theta_i[j];
      EXPECT_GT(worst_all, 0.5) << n << " theta_i " << theta_i[j];
    }
  }
}

TEST(WaveOpticsS, BothDirectionsOnTheHorizonGiveZero) {
  // Guard: c_i + c_s = 0. S = 0 (cos theta_h = 0), also for w_s = -w_i (cos theta_d = 0).
  EXPECT_EQ(s_factor(scatter_geometry_deg(90.0, 0.0, 90.0, 90.0)), 0.0);
  EXPECT_EQ(s_factor(scatter_geometry_deg(90.0, 0.0, 90.0, 180.0)), 0.0);
  EXPECT_EQ(s_factor_half_angles(scatter_geometry_deg(90.0, 0.0, 90.0, 180.0)), 0.0);
}

TEST(WaveOpticsBeckmannFactor, Eq107EqualsEq154AndIsOneAtSpecular) {
  // eq 154 is eq 107 in half angles. F_bk^2 = 1 at specular; not reciprocal (seed 6.1).
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> th(0.0, 89.0), ph(0.0, 360.0);
  for (int k = 0; k < 2000; ++k) {
    const ScatterGeometry g = scatter_geometry_deg(th(rng), 0.0, th(rng), ph(rng));
    const double a = beckmann_geometric_factor_sq(g),
                 b = beckmann_geometric_factor_sq_half_angles(g);
    EXPECT_NEAR(a, b, 1e-12 * a);
  }
  for (double t : {0.0, 20.0, 70.0})
    EXPECT_NEAR(beckmann_geometric_factor_sq(scatter_geometry_deg(t, 0.0, t, 180.0)), 1.0, 1e-14);
  const ScatterGeometry g1 = scatter_geometry_deg(20.0, 0.0, 60.0, 180.0);
  const ScatterGeometry g2 = scatter_geometry_deg(60.0, 0.0, 20.0, 180.0);
  EXPECT_GT(std::fabs(beckmann_geometric_factor_sq(g1) / beckmann_geometric_factor_sq(g2) - 1.0),
            0.5);
  // eq 155: 1/S has the reciprocal form cos^2 td / (c_i c_s cos^2 th) = F_bk^2 c_i / c_s.
  EXPECT_NEAR(1.0 / s_factor(g1),
              beckmann_geometric_factor_sq(g1) * g1.cos_theta_i / g1.cos_theta_s,
              1e-12 / s_factor(g1));
  // Guard: cos_i = 0 diverges (defined +inf), unless w_s = -w_i.
  EXPECT_EQ(beckmann_geometric_factor_sq(scatter_geometry_deg(90.0, 0.0, 30.0, 180.0)),
            std::numeric_limits<double>::infinity());
  EXPECT_EQ(beckmann_geometric_factor_sq(scatter_geometry_deg(90.0, 0.0, 90.0, 180.0)), 0.0);
}

// ---- g (eq 110) against Table 6.2

TEST(WaveOpticsRoughness, ReproducesTable6_2) {
  // Table 6.2: g at specular (theta_s = theta_i) for Ni samples with NIST-traceable sigma_s.
  // Each printed entry (3 significant digits) must equal eq 110 rounded to 3 digits; the one
  // exception (0.071 um, 3.39 um, 30 deg: eq 110 gives 0.0519515, printed 0.0519 - truncated,
  // -0.1%) is checked to be within one unit of its last digit.
  const double sigma[3] = {0.071, 2.5, 4.29};
  const double lambda[7] = {3.39, 4.40, 5.20, 5.63, 6.40, 8.00, 10.60};
  const double printed[3][7][4] = {{{0.0612, 0.0519, 0.0406, 0.0286},
                                    {0.0363, 0.0308, 0.0241, 0.0170},
                                    {0.0260, 0.0221, 0.0173, 0.0122},
                                    {0.0222, 0.0188, 0.0147, 0.0104},
                                    {0.0172, 0.0146, 0.0114, 0.00803},
                                    {0.0110, 0.00933, 0.00730, 0.00514},
                                    {0.00626, 0.00531, 0.00416, 0.00293}},
                                   {{75.8, 64.4, 50.4, 35.5},
                                    {45.0, 38.2, 29.9, 21.1},
                                    {32.2, 27.4, 21.4, 15.1},
                                    {27.5, 23.4, 18.3, 12.9},
                                    {21.3, 18.1, 14.1, 9.96},
                                    {13.6, 11.6, 9.05, 6.37},
                                    {7.76, 6.59, 5.15, 3.63}},
                                   {{223, 190, 148, 104},
                                    {133, 113, 88.1, 62.0},
                                    {94.9, 80.6, 63.1, 44.4},
                                    {81.0, 68.8, 53.8, 37.9},
                                    {62.7, 53.2, 41.6, 29.3},
                                    {40.1, 34.1, 26.6, 18.8},
                                    {22.8, 19.4, 15.2, 10.7}}};
  int mismatches = 0;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 7; ++b)
      for (int c = 0; c < 4; ++c) {
        const double ti = (20.0 + 10.0 * c) * kDegToRad;
        const double g = mbk_specular_roughness_g(sigma[a], lambda[b], std::cos(ti));
        EXPECT_EQ(g, mbk_roughness_g(sigma[a], lambda[b], std::cos(ti), std::cos(ti)));
        const double unit = std::pow(10.0, std::floor(std::log10(g)) - 2.0);  // last printed digit
        const double rounded = std::round(g / unit) * unit;
        const double p = printed[a][b][c];
        if (std::fabs(rounded - p) > 0.01 * unit) {
          ++mismatches;
          EXPECT_EQ(a, 0);
          EXPECT_EQ(b, 0);
          EXPECT_EQ(c, 1);
          EXPECT_NEAR(g, 0.0519515, 1e-7);
          EXPECT_LE(std::fabs(g - p), unit);
        }
      }
  EXPECT_EQ(mismatches, 1);
}

TEST(WaveOpticsRoughness, SigmaGLimits) {
  // eq 147: lambda-independent; eq 153: proportional to lambda. The very rough width equals the
  // Gaussian width of eq 142's exponent in tan(theta_h): (l_c/2 sigma)^2 = 1 / (2 sigma_g^2).
  EXPECT_NEAR(sigma_g_very_rough(2.5, 25.0), 2.5 * std::sqrt(2.0) / 25.0, 1e-16);
  EXPECT_NEAR(sigma_g_polished(10.6, 20.0) / sigma_g_polished(5.3, 20.0), 2.0, 1e-15);
  const double sg = sigma_g_very_rough(3.0, 40.0), u = 40.0 / (2.0 * 3.0);
  EXPECT_NEAR(u * u, 1.0 / (2.0 * sg * sg), 1e-12);
  // eq 153 is the eta_r-width of eq 141's exponent: (pi l_c / lambda)^2 = 1 / (2 sigma_g^2).
  const double sp = sigma_g_polished(8.0, 30.0), v = kPi * 30.0 / 8.0;
  EXPECT_NEAR(v * v, 1.0 / (2.0 * sp * sp), 1e-12);
}

// ---- Microfacet-coordinate rewrites (eqs 158-160) against the Q forms (113, 141, 142)

TEST(WaveOpticsMicrofacetForms, EqualTheQFormsAtSpecularAndDifferByOneMinusRdElsewhere) {
  // The rewrites replace Q/2 by F(theta_d) / S (G = 1); at specular 2F/Q = S = 1 exactly, so
  // the two forms agree to rounding (1e-12); elsewhere their ratio is (2F/Q)/S, i.e. the eq 150
  // deviation (tested above). Here: exact ratio identity to 1e-10 over random geometries, for
  // every pair, which also checks the restored (2 pi)^2 in eq 160's exponent.
  const MbkSurface s{0.8, 12.0};
  const double lambda = 8.0;
  const cd n(4.0, 10.0);
  for (double t : {0.0, 20.0, 45.0, 70.0}) {
    const ScatterGeometry g = scatter_geometry_deg(t, 0.0, t, 180.0);
    EXPECT_NEAR(mbk_microfacet_brdf(s, lambda, n, 1.3, g) / mbk_brdf(s, lambda, n, 1.3, g), 1.0,
                1e-12);
    EXPECT_NEAR(mbk_polished_microfacet_brdf(s, lambda, n, 1.3, g) /
                    mbk_polished_brdf(s, lambda, n, 1.3, g),
                1.0, 1e-12);
    EXPECT_NEAR(mbk_very_rough_microfacet_brdf(s, n, 1.3, g) / mbk_very_rough_brdf(s, n, 1.3, g),
                1.0, 1e-12);
  }
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> th(0.5, 85.0), ph(0.0, 360.0);
  for (int k = 0; k < 500; ++k) {
    const ScatterGeometry g = scatter_geometry_deg(th(rng), 0.0, th(rng), ph(rng));
    const double expect =
        2.0 * fresnel_unpolarized(g.cos_theta_d, n) / polarization_factor(g, n) / s_factor(g);
    const double a = mbk_brdf(s, lambda, n, 1.0, g);
    if (a > 1e-250) {
      EXPECT_NEAR(mbk_microfacet_brdf(s, lambda, n, 1.0, g) / a, expect, 1e-10 * expect);
    }
    const double b = mbk_polished_brdf(s, lambda, n, 1.0, g);
    if (b > 1e-250) {
      EXPECT_NEAR(mbk_polished_microfacet_brdf(s, lambda, n, 1.0, g) / b, expect, 1e-10 * expect);
    }
    const double c = mbk_very_rough_brdf(s, n, 1.0, g);
    if (c > 1e-250) {
      EXPECT_NEAR(mbk_very_rough_microfacet_brdf(s, n, 1.0, g) / c, expect, 1e-10 * expect);
    }
  }
}

TEST(WaveOpticsMicrofacetForms, CloseAtSmallAnglesDeviateAtLargeAngles) {
  // Near the specular lobe at small angles the rewrite is within the R_d bound (2.1% for
  // theta_i = 15 deg, theta_s <= 30 deg, 4 + 10i). At large theta_s, without a G, it deviates:
  // measured (theta_i = 15 deg, 4 + 10i) ratio rewrite / Q form 0.59-0.66 at theta_s = 75 deg
  // (S falls faster than 2F/Q), then 1/(c_i c_s) takes over: 9.4-9.6 at theta_s = 89.9 deg.
  const MbkSurface s{2.0, 20.0};
  const double lambda = 10.0;
  const cd n(4.0, 10.0);
  auto ratio = [&](double ts, double ps) {
    const ScatterGeometry g = scatter_geometry_deg(15.0, 0.0, ts, ps);
    return mbk_microfacet_brdf(s, lambda, n, 1.0, g) / mbk_brdf(s, lambda, n, 1.0, g);
  };
  for (double ts = 0.0; ts <= 30.0; ts += 1.0)
    for (double ps : {180.0, 150.0, 120.0})
      EXPECT_NEAR(ratio(ts, ps), 1.0, 0.021) << ts << " " << ps;
  for (double ps : {180.0, 90.0, 0.0}) {
    EXPECT_LT(ratio(75.0, ps), 0.7) << ps;
    EXPECT_GT(ratio(89.9, ps), 5.0) << ps;
  }
}

TEST(WaveOpticsMicrofacetForms, HorizonGuardsGiveZeroNotInfinity) {
  // Guard: 1/(c_i c_s cos^4 th) at cos = 0 returns 0; just above the horizon finite.
  const MbkSurface s{1.0, 10.0};
  const cd n(1.5, 1.0);
  for (const auto& g :
       {scatter_geometry_deg(90.0, 0.0, 30.0, 180.0), scatter_geometry_deg(30.0, 0.0, 90.0, 180.0),
        scatter_geometry_deg(90.0, 0.0, 90.0, 180.0)}) {
    EXPECT_EQ(mbk_microfacet_brdf(s, 10.0, n, 1.0, g), 0.0);
    EXPECT_EQ(mbk_polished_microfacet_brdf(s, 10.0, n, 1.0, g), 0.0);
    EXPECT_EQ(mbk_very_rough_microfacet_brdf(s, n, 1.0, g), 0.0);
  }
  const Vec3 wi = normalized(Vec3{1.0, 0.0, 1e-200});
  const ScatterGeometry g = make_scatter_geometry(wi, Vec3{-wi.x, 0.0, wi.z});
  const double f = mbk_very_rough_microfacet_brdf(s, n, 1.0, g);
  EXPECT_TRUE(std::isfinite(f));
  EXPECT_GT(f, 0.0);
}

// ---- eq 156

TEST(WaveOpticsCookTorranceQ, MatchesTheMicrofacetFormThroughSAtSpecular) {
  // eq 156 came from eq 38 (P = 1, G = 1) with F = Q S / 2 (eq 149). At specular S = 1 and
  // Q = 2F, so eq 156 equals rho_s sigma D_b F with sigma = 1/(4 c^2) (eq 37), D_b of eq 43 at
  // theta_h = 0, 1/(pi m^2). Tolerance 1e-13.
  for (const cd n : kIndices)
    for (double t : {0.0, 30.0, 60.0, 85.0}) {
      const ScatterGeometry g = scatter_geometry_deg(t, 0.0, t, 180.0);
      const double c = std::cos(t * kDegToRad), m = 0.2;
      const double expect = 0.7 * fresnel_unpolarized(c, n) / (4.0 * c * c) / (kPi * m * m);
      EXPECT_NEAR(cook_torrance_q_brdf(0.7, m, n, g), expect, 1e-13 * expect);
    }
}

TEST(WaveOpticsCookTorranceQ, ReciprocalFiniteAtGrazingZeroOnTheHorizon) {
  // No cross-section factor: finite for theta_i or theta_s = 90 deg (the microfacet form would
  // diverge); both on the horizon returns 0 (guard on (c_i + c_s)^-2).
  const cd n(1.7, 5.0);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> th(0.0, 90.0), ph(0.0, 360.0);
  for (int k = 0; k < 500; ++k) {
    const Vec3 wi = direction_from_deg(th(rng), 0.0), ws = direction_from_deg(th(rng), ph(rng));
    const double a = cook_torrance_q_brdf(1.0, 0.3, n, make_scatter_geometry(wi, ws));
    const double b = cook_torrance_q_brdf(1.0, 0.3, n, make_scatter_geometry(ws, wi));
    EXPECT_NEAR(a, b, 1e-13 * a);
  }
  const double f = cook_torrance_q_brdf(1.0, 0.3, n, scatter_geometry_deg(90.0, 0.0, 80.0, 180.0));
  EXPECT_TRUE(std::isfinite(f));
  EXPECT_GT(f, 0.0);
  EXPECT_EQ(cook_torrance_q_brdf(1.0, 0.3, n, scatter_geometry_deg(90.0, 0.0, 90.0, 180.0)), 0.0);
  EXPECT_EQ(cook_torrance_q_brdf(1.0, 0.3, n, scatter_geometry_deg(90.0, 0.0, 90.0, 90.0)), 0.0);
}

}  // namespace
}  // namespace brdf::phys
