// Validation can fail: host::validate (host/validate.h) and `brdf validate` fed a table that is
// wrong in a known way, and the failure and the reported error checked against a closed form
// computed here.
//
// Scene: tests/host/validation_scene.h (2 bands, Lambertian paint rho_d = 0.08 and grey
// rho_d = 0.40, a rough Cook-Torrance metal; tau = 0.9, L_path = 0.5 W m^-2 sr^-1 um^-1, 250 K
// downwelling shell). Flight: host/synthetic.h, 36 lines x 32 samples, rendered with the
// reference chain. Wrong tables:
//   1. a perturbed coefficient: the table's bytes edited (ATMOS section, band 0's path radiance
//      + 0.05 W m^-2 sr^-1 um^-1, the section's CRC recomputed by the writer);
//   2. a swapped material: a table baked from the scene with paint and grey in each other's
//      place, validated against the true scene;
//   3. another atmosphere: a table baked with tau = 1, L_path = 0, validated with --scene of the
//      true one (tau 0.9, L_path 0.5).
// Expected error (independent of lut/ and host/): eqs 2-3 inverted in closed form with
// monochromatic Planck at the band centre (c1 = 2 h c^2, c2 = h c / k, SI 2019),
//   L_p = tau (E cos(theta_i) rho/pi + (1 - rho) B(T) + rho B(T_atm)) + L_path
//   B(T') = ((L_p - L_path')/tau' - E cos(theta_i) rho'/pi - rho' B(T_atm)) / (1 - rho')
// (primes: what the table holds), E = Omega_sun B(5800 K), Omega_sun the exact cone; the
// predicted error T' - T for every Lambertian pixel, and for case 1 also the first-order
// sensitivity dT = -dL_path / (tau eps dB/dT). Tolerance: 0.5 % of the predicted error + 0.005 K
// (the table's own error, measured 0.0014 K, within its 0.01 K budget; band-integrated against
// the monochromatic Planck of this closed form: < 1e-3 relative over a 0.1 um band). Measured:
// reported - predicted within 2.3e-4 K (perturbed, another atmosphere) and 6.1e-4 K (swapped,
// errors up to 21.5 K).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "host/replay.h"
#include "host/synthetic.h"
#include "host/validate.h"
#include "lut/format/lut_file.h"
#include "tests/host/host_test_util.h"
#include "tests/host/validation_scene.h"

