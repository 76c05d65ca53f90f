// `brdf atmosphere import` (lut/io/atmosphere_import.h): MODTRAN tape7 and libRadtran uvspec
// outputs written here in their documented layouts (not copied from any run), with values
// worked by hand in the comments.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "lut/io/atmosphere_bands.h"
#include "lut/io/atmosphere_csv.h"
#include "lut/io/atmosphere_import.h"
#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/radiometry.h"
#include "tests/tools/tool_runner.h"

namespace brdf {
namespace {

using ::testing::HasSubstr;

// A radiance-mode tape7: the tape5 echo, the spectral header row, rows, the -9999. terminator.
// Columns: FREQ TOT_TRANS PTH_THRML THRML_SCT SURF_EMIS SOL_SCAT SING_SCAT GRND_RFLT DRCT_RFLT
// TOTAL_RAD REF_SOL SOL@OBS DEPTH DIR_EM TOA_SUN BBODY_T[K].
const char* kViewTape7 =
    "TS  7    2    2   -1    0    0    0    0    0    0    0    1    0   0.000   0.00\n"
    "    2    0    0    0    0    0     0.000     0.000     0.000     0.000     0.000\n"
    "   3.000     0.000   180.000     0.000     0.000     0.000    0          0.000\n"
    "    FREQ  TOT_TRANS  PTH_THRML  THRML_SCT  SURF_EMIS   SOL_SCAT  SING_SCAT  GRND_RFLT  "
    "DRCT_RFLT  TOTAL_RAD  REF_SOL  SOL@OBS   DEPTH DIR_EM    TOA_SUN BBODY_T[K]\n"
    "   800.0   0.850000  4.000E-07  1.000E-09  3.000E-06  2.000E-09  1.000E-09  0.000E+00  "
    "0.000E+00  3.402E-06 0.00E+00 0.00E+00   0.163  0.900  1.000E-06   290.00\n"
    "  1000.0   0.500000  6.000E-07  1.000E-09  2.000E-06  0.000E+00  0.000E+00  0.000E+00  "
    "0.000E+00  2.600E-06 0.00E+00 0.00E+00   0.693  0.900  1.000E-06   290.00\n"
    "  1250.0   0.900000  1.000E-07  0.000E+00  3.000E-06  1.000E-08  1.000E-08  0.000E+00  "
    "0.000E+00  3.110E-06 0.00E+00 0.00E+00   0.105  0.900  1.000E-06   290.00\n"
    " -9999.\n";

const char* kSkyTape7 =
    "    FREQ  TOT_TRANS  PTH_THRML  THRML_SCT  SURF_EMIS   SOL_SCAT  SING_SCAT  GRND_RFLT  "
    "DRCT_RFLT  TOTAL_RAD  REF_SOL  SOL@OBS   DEPTH DIR_EM    TOA_SUN BBODY_T[K]\n"
    "   800.0   0.300000  5.000E-07  0.000E+00  0.000E+00  0.000E+00  0.000E+00  0.000E+00  "
    "0.000E+00  5.000E-07 0.00E+00 0.00E+00   1.204  0.000  1.000E-06     0.00\n"
    "  1000.0   0.200000  9.000E-07  0.000E+00  0.000E+00  0.000E+00  0.000E+00  0.000E+00  "
    "0.000E+00  9.000E-07 0.00E+00 0.00E+00   1.609  0.000  1.000E-06     0.00\n"
    "  1250.0   0.400000  2.000E-07  0.000E+00  0.000E+00  1.000E-08  0.000E+00  0.000E+00  "
    "0.000E+00  2.100E-07 0.00E+00 0.00E+00   0.916  0.000  1.000E-06     0.00\n"
    " -9999.\n";

// Transmitted solar irradiance (IEMSCT = 3): FREQ TRANS SOL TR SOLAR, W cm^-2 / cm^-1.
const char* kSunTape7 =
    "    FREQ   TRANS     SOL TR  SOLAR\n"
    "   800.0  0.7000  5.000E-07  7.143E-07\n"
    "  1000.0  0.6000  6.000E-07  1.000E-06\n"
    "  1250.0  0.8000  8.000E-07  1.000E-06\n"
    " -9999.\n";

TEST(AtmosphereImport, Tape7ColumnsAndUnitsHandWorked) {
  const io::AtmosphereSpectrum s =
      io::import_tape7(kViewTape7, "view.tp7", kSkyTape7, "sky.tp7", kSunTape7, "sun.tp7");
  ASSERT_EQ(s.size(), 3u);
  EXPECT_EQ(s.axis, io::SpectralAxis::wavenumber_cm1);
  EXPECT_DOUBLE_EQ(s.tau[0], 0.85);
  // Path at 800 cm^-1: PTH_THRML + SOL_SCAT = 4.00e-7 + 2.0e-9 = 4.02e-7 W cm^-2 sr^-1 / cm^-1
  // = 0.402 uW cm^-2 sr^-1 / cm^-1 (the CSV's unit) = 4.02e-3 W m^-2 sr^-1 / cm^-1, and at
  // 12.5 um (1e4 / 12.5^2 = 64 cm^-1 per um) 0.25728 W m^-2 sr^-1 um^-1.
  const io::BandQuadrature q800 = io::band_quadrature(s, {12.5, 0.0}, 0);
  EXPECT_NEAR(q800.path_radiance(), 0.25728, 1e-15);
  // Downwelling at 1000 cm^-1 (10 um, 100 cm^-1 per um): the sky's 9.0e-7 -> 0.9 W m^-2 sr^-1
  // um^-1; times tau 0.5 in the downwelling term.
  const io::BandQuadrature q1000 = io::band_quadrature(s, {10.0, 0.0}, 0);
  EXPECT_NEAR(q1000.mean_down(), 0.9, 1e-15);
  EXPECT_NEAR(q1000.tau_downwelling(), 0.45, 1e-15);
  // Solar at 1250 cm^-1 (8 um, 156.25 cm^-1 per um): SOL TR 8.0e-7 W cm^-2 / cm^-1 = 8e-3 W m^-2
  // / cm^-1 -> 1.25 W m^-2 um^-1.
  const io::BandQuadrature q1250 = io::band_quadrature(s, {8.0, 0.0}, 0);
  EXPECT_NEAR(q1250.mean_sun(5800), 1.25, 1e-14);
  // The CSV written keeps the grid and the uW unit: 0.402 appears as written.
  const std::string csv = io::format_atmosphere_csv(s, "test");
  EXPECT_THAT(csv, HasSubstr("wavenumber_cm-1,transmission,path_radiance_uW_cm2_sr_cm-1,"
                             "downwelling_uW_cm2_sr_cm-1,solar_irradiance_uW_cm2_cm-1\n"));
  const io::AtmosphereSpectrum back = io::parse_atmosphere_csv(csv, "back.csv");
  ASSERT_EQ(back.size(), 3u);
  for (std::size_t i = 0; i < 3; ++i) {
    EXPECT_DOUBLE_EQ(back.path.values[i], s.path.values[i]);
    EXPECT_DOUBLE_EQ(back.down.values[i], s.down.values[i]);
    EXPECT_DOUBLE_EQ(back.sun.values[i], s.sun.values[i]);
  }
  EXPECT_NEAR(back.path.values[0] / back.path.unit_scale, 0.402, 1e-15);
}

std::string tape7_error(const std::string& view, const std::string& sky) {
  try {
    io::import_tape7(view, "view.tp7", sky, "sky.tp7");
  } catch (const phys::InputError& e) { return e.what(); }
  return "";
}

TEST(AtmosphereImport, Tape7BadInput) {
  // Transmittance mode (IEMSCT = 0) has no radiances.
  EXPECT_THAT(tape7_error("    FREQ COMBIN    H2O   UMIX\n    CM-1  TRANS  TRANS  TRANS\n"
                          "800 0.9 0.9 0.9\n",
                          kSkyTape7),
              HasSubstr("view.tp7:1: not a radiance-mode tape7"));
  // Several lines of sight.
  EXPECT_THAT(tape7_error("    FREQ LOS  TOT_TRANS  PTH_THRML\n", kSkyTape7),
              HasSubstr("several lines of sight"));
  // A different grid in the sky run (its second row).
  std::string sky = kSkyTape7;
  sky.replace(sky.find("  1000.0"), 8, "  1001.0");
  EXPECT_THAT(tape7_error(kViewTape7, sky),
              HasSubstr("sky.tp7:3: spectral value 1001 differs from 1000 in view.tp7"));
  // A row with a field missing.
  std::string view = kViewTape7;
  view.replace(view.find("   0.500000"), 11, "");
  EXPECT_THAT(tape7_error(view, kSkyTape7), HasSubstr("view.tp7:6: 15 fields, the header has 16"));
  // A transmission above 1.
  view = kViewTape7;
  view.replace(view.find("0.850000"), 8, "1.850000");
  EXPECT_THAT(tape7_error(view, kSkyTape7), HasSubstr("view.tp7:5: transmission 1.85"));
}

// uvspec with `output_user lambda edir edn uu`, lambda in nm, here W m^-2 nm^-1 (sr^-1).
// Worked at 10000 nm and 11000 nm: tau 0.8 / 0.6, L_path 2.0 / 3.0 W m^-2 sr^-1 um^-1,
// surfaces 320 K and 280 K; downwelling 5 / 6 W m^-2 sr^-1 um^-1 (edn = pi x that);
// solar normal to the beam 10 / 8 W m^-2 um^-1 at sza 60 deg (edir = cos 60 x that).
std::string uvspec_row(double lambda_nm, double edir, double edn, double uu) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "  %.6f  %.10e  %.10e  %.10e\n", lambda_nm, edir, edn, uu);
  return buf;
}

