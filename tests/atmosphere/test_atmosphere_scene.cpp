// [atmosphere] file in a bake scene (lut/bake/scene.h, lut/bake/atmosphere.h): the per-band
// terms against the test's own Simpson integrals, the sun table worked by hand, the bad
// combinations, and the measurement of what band averaging costs against the full-resolution
// truth (and what the per-band integrals leave: the emission share).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "lut/bake/atmosphere.h"
#include "lut/bake/reference.h"
#include "lut/bake/scene.h"
#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "synthetic_atmosphere.h"
#include "tests/tools/tool_runner.h"

namespace brdf {
namespace {

using ::testing::HasSubstr;

const std::string kMaterials = std::string(BRDF_SOURCE_DIR) + "/examples/materials/";

// 23 bands 7.8-12.2 um, FWHM 0.1 um: several straddle the synthetic atmosphere's strong lines.
const char* kBands23 = "band_first_um = 7.8\nband_last_um = 12.2\nband_count = 23\n";

std::string scene_text(const std::string& atmosphere_table, const std::string& sun = "30",
                       const std::string& bands = kBands23) {
  return "name = \"atm\"\n[sensor]\n" + bands +
         "fwhm_um = 0.1\nsaturation_K = 1000\n[sun]\nzenith_deg = " + sun +
         "\n[view]\nfov_deg = 20\n[terrain]\ntilt_max_deg = 6\n"
         "[temperature]\nobject_K = [260, 340]\ntable_K = [200, 420]\n" +
         atmosphere_table + "[[material]]\nname = \"polished-aluminium\"\nmodel = \"" + kMaterials +
         "polished_aluminium.toml\"\n[[material]]\nname = \"paint\"\nmodel = \"" + kMaterials +
         "lambertian_paint.toml\"\n";
}

std::string scene_error(const testing::Scratch& dir, const std::string& text) {
  try {
    bake::read_scene(dir.write("s.toml", text));
  } catch (const phys::InputError& e) { return e.what(); }
  return "";
}

TEST(AtmosphereScene, FileGivesExactBandTermsRelativeToTheScene) {
  const testing::Scratch dir("atmosphere_scene");
  const testing::SyntheticAtmosphere atm;
  std::filesystem::create_directories(dir.path("atm"));
  dir.write("atm/lbl.csv", atm.csv());
  const bake::Scene s =
      bake::read_scene(dir.write("s.toml", scene_text("[atmosphere]\nfile = \"atm/lbl.csv\"\n")));
  ASSERT_TRUE(s.atmosphere);
  EXPECT_EQ(s.atmosphere_file, dir.path("atm/lbl.csv"));
  const testing::FileSamples f = testing::samples_of(atm);
  const auto um = [](double nu, double v) { return v * nu * nu / 1e4; };
  for (std::size_t b = 0; b < s.bands.size(); b += 3) {
    const phys::SpectralBand band = s.bands[b];
    const double path = testing::simpson_band(
        f, band, [&](double nu, double, double p, double, double) { return um(nu, p); });
    const double down = testing::simpson_band(
        f, band, [&](double nu, double t, double, double d, double) { return t * um(nu, d); });
    const double sun = testing::simpson_band(
        f, band, [&](double nu, double t, double, double, double e) { return t * um(nu, e); });
    EXPECT_NEAR(s.path_radiance[b] / path, 1, 1e-9) << b;
    EXPECT_NEAR(s.transmission[b] * s.downwelling[b] / down, 1, 1e-9) << b;
    EXPECT_NEAR(s.transmission[b] * s.solar_irradiance[b] / sun, 1, 1e-9) << b;
    EXPECT_GT(s.transmission[b], 0.0);
    EXPECT_LE(s.transmission[b], 1.0);
  }
  EXPECT_THAT(bake::describe_atmosphere(s), HasSubstr("path, downwelling and solar terms"));
}

TEST(AtmosphereScene, WithoutSolarColumnTheBlackbodySunUnattenuatedToTheGround) {
  const testing::Scratch dir("atmosphere_scene_bb");
  const testing::SyntheticAtmosphere atm;
  dir.write("lbl.csv", atm.csv(/*with_sun=*/false));
  const bake::Scene s =
      bake::read_scene(dir.write("s.toml", scene_text("[atmosphere]\nfile = \"lbl.csv\"\n")));
  const testing::FileSamples f = testing::samples_of(atm);
  const double omega = phys::sun_solid_angle_sr();
  for (std::size_t b = 0; b < s.bands.size(); b += 5) {
    const double sun =
        testing::simpson_band(f, s.bands[b], [&](double nu, double t, double, double, double) {
          return t * omega * phys::planck_radiance(1e4 / nu, 5800.0);
        });
    EXPECT_NEAR(s.transmission[b] * s.solar_irradiance[b] / sun, 1, 1e-9) << b;
  }
}

TEST(AtmosphereScene, SunTableInterpolatedAtTheMiddleOfTheRange) {
  const testing::Scratch dir("atmosphere_scene_sun");
  const testing::SyntheticAtmosphere atm;
  dir.write("lbl.csv", atm.csv(false));
  // Flat solar irradiance 10 W m^-2 um^-1 at 20 deg and 8 at 40 deg; the scene's sun 25-35 deg:
  // read at 30 deg, 9 (linear in the zenith); at the ends 9.5 and 8.5: spread 0.5 / 9 = 5.56 %.
  dir.write("sun20.csv", "wavelength_um,solar_irradiance_W_m2_um\n7,10\n13,10\n");
  dir.write("sun40.csv", "wavelength_um,solar_irradiance_W_m2_um\n7,8\n13,8\n");
  const std::string table =
      "[atmosphere]\nfile = \"lbl.csv\"\n[[atmosphere.sun]]\nzenith_deg = 20\nfile = "
      "\"sun20.csv\"\n[[atmosphere.sun]]\nzenith_deg = 40\nfile = \"sun40.csv\"\n";
  const bake::Scene s = bake::read_scene(dir.write("s.toml", scene_text(table, "[25, 35]")));
  ASSERT_EQ(s.atmosphere_sun.size(), 2u);
  EXPECT_DOUBLE_EQ(s.atmosphere_sun_zenith_deg, 30.0);
  EXPECT_NEAR(s.atmosphere_solar_spread, 0.5 / 9.0, 1e-12);
  const io::BandQuadrature q = io::band_quadrature(*s.atmosphere, s.bands[4], 4);
  // tau_b E_sun,b = int R tau 9.
  EXPECT_NEAR(s.transmission[4] * s.solar_irradiance[4], 9.0 * q.mean_tau(), 1e-12);
  // The truth of the same scene takes the same sun: its solar term (the radiance's slope in
  // cos(theta_i) f) is int R tau 9.
  const bake::AtmosphereTruth truth(s.atmosphere, s);
  EXPECT_NEAR(truth.radiance(4, 1.0, 1.0, 300) - truth.radiance(4, 0.0, 1.0, 300),
              9.0 * q.mean_tau(), 1e-12);
  // Zeniths that do not cover the scene's range.
  EXPECT_THAT(scene_error(dir, scene_text(table, "[15, 35]")),
              HasSubstr("[[atmosphere.sun]] zeniths 20..40 deg do not cover the scene's sun "
                        "zenith range 15..35 deg"));
  // The file's own solar column and a sun table together.
  dir.write("lbl_sun.csv", atm.csv(true));
  std::string both = table;
  both.replace(both.find("lbl.csv"), 7, "lbl_sun.csv");
  EXPECT_THAT(scene_error(dir, scene_text(both, "[25, 35]")),
              HasSubstr("has a solar_irradiance column: give it there or in [[atmosphere.sun]]"));
}

TEST(AtmosphereScene, BadCombinationsOneLineEach) {
  const testing::Scratch dir("atmosphere_scene_bad");
  const testing::SyntheticAtmosphere atm;
  dir.write("lbl.csv", atm.csv());
  EXPECT_THAT(scene_error(dir, scene_text("[atmosphere]\nfile = \"lbl.csv\"\ntransmission = "
                                          "0.9\n")),
              HasSubstr("'transmission' and a spectral atmosphere file together"));
  EXPECT_THAT(scene_error(dir, scene_text("[atmosphere]\nfile = \"lbl.csv\"\nT_atm_K = 250\n")),
              HasSubstr("'T_atm_K' and a spectral atmosphere file together"));
  EXPECT_THAT(scene_error(dir, scene_text("[atmosphere]\nfile = \"missing.csv\"\n")),
              HasSubstr("missing.csv: cannot open"));
  EXPECT_THAT(scene_error(dir, scene_text("[atmosphere]\n[[atmosphere.path]]\npath_zenith_deg = "
                                          "0\nfile = \"lbl.csv\"\n[[atmosphere.path]]\n"
                                          "path_zenith_deg = 20\nfile = \"lbl.csv\"\n")),
              HasSubstr("2 [[atmosphere.path]] entries"));
  // One path is the single file.
  EXPECT_EQ(scene_error(dir, scene_text("[atmosphere]\n[[atmosphere.path]]\npath_zenith_deg = "
                                        "0\nfile = \"lbl.csv\"\n")),
            "");
  // A band outside the file: names the band and the ranges.
  dir.write("short.csv",
            "wavelength_um,transmission,path_radiance_W_m2_sr_um,downwelling_W_m2_sr_um\n"
            "8,1,0,0\n13,1,0,0\n");
  EXPECT_THAT(scene_error(dir, scene_text("[atmosphere]\nfile = \"short.csv\"\n")),
              HasSubstr("short.csv: band 0 (7.8 um, FWHM 0.1 um) needs 7.5-8.1 um (+-3 FWHM); "
                        "the file covers 8-13 um"));
}

// What the band model gets wrong against the full-resolution truth, per material, with the
// double-precision reference chain (no table): the worst |T_recovered - T| over the bands, the
// glint geometries and 260, 300, 340 K.
double worst_band_model_error_K(const bake::Scene& s, const bake::AtmosphereTruth& truth,
                                std::size_t m) {
  const bake::Reference ref(s);
  double worst = 0;
  const double ts = 20 * phys::kDegToRad;
  for (const double off_deg : {0.0, 1.0}) {
    const double ti = ts + off_deg * phys::kDegToRad;
    const phys::Vec3 wi{std::sin(ti), 0, std::cos(ti)}, ws{-std::sin(ts), 0, std::cos(ts)};
    const phys::ScatterGeometry g = phys::make_scatter_geometry(wi, ws);
    for (std::size_t b = 0; b < s.bands.size(); ++b) {
      const double rho = ref.rho_h(m, b, ts);
      const double ls = ref.solar(m, b, g);
      const double cos_f = g.cos_theta_i * s.materials[m].model->eval(g, s.bands[b].center_um);
      for (const double T : {260.0, 300.0, 340.0}) {
        const double lp = truth.radiance(b, cos_f, rho, T);
        const double t = ref.invert(b, lp, ls, rho, g.cos_theta_i).temperature_K;
        worst = std::max(worst, std::abs(t - T));
      }
    }
  }
  return worst;
}

struct Measured {
  double averaged_K[2] = {0, 0}, per_band_K[2] = {0, 0}, emission_share_K = 0;
};

// The band-averaged scene: plain averages of each spectrum over R as inline per-band values.
bake::Scene band_averaged_scene(const testing::Scratch& dir, const bake::Scene& exact,
                                const std::string& bands) {
  std::string tau, path, down, sun;
  for (std::size_t b = 0; b < exact.bands.size(); ++b) {
    const io::BandQuadrature q = io::band_quadrature(*exact.atmosphere, exact.bands[b], b);
    char buf[4][40];
    std::snprintf(buf[0], 40, "%.17g", q.mean_tau());
    std::snprintf(buf[1], 40, "%.17g", q.path_radiance());
    std::snprintf(buf[2], 40, "%.17g", q.mean_down());
    std::snprintf(buf[3], 40, "%.17g", q.mean_sun(5800));
    const char* sep = b ? ", " : "";
    tau += sep + std::string(buf[0]);
    path += sep + std::string(buf[1]);
    down += sep + std::string(buf[2]);
    sun += sep + std::string(buf[3]);
  }
  return bake::read_scene(dir.write(
      "avg.toml",
      scene_text("[atmosphere]\ntransmission = [" + tau + "]\npath_radiance = [" + path +
                     "]\ndownwelling = [" + down + "]\nsolar_irradiance = [" + sun + "]\n",
                 "30", bands)));
}

// Band-averaged constants and the per-band integrals with the atmosphere-weighted emission,
// each against the full-resolution truth of lut/bake/atmosphere.h, for polished aluminium at
// glint and the paint.
Measured measure(const testing::Scratch& dir, const testing::SyntheticAtmosphere& atm,
                 const std::string& bands) {
  dir.write("lbl.csv", atm.csv());
  const bake::Scene exact = bake::read_scene(
      dir.write("s.toml", scene_text("[atmosphere]\nfile = \"lbl.csv\"\n", "30", bands)));
  const bake::Scene averaged = band_averaged_scene(dir, exact, bands);
  const bake::AtmosphereTruth truth(exact.atmosphere, exact);
  Measured r;
  for (const auto& a : exact.atmosphere_bands)
    r.emission_share_K = std::max(r.emission_share_K, a.emission_error_K);
  const char* names[] = {"polished aluminium at glint", "paint"};
  for (std::size_t m = 0; m < 2; ++m) {
    r.averaged_K[m] = worst_band_model_error_K(averaged, truth, m);
    r.per_band_K[m] = worst_band_model_error_K(exact, truth, m);
    std::printf(
        "%zu bands, %s: band-averaged constants %.4g K, per-band integrals with B~_b %.4g K "
        "(the plain band Planck would leave %.4g K)\n",
        exact.bands.size(), names[m], r.averaged_K[m], r.per_band_K[m], r.emission_share_K);
  }
  return r;
}

// Against the truth's own quadrature the band model is exact up to double rounding (and the
// inverse's 1e-10 K tolerance): every term, the emission included, is the same integral.
constexpr double kSameQuadratureK = 1e-7;

TEST(AtmosphereScene, BandAveragesMissTheTruthAndPerBandIntegralsAreExact) {
  const testing::Scratch dir("atmosphere_scene_measure");
  const Measured r = measure(dir, testing::SyntheticAtmosphere(), kBands23);
  for (std::size_t m = 0; m < 2; ++m) {
    EXPECT_GE(r.averaged_K[m], 0.1) << m;
    EXPECT_LE(r.per_band_K[m], kSameQuadratureK) << m;
  }
  // What the weighted table removes: the plain band Planck's share exceeds the budget here.
  EXPECT_GT(r.emission_share_K, 0.01);
}

// The same on the band set (103 bands 7.6-12.3 um, FWHM 0.1 um).
TEST(AtmosphereScene, BandAveragesOn103Bands) {
  const testing::Scratch dir("atmosphere_scene_103");
  testing::SyntheticAtmosphere atm;
  atm.nu_hi_cm1 = 1400.0;  // the 7.6 um band needs 7.3 um
  const Measured r =
      measure(dir, atm, "band_first_um = 7.6\nband_last_um = 12.3\nband_count = 103\n");
  for (std::size_t m = 0; m < 2; ++m) {
    EXPECT_GE(r.averaged_K[m], 0.1) << m;
    EXPECT_LE(r.per_band_K[m], kSameQuadratureK) << m;
  }
}

// The at-sensor band radiance computed here, independently of lut/io and lut/bake: composite
// Simpson at ten points per file interval (testing::simpson_band), in wavenumber, of
//   R [tau (E_sun cos(theta_i) f + eps L_B(T) + rho_H L_down) + L_path],
// with f and rho_H at the band centre (the band model's decision) and the file's columns
// interpolated linearly in wavenumber.
struct IndependentTruth {
  const testing::FileSamples& f;
  phys::SpectralBand band;
  double path = 0, tau_down = 0, tau_sun = 0;
  IndependentTruth(const testing::FileSamples& samples, const phys::SpectralBand& b)
      : f(samples), band(b) {
    const auto um = [](double nu, double v) { return v * nu * nu / 1e4; };
    path = testing::simpson_band(
        f, b, [&](double nu, double, double p, double, double) { return um(nu, p); }, 10);
    tau_down = testing::simpson_band(
        f, b, [&](double nu, double t, double, double d, double) { return t * um(nu, d); }, 10);
    tau_sun = testing::simpson_band(
        f, b, [&](double nu, double t, double, double, double e) { return t * um(nu, e); }, 10);
  }
  double tau_planck(double T) const {
    return testing::simpson_band(
        f, band,
        [&](double nu, double t, double, double, double) {
          return t * phys::planck_radiance(1e4 / nu, T);
        },
        10);
  }
};

// The test: a line-by-line atmosphere (900 narrow lines, 16 strong ones on band flanks),
// its band integrals computed here at ten times the file's resolution; polished aluminium (a
// low-emissivity glossy metal) at glint and a paint, every band, 260-340 K in 5 K steps.
// Band-averaged constants miss by >= 0.1 K; the per-band integrals with the atmosphere-weighted
// emission are within 0.01 K (the budget) at every temperature.
TEST(AtmosphereScene, WeightedPlanckIsExactAtEveryTemperatureAgainstAnIndependentIntegral) {
  const testing::Scratch dir("atmosphere_scene_independent");
  const testing::SyntheticAtmosphere atm;
  dir.write("lbl.csv", atm.csv());
  const bake::Scene exact =
      bake::read_scene(dir.write("s.toml", scene_text("[atmosphere]\nfile = \"lbl.csv\"\n")));
  const bake::Scene averaged = band_averaged_scene(dir, exact, kBands23);
  const bake::Reference model(exact), avg(averaged);
  const testing::FileSamples f = testing::samples_of(atm);
  const double ts = 20 * phys::kDegToRad;
  const phys::Vec3 wi{std::sin(ts), 0, std::cos(ts)}, ws{-std::sin(ts), 0, std::cos(ts)};
  const phys::ScatterGeometry g = phys::make_scatter_geometry(wi, ws);  // glint
  double worst_model[2] = {0, 0}, worst_avg[2] = {0, 0};
  for (std::size_t b = 0; b < exact.bands.size(); ++b) {
    const IndependentTruth truth(f, exact.bands[b]);
    for (std::size_t m = 0; m < 2; ++m) {
      const double rho = model.rho_h(m, b, ts);
      const double cos_f =
          g.cos_theta_i * exact.materials[m].model->eval(g, exact.bands[b].center_um);
      for (double T = 260; T <= 340; T += 5) {
        const double lp = truth.tau_sun * cos_f + (1 - rho) * truth.tau_planck(T) +
                          rho * truth.tau_down + truth.path;
        const double t_model =
            model.invert(b, lp, model.solar(m, b, g), rho, g.cos_theta_i).temperature_K;
        const double t_avg =
            avg.invert(b, lp, avg.solar(m, b, g), rho, g.cos_theta_i).temperature_K;
        worst_model[m] = std::max(worst_model[m], std::abs(t_model - T));
        worst_avg[m] = std::max(worst_avg[m], std::isfinite(t_avg) ? std::abs(t_avg - T) : 1e9);
      }
    }
  }
  std::printf(
      "independent truth (Simpson, 10 points per file interval): aluminium at glint band-averaged "
      "%.4g K, weighted %.3g K; paint band-averaged %.4g K, weighted %.3g K\n",
      worst_avg[0], worst_model[0], worst_avg[1], worst_model[1]);
  for (std::size_t m = 0; m < 2; ++m) {
    EXPECT_GE(worst_avg[m], 0.1) << m;
    EXPECT_LE(worst_model[m], 0.01) << m;
  }
}

}  // namespace
}  // namespace brdf
