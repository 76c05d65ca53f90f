// Planck (eq 23), brightness temperature (eq 5), band integration and the solar solid angle.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/radiometry.h"

namespace brdf::phys {
namespace {

// Independent long-double evaluation of eq 23 straight from the SI 2019 constants.
long double planck_ld(long double lambda_um, long double T) {
  const long double h = 6.62607015e-34L, c = 299792458.0L, k = 1.380649e-23L;
  const long double lam = lambda_um * 1e-6L;
  const long double x = h * c / (lam * k * T);
  return 2.0L * h * c * c / (lam * lam * lam * lam * lam) / std::expm1(x) * 1e-6L;
}

constexpr double kC2_um_K = 14387.768775039337;  // h c / k (SI 2019), um K

// Reference: eq 23 in long double; tolerance 1e-14 relative (a few ulp of double).
TEST(RadiometryPlanck, MatchesLongDoubleEvaluation) {
  const double cases[][2] = {{3.0, 150.0},  {8.0, 300.0},   {10.0, 300.0}, {12.0, 250.0},
                             {0.5, 5800.0}, {14.0, 6000.0}, {1.0, 300.0},  {100.0, 50.0}};
  for (const auto& c : cases) {
    const double L = planck_radiance(c[0], c[1]);
    const double ref = static_cast<double>(planck_ld(c[0], c[1]));
    EXPECT_NEAR(L / ref, 1.0, 1e-14) << "lambda " << c[0] << " um, T " << c[1] << " K";
  }
  // A familiar value: a 300 K blackbody at 10 um is 9.924 W m^-2 sr^-1 um^-1.
  EXPECT_NEAR(planck_radiance(10.0, 300.0), 9.92403, 1e-5);
}

// Both branches of the implementation (x <= 1, 1 < x < 700, log domain beyond) against the
// long-double formula right at their seams. Tolerance max(1e-14, 4 x eps) relative: the
// double exponent x itself carries a rounding of ~x eps, which exp passes on unchanged.
TEST(RadiometryPlanck, ContinuousAcrossEvaluationBranches) {
  const double lambda = 10.0;
  for (double x : {0.999, 1.0, 1.001, 699.9, 700.0, 700.1, 705.0}) {
    const double T = kC2_um_K / (lambda * x);
    const double ref = static_cast<double>(planck_ld(lambda, T));
    const double tol = std::fmax(1e-14, 4.0 * x * std::numeric_limits<double>::epsilon());
    EXPECT_NEAR(planck_radiance(lambda, T) / ref, 1.0, tol) << "x = " << x;
  }
}

// Reference: Wien's displacement law, lambda_max T = 2897.771955 um K (CODATA 2018, exact to
// the digits shown). The maximum is located by golden-section search to 1e-9 relative;
// tolerance 1e-6 relative.
TEST(RadiometryPlanck, PeakFollowsWienDisplacementLaw) {
  for (double T : {250.0, 300.0, 1000.0, 5800.0}) {
    const double expected = 2897.771955 / T;
    double a = 0.5 * expected, b = 2.0 * expected;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = planck_radiance(x1, T), f2 = planck_radiance(x2, T);
    while (b - a > 1e-9 * expected) {
      if (f1 < f2) {
        a = x1;
        x1 = x2;
        f1 = f2;
        x2 = a + g * (b - a);
        f2 = planck_radiance(x2, T);
      } else {
        b = x2;
        x2 = x1;
        f2 = f1;
        x1 = b - g * (b - a);
        f1 = planck_radiance(x1, T);
      }
    }
    EXPECT_NEAR(0.5 * (a + b) / expected, 1.0, 1e-6) << "T = " << T;
  }
}

// Reference: Stefan-Boltzmann, pi * int L_B dlambda = sigma T^4, sigma = 2 pi^5 k^4 /
// (15 h^3 c^2) = 5.670374419e-8 W m^-2 K^-4 (CODATA 2018). Trapezoid rule in ln(lambda)
// (spectrally accurate for this smooth, doubly decaying integrand) from x = c2/(lambda T) = 300
// down to x = 1e-4, plus the analytic Rayleigh-Jeans tail; tolerance 1e-9 relative.
TEST(RadiometryPlanck, IntegratesToStefanBoltzmann) {
  const double sigma = 5.670374419e-8;
  const long double h = 6.62607015e-34L, c = 299792458.0L, k = 1.380649e-23L;
  const long double pi = 3.14159265358979323846264338327950288L;
  const long double sigma_si =
      2.0L * std::pow(pi, 5.0L) * std::pow(k, 4.0L) / (15.0L * h * h * h * c * c);
  EXPECT_NEAR(static_cast<double>(sigma_si) / sigma, 1.0, 1e-9);
  for (double T : {150.0, 300.0, 5800.0}) {
    const double x_hi = 300.0, x_lo = 1e-4;
    const double u0 = std::log(kC2_um_K / (T * x_hi)), u1 = std::log(kC2_um_K / (T * x_lo));
    const int n = 6000;
    const double du = (u1 - u0) / n;
    long double sum = 0.0L;
    for (int i = 0; i <= n; ++i) {
      const double lam = std::exp(u0 + i * du);
      const long double wgt = (i == 0 || i == n) ? 0.5L : 1.0L;
      sum += wgt * planck_radiance(lam, T) * static_cast<long double>(lam);
    }
    sum *= du;
    // Tail beyond lambda(x_lo): (c1 T^4 / c2^4) int_0^x_lo x^3/(e^x-1) dx, series in x.
    const long double c1 = 2.0L * h * c * c * 1e24L;
    const long double xl = x_lo;
    const long double tail = c1 * std::pow(static_cast<long double>(T), 4.0L) /
                             std::pow(static_cast<long double>(kC2_um_K), 4.0L) *
                             (xl * xl * xl / 3.0L - xl * xl * xl * xl / 8.0L);
    const double exitance = static_cast<double>(pi * (sum + tail));
    EXPECT_NEAR(exitance / (sigma * T * T * T * T), 1.0, 1e-9) << "T = " << T;
  }
}

// Round trip eq 5 o eq 23 over the LWIR/MWIR domain; tolerance 1e-11 K: eq 5 inverts eq 23 in
// closed form, so only rounding remains, a few ulp of T (ulp(6000 K) = 9.1e-13 K; measured
// 1.8e-12 K), with a margin of 5.
TEST(RadiometryBrightness, InvertsPlanckToNanoKelvin) {
  double worst = 0.0;
  for (double lambda = 3.0; lambda <= 14.0 + 1e-12; lambda += 0.25) {
    for (double T = 150.0; T <= 6000.0; T *= 1.07) {
      const double back = brightness_temperature(lambda, planck_radiance(lambda, T));
      worst = std::fmax(worst, std::fabs(back - T));
      ASSERT_NEAR(back, T, 1e-11) << "lambda " << lambda << " um, T " << T << " K";
    }
  }
  std::printf("[ measured ] worst |BT(L_B(T)) - T| over 3-14 um, 150-6000 K: %.3g K\n", worst);
}

// Hard cases of eq 23 (DESIGN.md section 4): defined values, never inf or NaN from overflow.
TEST(RadiometryPlanck, HardCasesHaveDefinedValues) {
  // Very short lambda*T: exp(c2/(lambda T)) overflows; radiance is exactly 0, not NaN.
  EXPECT_EQ(planck_radiance(0.1, 10.0), 0.0);
  EXPECT_EQ(planck_radiance(3.0, 1.0), 0.0);
  EXPECT_EQ(planck_radiance(1e-3, 300.0), 0.0);
  // Subnormal results come out with subnormal precision (here ~1e-9 relative), not as 0.
  {
    const double T = kC2_um_K / (1.0 * 740.0);
    const double L = planck_radiance(1.0, T);
    const double ref = static_cast<double>(planck_ld(1.0, T));
    EXPECT_GT(L, 0.0);
    EXPECT_LT(L, std::numeric_limits<double>::min());
    EXPECT_NEAR(L / ref, 1.0, 1e-8);
  }
  EXPECT_EQ(planck_radiance(10.0, 0.0), 0.0);  // T = 0 emits nothing
  EXPECT_TRUE(std::isnan(planck_radiance(10.0, -1.0)));
  EXPECT_TRUE(std::isnan(planck_radiance(10.0, std::nan(""))));
  EXPECT_TRUE(std::isnan(planck_radiance(std::nan(""), 300.0)));
  EXPECT_TRUE(std::isnan(planck_radiance(0.0, 300.0)));
  EXPECT_TRUE(std::isnan(planck_radiance(-8.0, 300.0)));
  EXPECT_EQ(planck_radiance(10.0, std::numeric_limits<double>::infinity()),
            std::numeric_limits<double>::infinity());
  // Very large T stays finite and follows Rayleigh-Jeans c1 lambda T / (c2 lambda^5).
  const double T_big = 1e12;
  const double rj = 2.0 * 6.62607015e-34 * 299792458.0 * 299792458.0 * 1e24 / std::pow(10.0, 5) *
                    10.0 * T_big / kC2_um_K;
  EXPECT_NEAR(planck_radiance(10.0, T_big) / rj, 1.0, 1e-8);
}

// Hard cases of eq 5: 0 -> 0 K exactly; negative and NaN -> NaN; subnormal -> small finite T
// (reference: eq 5 in long double); huge -> Rayleigh-Jeans T = c2 / (lambda y) (1 + y/2),
// y = c1 / (lambda^5 L), to 1e-12.
TEST(RadiometryBrightness, HardCasesHaveDefinedValues) {
  EXPECT_EQ(brightness_temperature(8.0, 0.0), 0.0);
  EXPECT_TRUE(std::isnan(brightness_temperature(8.0, -1e-3)));
  EXPECT_TRUE(std::isnan(brightness_temperature(8.0, -0.0 - 5.0)));
  EXPECT_TRUE(std::isnan(brightness_temperature(8.0, std::nan(""))));
  EXPECT_TRUE(std::isnan(brightness_temperature(-8.0, 1.0)));
  EXPECT_EQ(brightness_temperature(8.0, std::numeric_limits<double>::infinity()),
            std::numeric_limits<double>::infinity());
  // -0.0 is zero radiance.
  EXPECT_EQ(brightness_temperature(8.0, -0.0), 0.0);

  const long double c1 = 2.0L * 6.62607015e-34L * 299792458.0L * 299792458.0L * 1e24L;
  for (double L : {std::numeric_limits<double>::denorm_min(), 1e-310, 1e-300}) {
    const double T = brightness_temperature(10.0, L);
    ASSERT_TRUE(std::isfinite(T));
    EXPECT_GT(T, 0.0);
    const long double ref =
        static_cast<long double>(kC2_um_K) /
        (10.0L * std::log1p(c1 / (std::pow(10.0L, 5.0L) * static_cast<long double>(L))));
    EXPECT_NEAR(T / static_cast<double>(ref), 1.0, 1e-14) << "L = " << L;
  }
  for (double L : {1e200, 1e300, 1e304}) {
    const double T = brightness_temperature(10.0, L);
    ASSERT_TRUE(std::isfinite(T)) << "L = " << L;
    const double y = static_cast<double>(c1 / std::pow(10.0L, 5.0L)) / L;
    EXPECT_NEAR(T / (kC2_um_K / (10.0 * y) * (1.0 + 0.5 * y)), 1.0, 1e-12);
  }
  // A radiance whose temperature exceeds the double range (~2e311 K here) is +inf, not NaN.
  EXPECT_EQ(brightness_temperature(10.0, std::numeric_limits<double>::max()),
            std::numeric_limits<double>::infinity());
}

// Reference: central difference of eq 23 in long double (step 1e-6 T: truncation ~ (x 1e-6)^2,
// rounding ~ 1e-13); tolerance 1e-8 relative.
TEST(RadiometryPlanck, TemperatureDerivativeMatchesFiniteDifference) {
  for (double lambda : {3.0, 8.0, 10.0, 12.5}) {
    for (double T : {150.0, 300.0, 1000.0, 5800.0}) {
      const long double dT = 1e-6L * T;
      const long double fd = (planck_ld(lambda, T + dT) - planck_ld(lambda, T - dT)) / (2 * dT);
      EXPECT_NEAR(planck_radiance_dT(lambda, T) / static_cast<double>(fd), 1.0, 1e-8)
          << lambda << " um, " << T << " K";
    }
  }
  EXPECT_EQ(planck_radiance_dT(10.0, 0.0), 0.0);
  EXPECT_EQ(planck_radiance_dT(0.1, 10.0), 0.0);
  EXPECT_TRUE(std::isnan(planck_radiance_dT(10.0, -3.0)));
}

// Independent reference for band radiance: composite Simpson (40000 intervals) in long
// double over the truncated Gaussian response, eq 23 in long double.
long double band_radiance_reference(double center, double fwhm, double T) {
  const int n = 40000;
  const long double a = center - 3.0L * fwhm, b = center + 3.0L * fwhm;
  const long double hstep = (b - a) / n;
  long double num = 0.0L, den = 0.0L;
  for (int i = 0; i <= n; ++i) {
    const long double lam = a + i * hstep;
    const long double t = (lam - center) / fwhm;
    const long double r = std::exp(-4.0L * std::log(2.0L) * t * t);
    const long double w = (i == 0 || i == n) ? 1.0L : ((i % 2) ? 4.0L : 2.0L);
    num += w * r * planck_ld(lam, T);
    den += w * r;
  }
  return num / den;
}

// Band radiance against the Simpson reference, fwhm / center up to 0.1 at 3 and 10 um;
// tolerance 1e-13 relative.
TEST(RadiometryBand, MatchesIndependentQuadrature) {
  double worst = 0.0;
  for (double center : {3.0, 10.0}) {
    for (double fraction : {0.005, 0.01, 0.05, 0.1}) {
      for (double T : {150.0, 300.0, 1000.0, 6000.0}) {
        const double fwhm = fraction * center;
        const double L = band_radiance({center, fwhm}, T);
        const double ref = static_cast<double>(band_radiance_reference(center, fwhm, T));
        worst = std::fmax(worst, std::fabs(L / ref - 1.0));
        EXPECT_NEAR(L / ref, 1.0, 1e-13) << center << " um, fwhm " << fwhm << ", T " << T;
      }
    }
  }
  std::printf("[ measured ] band quadrature worst relative error (fwhm/center <= 0.1): %.2g\n",
              worst);
}

// Narrow-band limit: L_band - L_B(center) = (1/2) L_B'' s^2 + O(fwhm^4), s^2 the variance of
// the response (fwhm^2 / (8 ln 2) for the Gaussian; the truncation changes it by 1e-10).
// Reference L_B'' from a long-double central difference; tolerance 1e-3 of the term for
// fwhm = 1e-4 .. 1e-2 um (so the band value tends to the monochromatic one as fwhm^2), and
// fwhm = 0 is exactly the monochromatic value.
TEST(RadiometryBand, NarrowBandTendsToMonochromatic) {
  const double center = 10.0;
  for (double T : {200.0, 300.0, 1000.0}) {
    const long double dl = 1e-3L;
    const long double d2 =
        (planck_ld(center + dl, T) - 2.0L * planck_ld(center, T) + planck_ld(center - dl, T)) /
        (dl * dl);
    for (double fwhm : {1e-4, 1e-3, 1e-2}) {
      const double var = fwhm * fwhm / (8.0 * std::log(2.0));
      const double predicted = 0.5 * static_cast<double>(d2) * var;
      const double got = band_radiance({center, fwhm}, T) - planck_radiance(center, T);
      EXPECT_NEAR(got / predicted, 1.0, 1e-3) << "T " << T << ", fwhm " << fwhm;
    }
    EXPECT_EQ(band_radiance({center, 0.0}, T), planck_radiance(center, T));
  }
}

// Band brightness temperature inverts band radiance, 150-6000 K, 3-14 um; tolerance 2e-10 K:
// the safeguarded Newton stops once its step is below 1e-10 K (measured 9.6e-11 K), margin 2.
TEST(RadiometryBand, BrightnessTemperatureInvertsBandRadiance) {
  double worst = 0.0;
  for (double center = 3.0; center <= 14.0; center += 0.5) {
    for (double fwhm : {0.02, 0.1, 0.5}) {
      for (double T = 150.0; T <= 6000.0; T *= 1.3) {
        const SpectralBand band{center, fwhm};
        const double back = band_brightness_temperature(band, band_radiance(band, T));
        worst = std::fmax(worst, std::fabs(back - T));
        ASSERT_NEAR(back, T, 2e-10) << center << " um, fwhm " << fwhm << ", T " << T;
      }
    }
  }
  std::printf("[ measured ] worst band BT round trip: %.3g K\n", worst);
  const SpectralBand b{10.0, 0.1};
  EXPECT_EQ(band_brightness_temperature(b, 0.0), 0.0);
  EXPECT_TRUE(std::isnan(band_brightness_temperature(b, -1.0)));
  EXPECT_TRUE(std::isnan(band_brightness_temperature(b, std::nan(""))));
  // Far tails: tiny and huge radiances stay finite and invert.
  for (double T : {20.0, 40.0, 1e5, 1e8}) {
    const double L = band_radiance(b, T);
    ASSERT_GT(L, 0.0);
    EXPECT_NEAR(band_brightness_temperature(b, L) / T, 1.0, 1e-13) << "T " << T;
  }
}

// The error of treating a band as monochromatic at its centre. At 10 um, fwhm 0.1 um, 300 K
// the difference T_mono(L_band) - T is the second-moment shift (1/2) L_B'' s^2 / (dL_B/dT)
// (within 1e-3 of it); its measured value is printed.
TEST(RadiometryBand, WideBandDiffersFromMonochromaticByTheSecondMoment) {
  const SpectralBand band{10.0, 0.1};
  for (double T : {250.0, 300.0, 350.0}) {
    const double Lb = band_radiance(band, T);
    const double t_mono = brightness_temperature(band.center_um, Lb);
    const double t_band = band_brightness_temperature(band, Lb);
    EXPECT_NEAR(t_band, T, 1e-9);
    const long double dl = 1e-3L;
    const long double d2 =
        (planck_ld(10.0 + dl, T) - 2.0L * planck_ld(10.0, T) + planck_ld(10.0 - dl, T)) / (dl * dl);
    const double var = band.fwhm_um * band.fwhm_um / (8.0 * std::log(2.0));
    const double predicted = 0.5 * static_cast<double>(d2) * var / planck_radiance_dT(10.0, T);
    EXPECT_NEAR((t_mono - T) / predicted, 1.0, 1e-3);
    std::printf("[ measured ] 10 um, fwhm 0.1 um, T = %.0f K: T_mono(L_band) - T = %.4g K\n", T,
                t_mono - T);
  }
}

TEST(RadiometryBand, RejectsInvalidBands) {
  EXPECT_THROW(band_radiance({0.0, 0.1}, 300.0), InputError);
  EXPECT_THROW(band_radiance({-10.0, 0.1}, 300.0), InputError);
  EXPECT_THROW(band_radiance({10.0, -0.1}, 300.0), InputError);
  EXPECT_THROW(band_radiance({10.0, std::nan("")}, 300.0), InputError);
  EXPECT_THROW(band_radiance({1.0, 0.34}, 300.0), InputError);  // 1 - 3 * 0.34 < 0
  EXPECT_THROW(band_brightness_temperature({1.0, 0.5}, 1.0), InputError);
  // Response: 1 at the centre, 1/2 at half the fwhm, 0 beyond 3 fwhm.
  EXPECT_DOUBLE_EQ(band_response({10.0, 0.1}, 10.0), 1.0);
  EXPECT_NEAR(band_response({10.0, 0.1}, 10.05), 0.5, 1e-13);  // 10.05 is inexact
  EXPECT_EQ(band_response({10.0, 0.1}, 10.31), 0.0);
}

// Reference: exact cone 4 pi sin^2(asin(R/d) / 2) in long double (1e-15 relative); the
// commonly tabulated 6.794e-5 sr for the mean Sun (4 digits); limits R = 0 and R = d.
TEST(RadiometrySun, SolidAngleIsTheExactCone) {
  const long double s = 6.957e8L / 1.495978707e11L;
  const long double half = std::asin(s) / 2.0L;
  const long double exact =
      4.0L * 3.14159265358979323846264338327950288L * std::sin(half) * std::sin(half);
  EXPECT_NEAR(sun_solid_angle_sr() / static_cast<double>(exact), 1.0, 1e-15);
  EXPECT_NEAR(sun_solid_angle_sr(), 6.794e-5, 0.0005e-5);
  EXPECT_NEAR(sun_solid_angle_sr(kSunRadius_m, kSunDistance_m), sun_solid_angle_sr(), 0.0);
  EXPECT_EQ(sun_solid_angle_sr(0.0, 1.0), 0.0);
  EXPECT_NEAR(sun_solid_angle_sr(1.0, 1.0), kTwoPi, 1e-15);  // a disc filling the hemisphere
  // Tiny cones keep full precision (no 1 - cos cancellation): Omega = pi s^2 (1 + s^2/4).
  EXPECT_NEAR(sun_solid_angle_sr(1e-9, 1.0) / (kPi * 1e-18), 1.0, 1e-15);
  EXPECT_THROW(sun_solid_angle_sr(2.0, 1.0), InputError);
  EXPECT_THROW(sun_solid_angle_sr(-1.0, 1.0), InputError);
  EXPECT_THROW(sun_solid_angle_sr(1.0, 0.0), InputError);
  EXPECT_THROW(sun_solid_angle_sr(std::nan(""), 1.0), InputError);
}

}  // namespace
}  // namespace brdf::phys