struct UvspecCase {
  double lambda_um[2] = {10.0, 11.0}, tau[2] = {0.8, 0.6}, path[2] = {2.0, 3.0};
  double down[2] = {5.0, 6.0}, sun[2] = {10.0, 8.0};
  io::UvspecRuns runs() const {
    io::UvspecRuns u;
    u.hot_K = 320;
    u.cold_K = 280;
    u.sza_deg = 60;
    u.unit = "W_m2_nm";
    for (int i = 0; i < 2; ++i) {
      const double nm = lambda_um[i] * 1e3;
      const double uu_hot = tau[i] * phys::planck_radiance(lambda_um[i], 320) + path[i];
      const double uu_cold = tau[i] * phys::planck_radiance(lambda_um[i], 280) + path[i];
      // per um -> per nm: / 1000
      u.hot_text += uvspec_row(nm, 0, 0, uu_hot / 1e3);
      u.cold_text += uvspec_row(nm, 0, 0, uu_cold / 1e3);
      u.ground_text += uvspec_row(nm, 0, phys::kPi * down[i] / 1e3, 0);
      u.sun_text += uvspec_row(nm, 0.5 * sun[i] / 1e3, 0, 0);
    }
    u.hot_source = "hot.out";
    u.cold_source = "cold.out";
    u.ground_source = "ground.out";
    u.sun_source = "sun.out";
    return u;
  }
};

