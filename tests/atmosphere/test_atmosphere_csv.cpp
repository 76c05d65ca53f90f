// Spectral atmosphere files (lut/io/atmosphere_csv.h) and their band integrals
// (lut/io/atmosphere_bands.h): unit conversions against hand-worked values, the bad-input lines,
// and the band integrals of a synthetic line-by-line atmosphere against the test's own
// composite Simpson rule at forty points per file interval (independent of the product's
// Gauss-Legendre pieces).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "lut/io/atmosphere_bands.h"
#include "lut/io/atmosphere_csv.h"
#include "lut/physics/errors.h"
#include "synthetic_atmosphere.h"

namespace brdf {
namespace {

using io::parse_atmosphere_csv;
using testing::FileSamples;
using ::testing::HasSubstr;
using testing::samples_of;
using testing::simpson_band;

std::string error_of(const std::string& text, const std::string& source = "atm.csv") {
  try {
    parse_atmosphere_csv(text, source);
  } catch (const phys::InputError& e) { return e.what(); }
  return "";
}

TEST(AtmosphereCsv, UnitConversionsHandWorked) {
  // 1000 cm^-1 = 10 um: 100 uW cm^-2 sr^-1 / cm^-1 = 1 W m^-2 sr^-1 / cm^-1; d nu / d lambda =
  // 1e4 / 10^2 = 100 cm^-1 per um, so 100 W m^-2 sr^-1 um^-1. At 800 cm^-1 (12.5 um):
  // 1e4 / 12.5^2 = 64 cm^-1 per um: 64 W m^-2 sr^-1 um^-1.
  const auto s = parse_atmosphere_csv(
      "wavenumber_cm-1,transmission,path_radiance_uW_cm2_sr_cm-1,downwelling_uW_cm2_sr_cm-1,"
      "solar_irradiance_uW_cm2_cm-1\n"
      "800,0.5,100,50,200\n1000,0.25,100,50,200\n",
      "u.csv");
  ASSERT_EQ(s.size(), 2u);
  EXPECT_DOUBLE_EQ(io::per_um(s.path, s.path.values[1], 10.0), 100.0);
  EXPECT_DOUBLE_EQ(io::per_um(s.path, s.path.values[0], 12.5), 64.0);
  EXPECT_DOUBLE_EQ(io::per_um(s.down, s.down.values[1], 10.0), 50.0);
  EXPECT_DOUBLE_EQ(io::per_um(s.sun, s.sun.values[1], 10.0), 200.0);  // W m^-2 um^-1
  // A monochromatic band at 10 um reads the sample itself.
  const auto q = io::band_quadrature(s, {10.0, 0.0}, 0);
  EXPECT_DOUBLE_EQ(q.path_radiance(), 100.0);
  EXPECT_DOUBLE_EQ(q.tau_downwelling(), 0.25 * 50.0);
  // Halfway in wavenumber (900 cm^-1, 11.111 um): the per-cm^-1 value 1 W m^-2 sr^-1 / cm^-1
  // (linear in nu between equal samples) is 900^2 / 1e4 = 81 per um; tau halfway is 0.375.
  const auto q9 = io::band_quadrature(s, {1e4 / 900.0, 0.0}, 0);
  EXPECT_NEAR(q9.path_radiance(), 81.0, 1e-12);
  EXPECT_NEAR(q9.mean_tau(), 0.375, 1e-15);
  // Per-um units are taken as they are.
  const auto w = parse_atmosphere_csv(
      "wavelength_um,transmission,path_radiance_W_m2_sr_um,downwelling_W_m2_sr_um\n"
      "9,0.9,1.5,3\n11,0.7,2.5,5\n",
      "w.csv");
  const auto qw = io::band_quadrature(w, {10.0, 0.0}, 0);
  EXPECT_DOUBLE_EQ(qw.path_radiance(), 2.0);
  EXPECT_DOUBLE_EQ(qw.tau_downwelling(), 0.8 * 4.0);
}

TEST(AtmosphereCsv, FlatSpectrumIsExactOverAGaussianBand) {
  // A flat per-um spectrum over a wavelength axis: every band average is the value itself.
  const auto s = parse_atmosphere_csv(
      "wavelength_um,transmission,path_radiance_W_m2_sr_um,downwelling_W_m2_sr_um\n"
      "7,0.6,2,4\n8.3,0.6,2,4\n9.1,0.6,2,4\n13,0.6,2,4\n",
      "flat.csv");
  const auto q = io::band_quadrature(s, {9.0, 0.1}, 3);
  EXPECT_NEAR(q.path_radiance(), 2.0, 1e-15);
  EXPECT_NEAR(q.tau_downwelling(), 2.4, 1e-15);
  // The plain Planck band radiance through a transparent file equals phys::band_radiance.
  const auto clear = parse_atmosphere_csv(
      "wavelength_um,transmission,path_radiance_W_m2_sr_um,downwelling_W_m2_sr_um\n"
      "7,1,0,0\n13,1,0,0\n",
      "clear.csv");
  for (const double T : {250.0, 300.0, 340.0}) {
    const phys::SpectralBand b{10.3, 0.08};
    EXPECT_NEAR(io::band_quadrature(clear, b, 0).tau_planck(T) / phys::band_radiance(b, T), 1.0,
                1e-13);
  }
}

TEST(AtmosphereCsv, DecreasingRowsAreTheSameSpectrum) {
  const testing::SyntheticAtmosphere atm;
  const auto up = parse_atmosphere_csv(atm.csv(true, false), "up.csv");
  const auto down = parse_atmosphere_csv(atm.csv(true, true), "down.csv");
  const phys::SpectralBand b{9.6, 0.07};
  const auto qu = io::band_quadrature(up, b, 0), qd = io::band_quadrature(down, b, 0);
  EXPECT_DOUBLE_EQ(qu.path_radiance(), qd.path_radiance());
  EXPECT_DOUBLE_EQ(qu.tau_solar(5800), qd.tau_solar(5800));
}

TEST(AtmosphereCsv, BadInputOneLineEach) {
  const std::string head =
      "wavenumber_cm-1,transmission,path_radiance_W_m2_sr_um,downwelling_W_m2_sr_um\n";
  // Non-monotone spectral axis: names the row (line 4) and the column.
  EXPECT_THAT(error_of(head + "800,0.5,1,1\n801,0.5,1,1\n800.5,0.5,1,1\n"),
              HasSubstr("atm.csv:4: column 'wavenumber_cm-1' = 800.5 after 801: the spectral "
                        "axis is not monotone"));
  EXPECT_THAT(error_of(head + "800,0.5,1,1\n800,0.5,1,1\n"), HasSubstr("atm.csv:3:"));
  // Negative transmission.
  EXPECT_THAT(error_of(head + "800,0.5,1,1\n801,-0.01,1,1\n"),
              HasSubstr("atm.csv:3: column 'transmission' = -0.01 is negative"));
  EXPECT_THAT(error_of(head + "800,0.5,1,1\n801,1.2,1,1\n"), HasSubstr("exceeds 1"));
  // Unknown unit suffix.
  EXPECT_THAT(error_of("wavelength_um,transmission,path_radiance_mW_m2_sr_nm,"
                       "downwelling_W_m2_sr_um\n8,1,1,1\n9,1,1,1\n"),
              HasSubstr("column 'path_radiance_mW_m2_sr_nm': unknown unit suffix 'mW_m2_sr_nm' "
                        "(allowed: W_m2_sr_um, uW_cm2_sr_cm-1)"));
  EXPECT_THAT(
      error_of("wavelength_um,transmission,path_radiance_W_m2_sr_um,"
               "downwelling_W_m2_sr_um,solar_irradiance_W_m2_sr_um\n8,1,1,1,1\n9,1,1,1,1\n"),
      HasSubstr("unknown unit suffix 'W_m2_sr_um' (allowed: W_m2_um, uW_cm2_cm-1)"));
  // Unknown column, missing column, negative radiance, a non-number.
  EXPECT_THAT(error_of("wavelength_um,transmission,path_radiance_W_m2_sr_um,"
                       "downwelling_W_m2_sr_um,albedo\n8,1,1,1,1\n9,1,1,1,1\n"),
              HasSubstr("unknown column 'albedo'"));
  EXPECT_THAT(error_of("wavelength_um,transmission,path_radiance_W_m2_sr_um\n8,1,1\n9,1,1\n"),
              HasSubstr("missing column 'downwelling_W_m2_sr_um'"));
  EXPECT_THAT(error_of(head + "800,0.5,1,1\n801,0.5,1,-2\n"),
              HasSubstr("atm.csv:3: column 'downwelling_W_m2_sr_um' = -2 is negative"));
  EXPECT_THAT(error_of(head + "800,0.5,1,1\n801,x,1,1\n"), HasSubstr("atm.csv:3:"));
  EXPECT_THAT(error_of(head + "800,0.5,1,1\n"), HasSubstr("at least 2"));
  // Each message is one line.
  EXPECT_EQ(error_of(head + "800,0.5,1,1\n801,-0.01,1,1\n").find('\n'), std::string::npos);
}

TEST(AtmosphereCsv, CoverageNamesTheBandAndBothRanges) {
  const auto s = parse_atmosphere_csv(
      "wavenumber_cm-1,transmission,path_radiance_W_m2_sr_um,downwelling_W_m2_sr_um\n"
      "1000,1,0,0\n1250,1,0,0\n",
      "short.csv");
  // 8.1 um, FWHM 0.1 um: needs 7.8-8.4 um; the file covers 8-10 um.
  try {
    io::band_quadrature(s, {8.1, 0.1}, 5);
    FAIL() << "no error";
  } catch (const phys::InputError& e) {
    EXPECT_THAT(std::string(e.what()),
                HasSubstr("short.csv: band 5 (8.1 um, FWHM 0.1 um) needs 7.8-8.4 um "
                          "(1190.48-1282.05 cm^-1) (+-3 FWHM); the file covers 8-10 um "
                          "(1000-1250 cm^-1)"));
  }
  EXPECT_NO_THROW(io::band_quadrature(s, {9.0, 0.1}, 0));
}

TEST(AtmosphereBands, LineByLineIntegralsMatchAnIndependentRule) {
  const testing::SyntheticAtmosphere atm;
  const auto s = parse_atmosphere_csv(atm.csv(), "lbl.csv");
  const FileSamples f = samples_of(atm);
  // Per cm^-1 -> per um at nu: x nu^2 / 1e4.
  const auto um = [](double nu, double v) { return v * nu * nu / 1e4; };
  double worst = 0;
  for (const phys::SpectralBand b : {phys::SpectralBand{8.6, 0.1},
                                     {9.6, 0.05},
                                     {10.38, 0.07},
                                     {11.2, 0.1},
                                     {12.0, 0.05},
                                     {8.09, 0.05}}) {
    const auto q = io::band_quadrature(s, b, 0);
    const double path =
        simpson_band(f, b, [&](double nu, double, double p, double, double) { return um(nu, p); });
    const double down = simpson_band(
        f, b, [&](double nu, double t, double, double d, double) { return t * um(nu, d); });
    const double sun = simpson_band(
        f, b, [&](double nu, double t, double, double, double e) { return t * um(nu, e); });
    const double planck = simpson_band(f, b, [&](double nu, double t, double, double, double) {
      return t * phys::planck_radiance(1e4 / nu, 310.0);
    });
    for (const auto& [mine, theirs] : {std::pair{q.path_radiance(), path},
                                       {q.tau_downwelling(), down},
                                       {q.tau_solar(5800), sun},
                                       {q.tau_planck(310.0), planck}}) {
      EXPECT_NEAR(mine / theirs, 1.0, 2e-10) << b.center_um;
      worst = std::max(worst, std::abs(mine / theirs - 1.0));
    }
  }
  std::printf("worst relative difference from the forty-point Simpson rule: %.2e\n", worst);
}

TEST(AtmosphereBands, CoarseFileIsSubdividedWithinTheBand) {
  // A file coarser than the band (8 cm^-1 samples, the band's FWHM 7.8 cm^-1 at 8 um): the
  // Gaussian is resolved by the pieces, not the samples.
  testing::SyntheticAtmosphere atm(3, 60);
  atm.step_cm1 = 8.0;
  const auto s = parse_atmosphere_csv(atm.csv(false), "coarse.csv");
  const FileSamples f = samples_of(atm);
  for (const phys::SpectralBand b : {phys::SpectralBand{8.0, 0.05}, {11.5, 0.1}}) {
    const auto q = io::band_quadrature(s, b, 0);
    const double mine = q.tau_planck(300.0);
    const double theirs = simpson_band(
        f, b,
        [&](double nu, double t, double, double, double) {
          return t * phys::planck_radiance(1e4 / nu, 300.0);
        },
        400);
    EXPECT_NEAR(mine / theirs, 1.0, 1e-10) << b.center_um;
  }
}

TEST(AtmosphereBands, MinimaxTransmissionBalancesTheEmissionError) {
  const testing::SyntheticAtmosphere atm;
  const auto s = parse_atmosphere_csv(atm.csv(), "lbl.csv");
  const auto q = io::band_quadrature(s, {9.6, 0.1}, 0);
  const io::BandAtmosphere a = io::band_atmosphere(q, 260, 340, 5800);
  // The path, downwelling and solar terms are exact by construction.
  EXPECT_NEAR(a.tau * a.down, q.tau_downwelling(), 1e-14 * q.tau_downwelling());
  EXPECT_NEAR(a.tau * a.sun, q.tau_solar(5800), 1e-14 * q.tau_solar(5800));
  EXPECT_DOUBLE_EQ(a.path, q.path_radiance());
  // No constant does better than the minimax one: nudging it either way raises the error.
  const double e0 = io::emission_error_K(q, a.tau, 260, 340);
  EXPECT_NEAR(e0, a.emission_error_K, 1e-12);
  EXPECT_GT(io::emission_error_K(q, a.tau * (1 + 1e-6), 260, 340), e0);
  EXPECT_GT(io::emission_error_K(q, a.tau * (1 - 1e-6), 260, 340), e0);
  // The error itself against the safeguarded band inverse at the same 33 temperatures.
  double direct = 0;
  for (int i = 0; i <= 32; ++i) {
    const double T = 260 + 80.0 * i / 32;
    direct = std::max(
        direct, std::abs(phys::band_brightness_temperature(q.band, q.tau_planck(T) / a.tau) - T));
  }
  EXPECT_NEAR(e0, direct, 1e-9);
  EXPECT_GT(e0, 1e-4);  // the line structure leaves a residual a constant cannot remove
  // And the Planck-weighted value at the mid temperature is no better.
  EXPECT_GE(io::emission_error_K(q, a.tau_planck_mid, 260, 340), e0);
}

}  // namespace
}  // namespace brdf
