// The MBK series of eq 113 and its polished (eq 141) and very rough (eq 142) limits.
// References: a brute-force long-double sum of every term (written here, independent of the
// log-space walk), the closed form sum_m g^m/(m! m) = Ei(g) - gamma - ln g, and the validity
// statements of seed section 6.1 (Krywonos' bounds g < 0.025 and g > 800).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <limits>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/geometry.h"
#include "lut/physics/wave_optics.h"

namespace brdf::phys {
namespace {

// log of exp(-g) sum_{m=1}^{M} g^m / (m! m) exp(-a/m), every term in long double (64-bit
// mantissa: |log term| ~ 1e4 keeps ~1e-15 absolute), M far beyond the largest term.
long double brute_log_series(double g, double a) {
  const long double G = g, A = a, lg = std::log(G);
  const long M = static_cast<long>(10.0 * g + 10.0 * std::sqrt(a) + 2000.0);
  std::vector<long double> L(static_cast<std::size_t>(M) + 1);
  long double mx = -std::numeric_limits<long double>::infinity();
  for (long m = 1; m <= M; ++m) {
    const long double mm = static_cast<long double>(m);
    L[static_cast<std::size_t>(m)] = mm * lg - std::lgamma(mm + 1.0L) - G - std::log(mm) - A / mm;
    mx = std::max(mx, L[static_cast<std::size_t>(m)]);
  }
  long double s = 0;
  for (long m = 1; m <= M; ++m) s += std::exp(L[static_cast<std::size_t>(m)] - mx);
  return mx + std::log(s);
}

TEST(WaveOpticsSeries, MatchesBruteForceLongDoubleOnAndFarOffSpecular) {
  // Relative error of the series value <= 1e-12 (|delta log| <= 1e-12) for g = 1e-4 ... 1e4 and
  // a = (pi l_c eta_r / lambda)^2 from 0 (specular) to 1e6 (far wings, where the value
  // underflows double and only its log is representable). Measured worst: 4.7e-13 at
  // g = 0.025, a = 1e6, which is the conditioning of exp(-a/m) (|a/m| ~ 3e3 times eps).
  if (std::numeric_limits<long double>::digits < 64) GTEST_SKIP() << "needs 64-bit long double";
  for (double g : {1e-4, 0.025, 1.0, 30.0, 800.0, 2000.0, 1e4}) {
    for (double a : {0.0, 1.0, 50.0, 5e3, 1e5, 1e6}) {
      const MbkSeriesSum s = mbk_series_log(g, a);
      const long double ref = brute_log_series(g, a);
      EXPECT_NEAR(s.log_value, static_cast<double>(ref), 1e-12) << "g " << g << " a " << a;
      if (ref > -700.0L) {
        const double v = mbk_series(g, a), rv = static_cast<double>(std::exp(ref));
        EXPECT_NEAR(v, rv, 1e-12 * rv) << "g " << g << " a " << a;
      }
    }
  }
}

TEST(WaveOpticsSeries, LargestTermMovesFarAboveGInTheWings) {
  // No fixed cut-off can work: at g = 1e-4 the largest term is m = 1 at specular but m = 28
  // at a = 1e4 (solution of a/m^2 ~ ln(m/g)); at g = 800 it moves from ~g to 1366 at a = 1e6.
  EXPECT_EQ(mbk_series_log(1e-4, 0.0).m_peak, 1);
  EXPECT_GE(mbk_series_log(1e-4, 1e4).m_peak, 25);
  EXPECT_NEAR(static_cast<double>(mbk_series_log(800.0, 0.0).m_peak), 800.0, 3.0);
  EXPECT_GT(mbk_series_log(800.0, 1e6).m_peak, 1300);
}

TEST(WaveOpticsSeries, SpecularValueEqualsExponentialIntegralClosedForm) {
  // a = 0: sum_{m>=1} g^m/(m! m) = Ein(g) = Ei(g) - gamma - ln g (std::expint is Ei).
  // Tolerance 1e-13 relative (std::expint accuracy).
  constexpr double kEulerGamma = 0.57721566490153286061;
  for (double g : {1.0, 2.5, 10.0, 30.0, 100.0, 600.0}) {
    const double log_ein = std::log(std::expint(g) - kEulerGamma - std::log(g));
    EXPECT_NEAR(mbk_series_log(g, 0.0).log_value, log_ein - g, 1e-13 * std::fabs(log_ein)) << g;
  }
}

TEST(WaveOpticsSeries, GuardsAndExtremes) {
  // g = 0 (sigma_s = 0): no diffuse scatter, log = -inf, value exactly 0 (no NaN).
  EXPECT_EQ(mbk_series_log(0.0, 0.0).log_value, -std::numeric_limits<double>::infinity());
  EXPECT_EQ(mbk_series(0.0, 5.0), 0.0);
  // a = inf: exp(-a/m) = 0 for every m.
  EXPECT_EQ(mbk_series(1.0, std::numeric_limits<double>::infinity()), 0.0);
  // NaN in, NaN out.
  EXPECT_TRUE(std::isnan(mbk_series(std::nan(""), 1.0)));
  EXPECT_TRUE(std::isnan(mbk_series(1.0, std::nan(""))));
  // Tiny g: the m = 1 term g exp(-a) dominates; relative 1e-15.
  EXPECT_NEAR(mbk_series_log(1e-300, 2.0).log_value, std::log(1e-300) - 2.0, 1e-12);
  // Very large g: finite, and the sum approaches 1/g (E[1/m] of a Poisson law, 1/g + 1/g^2 ...).
  for (double g : {1e4, 1e6}) {
    const MbkSeriesSum s = mbk_series_log(g, 0.0);
    EXPECT_TRUE(std::isfinite(s.log_value));
    EXPECT_NEAR(s.log_value, -std::log(g) + std::log1p(1.0 / g), 3.0 / (g * g)) << g;
  }
  // Far wing at large g: underflows in value, finite log, terminates.
  const MbkSeriesSum far = mbk_series_log(1e4, 1e9);
  EXPECT_TRUE(std::isfinite(far.log_value));
  EXPECT_LT(far.log_value, -745.0);
  EXPECT_EQ(mbk_series(1e4, 1e9), 0.0);
}

TEST(WaveOpticsSeries, AsfIsZeroWithoutRoughnessAndFiniteOnTheHorizon) {
  // Guard: sigma_s = 0 gives f_a = 0 off (and at) specular; cos theta = 0 is finite (eq 113
  // has no division by a cosine).
  for (const auto& g :
       {scatter_geometry_deg(30.0, 0.0, 30.0, 180.0), scatter_geometry_deg(30.0, 0.0, 50.0, 120.0),
        scatter_geometry_deg(90.0, 0.0, 90.0, 180.0), scatter_geometry_deg(90.0, 0.0, 40.0, 0.0)}) {
    EXPECT_EQ(mbk_asf(MbkSurface{0.0, 10.0}, 10.0, g), 0.0);
    const double f = mbk_asf(MbkSurface{2.0, 10.0}, 10.0, g);
    EXPECT_TRUE(std::isfinite(f));
    EXPECT_GE(f, 0.0);
  }
  // Both on the horizon: g = 0, f_a = 0.
  EXPECT_EQ(mbk_asf(MbkSurface{2.0, 10.0}, 10.0, scatter_geometry_deg(90.0, 0.0, 90.0, 180.0)),
            0.0);
}

// Surface with the specular g0 of eq 110 at theta_i.
MbkSurface surface_with_g0(double g0, double wavelength_um, double theta_i_deg, double lc_um) {
  return {std::sqrt(g0) * wavelength_um / (4.0 * kPi * std::cos(theta_i_deg * kDegToRad)), lc_um};
}

TEST(WaveOpticsLimits, PolishedFormAgreesWithSeriesWhereSmoothWithinThreeQuartersOfG) {
  // Seed 6.1: polished (eq 141) for g < 0.025, "<1% for theta_i <= 70 deg". Measured in the
  // lobe core (f_p >= 0.1 of its peak), pointwise where g(theta_i, theta_s) < 0.025:
  // |f_series / f_p - 1| <= 0.746 g, i.e. < 1% only for g < 0.0134; at g = 0.025 the error is
  // 1.86% (eq 141 drops exp(-g); the m = 2 term adds back g/4 e^(a/2)). Tolerance 0.76 g.
  const double lambda = 10.0, lc = 30.0;
  for (double g0 : {0.0125, 0.025})
    for (double ti : {0.0, 30.0, 50.0, 70.0}) {
      const MbkSurface s = surface_with_g0(g0, lambda, ti, lc);
      const double peak = mbk_polished_asf(s, lambda, scatter_geometry_deg(ti, 0.0, ti, 180.0));
      int checked = 0;
      for (double ts = 0.0; ts < 89.9; ts += 0.25)
        for (double ps = 90.0; ps <= 180.0; ps += 10.0) {
          const ScatterGeometry g = scatter_geometry_deg(ti, 0.0, ts, ps);
          const double gg = mbk_roughness_g(s.sigma_s_um, lambda, g.cos_theta_i, g.cos_theta_s);
          const double fp = mbk_polished_asf(s, lambda, g);
          if (gg >= 0.025 || fp < 0.1 * peak) continue;
          ++checked;
          EXPECT_NEAR(mbk_asf(s, lambda, g) / fp, 1.0, 0.76 * gg) << g0 << " " << ti << " " << ts;
          if (gg < 0.0134) { EXPECT_NEAR(mbk_asf(s, lambda, g) / fp, 1.0, 0.01); }
        }
      EXPECT_GT(checked, 10);
    }
  // At the seed's bound itself the peak error exceeds 1%.
  const MbkSurface s = surface_with_g0(0.025, lambda, 30.0, lc);
  const ScatterGeometry spec = scatter_geometry_deg(30.0, 0.0, 30.0, 180.0);
  EXPECT_NEAR(mbk_asf(s, lambda, spec) / mbk_polished_asf(s, lambda, spec), 1.0 - 0.0186, 2e-4);
}

TEST(WaveOpticsLimits, PolishedFormDisagreesOutsideItsDomain) {
  // g0 = 1: the peak is off by ~50% (measured 0.515); far in the wings (theta_s = 75 deg for
  // theta_i = 30 deg) the polished Gaussian falls orders of magnitude faster than the series.
  const double lambda = 10.0, lc = 30.0;
  const MbkSurface s = surface_with_g0(1.0, lambda, 30.0, lc);
  const ScatterGeometry spec = scatter_geometry_deg(30.0, 0.0, 30.0, 180.0);
  EXPECT_LT(mbk_asf(s, lambda, spec) / mbk_polished_asf(s, lambda, spec), 0.6);
  const ScatterGeometry wing = scatter_geometry_deg(30.0, 0.0, 75.0, 180.0);
  EXPECT_GT(mbk_asf(s, lambda, wing) / mbk_polished_asf(s, lambda, wing), 1000.0);
  // Small g but far wing: still no agreement (m = 2 term e^(a/2) g/4 wins).
  const MbkSurface t = surface_with_g0(0.005, lambda, 30.0, lc);
  EXPECT_GT(mbk_asf(t, lambda, wing) / mbk_polished_asf(t, lambda, wing), 2.0);
}

TEST(WaveOpticsLimits, VeryRoughFormAgreesWithSeriesWhereVeryRough) {
  // Seed 6.1: very rough (eq 142) for g > 800, "<1%". Measured pointwise where
  // g(theta_i, theta_s) > 800 and f_vr >= 0.01 of its peak: <= 0.42% (0.13% at the peak,
  // ~1/g). Tolerance 1%. (g0 = 900 so that the region g > 800 covers the lobe core.)
  const double lambda = 10.0;
  for (double ti : {0.0, 30.0, 50.0, 70.0}) {
    MbkSurface s = surface_with_g0(900.0, lambda, ti, 1.0);
    s.lc_um = s.sigma_s_um / 0.1;  // sigma_g = 0.14
    const double peak = mbk_very_rough_asf(s, scatter_geometry_deg(ti, 0.0, ti, 180.0));
    int checked = 0;
    for (double ts = 0.0; ts < 89.9; ts += 1.0)
      for (double ps = 90.0; ps <= 180.0; ps += 15.0) {
        const ScatterGeometry g = scatter_geometry_deg(ti, 0.0, ts, ps);
        const double gg = mbk_roughness_g(s.sigma_s_um, lambda, g.cos_theta_i, g.cos_theta_s);
        const double fv = mbk_very_rough_asf(s, g);
        if (gg <= 800.0 || fv < 0.01 * peak) continue;
        ++checked;
        EXPECT_NEAR(mbk_asf(s, lambda, g) / fv, 1.0, 0.01) << ti << " " << ts << " " << ps;
      }
    EXPECT_GT(checked, 20) << ti;
  }
}

TEST(WaveOpticsLimits, VeryRoughFormDisagreesOutsideItsDomain) {
  // g0 = 10: 13% at the peak; g0 = 100: more than 1% within the lobe (f >= 0.01 peak).
  const double lambda = 10.0;
  MbkSurface s = surface_with_g0(10.0, lambda, 30.0, 1.0);
  s.lc_um = s.sigma_s_um / 0.1;
  const ScatterGeometry spec = scatter_geometry_deg(30.0, 0.0, 30.0, 180.0);
  EXPECT_GT(mbk_asf(s, lambda, spec) / mbk_very_rough_asf(s, spec), 1.10);
  MbkSurface t = surface_with_g0(100.0, lambda, 30.0, 1.0);
  t.lc_um = t.sigma_s_um / 0.1;
  const double peak = mbk_very_rough_asf(t, spec);
  double worst = 0.0;
  for (double ts = 0.0; ts < 89.0; ts += 1.0) {
    const ScatterGeometry g = scatter_geometry_deg(30.0, 0.0, ts, 180.0);
    if (mbk_very_rough_asf(t, g) >= 0.01 * peak)
      worst = std::max(worst, std::fabs(mbk_asf(t, lambda, g) / mbk_very_rough_asf(t, g) - 1.0));
  }
  EXPECT_GT(worst, 0.01);
}

TEST(WaveOpticsLimits, VeryRoughGuardsOnTheHorizon) {
  // Guard: (c_i + c_s)^-2 with both on the horizon returns 0; near exact grazing specular the
  // value is clamped to the largest double (finite), never inf/NaN.
  const MbkSurface s{5.0, 50.0};
  EXPECT_EQ(mbk_very_rough_asf(s, scatter_geometry_deg(90.0, 0.0, 90.0, 180.0)), 0.0);
  EXPECT_EQ(mbk_very_rough_brdf(s, {4.0, 10.0}, 1.0, scatter_geometry_deg(90.0, 0.0, 90.0, 180.0)),
            0.0);
  const Vec3 wi = normalized(Vec3{1.0, 0.0, 1e-170});
  const ScatterGeometry g = make_scatter_geometry(wi, Vec3{-wi.x, 0.0, wi.z});
  const double f = mbk_very_rough_brdf(s, {4.0, 10.0}, 1.0, g);
  EXPECT_TRUE(std::isfinite(f));
  EXPECT_GT(f, 1e300);
  EXPECT_TRUE(std::isfinite(
      mbk_very_rough_brdf(s, {4.0, 10.0}, 1.0, scatter_geometry_deg(90.0, 0.0, 30.0, 180.0))));
}

}  // namespace
}  // namespace brdf::phys