TEST(AtmosphereImport, UvspecRecipeHandWorked) {
  const UvspecCase c;
  const io::AtmosphereSpectrum s = io::import_uvspec(c.runs());
  ASSERT_EQ(s.size(), 2u);
  EXPECT_EQ(s.axis, io::SpectralAxis::wavelength_um);
  for (int i = 0; i < 2; ++i) {
    EXPECT_DOUBLE_EQ(s.x[i], c.lambda_um[i]);
    EXPECT_NEAR(s.tau[i], c.tau[i], 1e-9);
    EXPECT_NEAR(s.path.values[i], c.path[i], 1e-8);
    EXPECT_NEAR(s.down.values[i], c.down[i], 1e-9);
    EXPECT_NEAR(s.sun.values[i], c.sun[i], 1e-9);
  }
  // The same numbers read as mW m^-2 nm^-1 (= W m^-2 um^-1): 1000 times smaller.
  io::UvspecRuns m = c.runs();
  m.unit = "mW_m2_nm";
  EXPECT_NEAR(io::import_uvspec(m).down.values[0], 5e-3, 1e-12);
  m.unit = "W_m2_um";
  EXPECT_THROW(io::import_uvspec(m), phys::InputError);
  // Hot and cold swapped: a transmission below 0.
  io::UvspecRuns sw = c.runs();
  std::swap(sw.hot_text, sw.cold_text);
  try {
    io::import_uvspec(sw);
    FAIL();
  } catch (const phys::InputError& e) {
    EXPECT_THAT(std::string(e.what()), HasSubstr("hot.out:1: transmission -0.8"));
  }
}

TEST(AtmosphereImport, CommandLineWritesTheCsvAndRefusesBadInputWithStatus2) {
  const testing::Scratch dir("atmosphere_import");
  dir.write("view.tp7", kViewTape7);
  dir.write("sky.tp7", kSkyTape7);
  dir.write("sun.tp7", kSunTape7);
  const auto r = dir.run(
      "atmosphere import --tape7 view.tp7 --sky-tape7 sky.tp7 --sun-tape7 sun.tp7 --out atm.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("wrote atm.csv: 3 spectral samples"));
  const io::AtmosphereSpectrum s = io::read_atmosphere_csv(dir.path("atm.csv"));
  EXPECT_EQ(s.size(), 3u);
  EXPECT_TRUE(s.sun.present());
  std::string bad = kViewTape7;
  bad.replace(bad.find("0.850000"), 8, "-0.85000");
  dir.write("bad.tp7", bad);
  const auto e = dir.run("atmosphere import --tape7 bad.tp7 --sky-tape7 sky.tp7 --out x.csv");
  EXPECT_EQ(e.status, 2);
  EXPECT_THAT(e.err, HasSubstr("bad.tp7:5: transmission -0.85 is outside [0, 1]"));
  EXPECT_EQ(std::count(e.err.begin(), e.err.end(), '\n'), 1) << e.err;
  const auto h = dir.run("atmosphere --help");
  EXPECT_EQ(h.status, 0);
  EXPECT_THAT(h.out, HasSubstr("output_user lambda edir edn uu"));
  EXPECT_THAT(h.out, HasSubstr("uW_cm2_sr_cm-1"));
}

}  // namespace
}  // namespace brdf