namespace brdf::host {
namespace {

using testing::validation_scene;

// ---- closed forms (SI 2019 exact h, c, k) ----
constexpr double kH = 6.62607015e-34, kC = 299792458.0, kK = 1.380649e-23;
constexpr double kC1 = 2 * kH * kC * kC * 1e24;  // W um^4 m^-2 sr^-1 (per um of wavelength)
constexpr double kC2 = kH * kC / kK * 1e6;       // um K
constexpr double kPiHere = 3.14159265358979323846;

double planck(double wl_um, double T) {
  return kC1 / (std::pow(wl_um, 5) * std::expm1(kC2 / (wl_um * T)));
}
double planck_dT(double wl_um, double T) {
  const double x = kC2 / (wl_um * T);
  return planck(wl_um, T) * x / T * std::exp(x) / std::expm1(x);
}
double inverse_planck(double wl_um, double L) {
  return kC2 / (wl_um * std::log1p(kC1 / (std::pow(wl_um, 5) * L)));
}
double sun_irradiance(double wl_um) {
  const double r = 6.957e8 / 1.495978707e11;
  return 2 * kPiHere * (1 - std::sqrt(1 - r * r)) * planck(wl_um, 5800.0);
}

struct Atmosphere {
  double tau, path;
};

// T from an at-sensor radiance for a Lambertian surface of reflectance rho (eqs 2-3 inverted).
double lambertian_temperature(double wl, double lp, double cos_i, double rho, Atmosphere a) {
  const double surf = (lp - a.path) / a.tau;
  const double b =
      (surf - sun_irradiance(wl) * cos_i * rho / kPiHere - rho * planck(wl, 250.0)) / (1.0 - rho);
  return inverse_planck(wl, b);
}

constexpr double kBands[2] = {8.6, 11.2};
constexpr Atmosphere kTrue{0.9, 0.5};

double rho_of(const std::string& material) {
  return material == "paint" ? testing::kSceneRhoPaint : testing::kSceneRhoGrey;
}

// ---- the flight, the wrong tables ----
struct Flight {
  SyntheticFlightConfig config;
  SyntheticFlight files;
  std::unique_ptr<bake::Reference> ref;
  std::unique_ptr<ReferenceRho> rho;
};

const Flight& flight() {
  static const Flight f = [] {
    const testing::ValidationScene& vs = validation_scene();
    Flight fl;
    fl.config.lines = 36;  // 16 lines of them are the metal strips
    fl.config.samples = 32;
    fl.config.polished = 2;  // the metal in the glint strips
    fl.config.rough = 1;     // grey roofs
    fl.config.paint = 0;
    fl.ref = std::make_unique<bake::Reference>(vs.scene);
    fl.rho = std::make_unique<ReferenceRho>(*fl.ref, vs.bake.table.theta_s_lo,
                                            vs.bake.table.theta_s_hi, std::vector<bool>{}, 1e-8, 2);
    fl.files =
        write_synthetic_flight(vs.dir + "/flight", "f", fl.config, *fl.ref,
                               vs.bake.table.theta_s_lo, vs.bake.table.theta_s_hi, 2, fl.rho.get());
    return fl;
  }();
  return f;
}

// The true table with band 0's path radiance raised by `dl` in the file's bytes: the ATMOS
// section's words are rows, cols, cols fraction-bit counts n_c, then rows x cols raw values
// (raw * 2^-n_c); the other sections are copied as they are and the writer recomputes the CRCs.
std::string table_with_path_offset(double dl) {
  const testing::ValidationScene& vs = validation_scene();
  const lut::LutFile in = lut::LutFile::read(vs.lut_path);
  lut::FileWriter w;
  for (const lut::SectionInfo& s : in.sections()) {
    const auto b = in.bytes(s.tag);
    if (s.tag != "ATMOS") {
      w.add(s.tag, s.type, std::vector<std::uint8_t>(b.begin(), b.end()));
      continue;
    }
    std::vector<std::int32_t> words = in.array<std::int32_t>("ATMOS");
    const auto cols = static_cast<std::size_t>(words[1]);
    constexpr std::size_t kPathColumn = 1;  // tau, L_path, L_down, E_sun, L_sat
    const int n_c = words[2 + kPathColumn];
    std::int32_t& raw = words[2 + cols + kPathColumn];  // row 0 = band 0
    raw += static_cast<std::int32_t>(std::llround(std::ldexp(dl, n_c)));
    w.add_array<std::int32_t>("ATMOS", words);
  }
  const std::string out = vs.dir + "/perturbed.lut";
  w.write(out);
  return out;
}

std::string table_of_scene(const std::string& name, const std::string& materials,
                           const std::string& atmosphere) {
  const testing::ValidationScene& vs = validation_scene();
  const std::string scene = vs.dir + "/" + name + ".toml";
  testing::write_text_file(scene, testing::validation_scene_text(materials, atmosphere));
  const std::string lut = vs.dir + "/" + name + ".lut";
  testing::bake_scene_file(scene, lut);
  return lut;
}

ValidationResult validate_table(const std::string& lut, const std::string& out_name) {
  const Flight& f = flight();
  ReplayInputs in;
  in.cube = f.files.cube;
  in.nav = f.files.nav;
  in.materials = f.files.materials;
  in.lut = lut;
  in.sensor.fov_deg = f.config.fov_deg;
  ReplayOptions o;
  o.out_dir = validation_scene().dir + "/" + out_name;
  o.prefix = "v";
  o.pictures = false;
  o.progress = false;
  o.threads = 2;
  ValidationOptions v;
  v.scene = validation_scene().scene_path;
  v.rho = f.rho.get();
  v.error_map = false;
  v.worst_pixels = f.config.lines * f.config.samples;  // every pixel's worst band
  ReplayStats st;
  return validate(in, o, v, &st);
}

// Every Lambertian pixel's reported error against the closed form; returns how many. A worst
// pixel names the table's material at its index: with paint and grey swapped, the surface is
// the other one.
int expect_closed_form(const ValidationResult& r, Atmosphere table_atm, bool swapped) {
  int checked = 0;
  double worst_deviation = 0, largest = 0;
  for (const WorstPixel& w : r.worst) {
    if (w.material != "paint" && w.material != "grey") continue;
    const double wl = kBands[w.band];
    const double cos_i = std::cos(w.theta_i_deg * kPiHere / 180.0);
    const double rho_table = rho_of(w.material);
    const double rho = swapped ? rho_of(w.material == "paint" ? "grey" : "paint") : rho_table;
    const double t_ref = lambertian_temperature(wl, w.radiance, cos_i, rho, kTrue);
    const double t_kernel = lambertian_temperature(wl, w.radiance, cos_i, rho_table, table_atm);
    const double predicted = t_kernel - t_ref;
    EXPECT_NEAR(w.error_K, predicted, 0.005 * std::abs(predicted) + 0.005)
        << w.material << " line " << w.line << " sample " << w.sample << " band " << w.band;
    // The closed form's own temperature is the reference's (band vs monochromatic Planck).
    EXPECT_NEAR(w.T_reference_K, t_ref, 0.05) << w.material << " band " << w.band;
    worst_deviation = std::max(worst_deviation, std::abs(w.error_K - predicted));
    largest = std::max(largest, std::abs(predicted));
    ++checked;
  }
  std::printf(
      "[ measured ] worst %.3g K (budget %.3g K, %s); %d Lambertian pixels: predicted up to "
      "%.3g K, reported - predicted within %.2g K\n",
      r.worst_bt_K, r.budget_bt_K, r.passed ? "pass" : "FAIL", checked, largest, worst_deviation);
  return checked;
}

TEST(ValidationFails, TheTrueTablePassesWithinItsBudget) {
  const ValidationResult r = validate_table(validation_scene().lut_path, "true");
  EXPECT_TRUE(r.passed);
  EXPECT_GT(r.compared, 2000u);
  EXPECT_LE(r.worst_bt_K, 0.01);
  EXPECT_EQ(r.refused + r.spurious, 0u);
  // Paint and grey cover most of the swath; the closed form holds to the budget there.
  EXPECT_GT(expect_closed_form(r, kTrue, false), 300);
}

// Case 1: dT = -dL / (tau eps dB/dT) in band 0 (about -0.4 K for paint at 300 K), band 1 intact.
TEST(ValidationFails, APerturbedCoefficientInTheTablesBytesFailsWithItsSensitivity) {
  constexpr double kDl = 0.05;
  const ValidationResult r = validate_table(table_with_path_offset(kDl), "perturbed");
  EXPECT_FALSE(r.passed);
  EXPECT_GT(r.worst_bt_K, 0.2);
  EXPECT_LE(std::abs(r.bands[1].worst_K), 0.01) << "band 1 was not perturbed";
  int linear = 0;
  for (const WorstPixel& w : r.worst) {
    if (w.material != "paint" && w.material != "grey") continue;
    ASSERT_EQ(w.band, 0u);
    const double eps = 1.0 - rho_of(w.material);
    const double first_order = -kDl / (kTrue.tau * eps * planck_dT(kBands[0], w.T_reference_K));
    EXPECT_NEAR(w.error_K, first_order, 0.03 * std::abs(first_order) + 0.01) << w.material;
    ++linear;
  }
  EXPECT_GT(linear, 300);
  EXPECT_GT(expect_closed_form(r, {kTrue.tau, kTrue.path + kDl}, false), 300);
  // Only band 0 is perturbed, so only band 0's predictions apply; band 1 is within budget.
}

TEST(ValidationFails, ASwappedMaterialFailsByTheEmissivityDifference) {
  using testing::material_block;
  const std::string lut = table_of_scene(
      "swapped", material_block("grey") + material_block("paint") + material_block("rough-metal"),
      testing::true_atmosphere_block());
  const ValidationResult r = validate_table(lut, "swapped");
  EXPECT_FALSE(r.passed);
  EXPECT_GT(r.worst_bt_K, 5.0);
  EXPECT_GT(expect_closed_form(r, kTrue, true), 300);
}

TEST(ValidationFails, ATableForAnotherAtmosphereFailsUnderTheTrueScene) {
  using testing::material_block;
  const std::string lut = table_of_scene(
      "other_atmosphere",
      material_block("paint") + material_block("grey") + material_block("rough-metal"),
      "[atmosphere]\nT_atm_K = 250\ntransmission = 1.0\npath_radiance = 0.0\n");
  const ValidationResult r = validate_table(lut, "other_atmosphere");
  EXPECT_FALSE(r.passed);
  EXPECT_GT(r.worst_bt_K, 1.0);
  EXPECT_GT(expect_closed_form(r, {1.0, 0.0}, false), 300);

  // The command: exit status 1, FAIL and the same worst error on stdout.
  const Flight& f = flight();
  int status = -1;
  const std::string out = testing::run(
      std::string(BRDF_TOOL_PATH) + " validate --cube " + f.files.cube + " --nav " + f.files.nav +
          " --materials " + f.files.materials + " --lut " + lut + " --scene " +
          validation_scene().scene_path + " --fov " + std::to_string(f.config.fov_deg) + " --out " +
          validation_scene().dir + "/cli --no-pictures 2>&1",
      &status);
  EXPECT_EQ(status, 1) << out;
  EXPECT_NE(out.find("FAIL: the table's declared budget is exceeded"), std::string::npos) << out;
  char worst[64];
  std::snprintf(worst, sizeof worst, "temperature error: worst %.3g K", r.worst_bt_K);
  EXPECT_NE(out.find(worst), std::string::npos) << worst << "\n" << out;
}

}  // namespace
}  // namespace brdf::host
