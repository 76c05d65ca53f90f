// `brdf synth` and `brdf fit` on the command line: the synth | fit round trip for each model
// family, spectral laws, bad rows, MERL input, plots, and the fitted TOML's [fit] table.
#include <gtest/gtest.h>

#include <cmath>
#include <sys/wait.h>

#include "lut/fit/merl.h"
#include "lut/io/model_toml.h"
#include "lut/physics/geometry.h"
#include "tests/tools/tool_runner.h"

namespace brdf::testing {
namespace {

// `brdf A | brdf B` in the scratch directory.
ToolResult pipe(const Scratch& s, const std::string& a, const std::string& b) {
  const std::string tool = "'" + std::string(BRDF_TOOL_PATH) + "'";
  const std::string cmd = "cd '" + s.path("") + "' && " + tool + " " + a + " 2>/dev/null | " +
                          tool + " " + b + " > '" + s.path(".stdout") + "' 2> '" +
                          s.path(".stderr") + "'";
  const int raw = std::system(cmd.c_str());
  ToolResult r;
  r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
  r.out = s.read(".stdout");
  r.err = s.read(".stderr");
  return r;
}

bool is_png(const std::string& bytes) {
  return bytes.size() > 1000 && bytes.compare(0, 8, "\x89PNG\r\n\x1a\n") == 0;
}

struct FamilyCase {
  std::string truth, spec;
  std::vector<std::pair<std::string, double>> params;
};

// synth (Table 4.1 noise) | fit for one model; reference: the parameters the scan was made from,
// within 3 reported sigmas plus the log metric's known -u^2/2 bias (0.5%).
void synth_pipe_fit(const FamilyCase& c, bool check_eval) {
  // One scratch folder per test: ctest runs the family cases in parallel.
  Scratch s(std::string("fit_family_") +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
  s.write("truth.toml", c.truth);
  s.write("spec.toml", c.spec);
  const ToolResult r =
      pipe(s, "synth --model truth.toml --wavelengths-um 3.39,10.6 --theta-i-deg 20,40 --seed 6",
           "fit --data - --model spec.toml --starts 2 --min-brdf-per-sr 3e-4 --out fit.toml");
  ASSERT_EQ(r.status, 0) << c.spec << r.err;
  EXPECT_NE(r.out.find("d (eq 157) = "), std::string::npos) << r.out;
  const auto fitted = io::read_model_file(s.path("fit.toml"));
  EXPECT_LT(fitted.fit_numbers.at("d_rms"), 0.15) << c.spec;  // the noise alone: ~0.09
  EXPECT_GT(fitted.fit_numbers.at("n_points"), 100.0);
  EXPECT_EQ(fitted.fit_strings.at("metric"), "log");
  for (const auto& [name, truth] : c.params) {
    const double v = fitted.spec.params.at(name), sigma = fitted.fit_numbers.at("sigma_" + name);
    EXPECT_NEAR(v, truth, 3 * sigma + 0.005 * truth) << c.spec << name;
  }
  if (!check_eval) return;
  // The fitted file is a model file `brdf eval` reads.
  s.write("g.csv", "wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg\n10.6,30,0,31,180\n");
  const ToolResult e = s.run("eval --model fit.toml --geometry g.csv");
  EXPECT_EQ(e.status, 0) << e.err;
}

// One model per family: Lambertian (eq 31), the microfacet family (Cook-Torrance, eq 72), the
// MBK series (eq 113) and eq 156 (every catalogue model round-trips in test_fitter.cpp).
TEST(CliFit, SynthPipeFitLambertian) {
  synth_pipe_fit(
      {"model = \"lambertian\"\nrho_d = 0.3\n", "model = \"lambertian\"\n", {{"rho_d", 0.3}}},
      false);
}

TEST(CliFit, SynthPipeFitCookTorrance) {
  synth_pipe_fit(
      {"model = \"cook-torrance\"\nrho_s = 0.3\nm = 0.2\nrho_d = 0.02\nn = 4.06\nkappa = 12.5\n",
       "model = \"cook-torrance\"\nn = 4.06\nkappa = 12.5\n",
       {{"rho_s", 0.3}, {"m", 0.2}, {"rho_d", 0.02}}},
      true);
}

TEST(CliFit, SynthPipeFitMbkSeries) {
  synth_pipe_fit(
      {"model = \"mbk\"\nsigma_s_um = 1\nlc_um = 20\nn = 4.06\nkappa = 12.5\nrenormalize = false\n",
       "model = \"mbk\"\nn = 4.06\nkappa = 12.5\nrenormalize = false\n",
       {{"sigma_s_um", 1.0}, {"lc_um", 20.0}}},
      false);
}

TEST(CliFit, SynthPipeFitCookTorranceQ) {
  synth_pipe_fit({"model = \"cook-torrance-q\"\nrho_s = 0.8\nm = 0.25\nn = 4.06\nkappa = 12.5\n",
                  "model = \"cook-torrance-q\"\nn = 4.06\nkappa = 12.5\n",
                  {{"rho_s", 0.8}, {"m", 0.25}}},
                 false);
}

// A joint spectral fit with a power law for the lobe width (the seed's chapter V hypothesis)
// writes [spectral.m] and evaluates across the sensor's 7.5-12.5 um; plots are PNGs.
TEST(CliFit, SpectralPowerLawFitEvaluatesAcrossTheLwirBandAndPlots) {
  Scratch s("fit_spectral");
  s.write("truth.toml",
          "model = \"cook-torrance-q\"\nrho_s = 0.8\nn = 4.06\nkappa = 12.5\n"
          "[spectral.m]\nlaw = \"power\"\nvalue = 0.2\nlambda0_um = 10\nexponent = -0.6\n");
  s.write("spec.toml",
          "model = \"cook-torrance-q\"\nn = 4.06\nkappa = 12.5\n[param.m]\nlaw = "
          "\"power\"\nlambda0_um = 10\n");
  ToolResult r = s.run(
      "synth --model truth.toml --wavelengths-um 7.6,10,12.3 --theta-i-deg 20,50 --seed 3 --out "
      "d.csv");
  ASSERT_EQ(r.status, 0) << r.err;
  r = s.run(
      "fit --data d.csv --model spec.toml --metric linear --starts 2 --plot p --out fit.toml");
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string toml = s.read("fit.toml");
  EXPECT_NE(toml.find("[spectral.m]\nlaw = \"power\""), std::string::npos) << toml;
  EXPECT_NE(toml.find("sigma_m_exponent = "), std::string::npos) << toml;
  const auto file = io::read_model_file(s.path("fit.toml"));
  ASSERT_EQ(file.spectral.size(), 1u);
  EXPECT_NEAR(file.spectral[0].law.coefficients[1], -0.6,
              3 * file.fit_numbers.at("sigma_m_exponent"));
  const auto model = io::load_model(s.path("fit.toml"));
  const auto g = phys::scatter_geometry_deg(30, 0, 34, 180);
  for (double w = 7.5; w <= 12.5 + 1e-12; w += 0.25) EXPECT_GT(model->eval(g, w), 0.0) << w;
  for (const char* png : {"p_7.6um.png", "p_10um.png", "p_12.3um.png"})
    EXPECT_TRUE(is_png(s.read(png))) << png;
}

TEST(CliFit, BadRowsAreListedAndRefusedUnlessDropped) {
  Scratch s("fit_bad");
  std::string csv = "wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg,brdf_per_sr\n";
  for (int k = 0; k < 30; ++k) csv += "10.6,30,0," + std::to_string(k) + ",180,0.1\n";
  csv += "10.6,30,0,95,180,0.1\n";  // line 32
  csv += "10.6,30,0,20,180,nan\n";  // line 33
  s.write("d.csv", csv);
  ToolResult r = s.run("fit --data d.csv --model lambertian --out fit.toml");
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err,
            "d.csv:32: field 'theta_s_deg' = 95 is >= 90 deg (no surface reflection is defined)\n"
            "d.csv:33: field 'brdf_per_sr' is NaN\n"
            "brdf fit: d.csv: 2 bad row(s) (listed above); fix them or pass --drop-bad\n");
  r = s.run("fit --data d.csv --model lambertian --drop-bad --out fit.toml");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.err.find("brdf fit: dropped 2 bad row(s) (--drop-bad); 30 remain"), std::string::npos)
      << r.err;
  // f = pi rho_d... a constant 0.1 1/sr is rho_d = 0.1 pi.
  EXPECT_NEAR(io::read_model_file(s.path("fit.toml")).spec.params.at("rho_d"),
              0.1 * 3.14159265358979, 1e-9);
}

// MERL input on the command line (a small grid written here; the seed's Fig 41 geometry).
TEST(CliFit, MerlBinaryInput) {
  Scratch s("fit_merl");
  fit::MerlBrdf b;
  b.dims = {16, 16, 32};
  b.stored.assign(3 * b.channel_size(), 0.1 * 1500.0);  // red: a Lambertian 0.1 1/sr
  fit::write_merl_binary(b, s.path("lam.binary"));
  const ToolResult r =
      s.run("fit --data lam.binary --model lambertian --metric linear --out fit.toml");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NEAR(io::read_model_file(s.path("fit.toml")).spec.params.at("rho_d"),
              0.1 * 3.14159265358979, 1e-9);
  EXPECT_EQ(s.run("fit --data lam.binary --model lambertian --merl-channel alpha --out f.toml").err,
            "brdf fit: MERL channel 'alpha' is not one of: red, green, blue\n");
}

TEST(CliFit, HelpDocumentsTheFormats) {
  Scratch s("fit_help");
  const ToolResult f = s.run("fit --help");
  EXPECT_EQ(f.status, 0);
  for (const char* key : {"eq 137", "eq 157", "[param.NAME]", "[spectral.m]", "sigma-g-rough",
                          "eq 147", "eq 153", "--seed", "--drop-bad", "cov = s^2 (J^T J)^-1"})
    EXPECT_NE(f.out.find(key), std::string::npos) << key;
  const ToolResult y = s.run("synth --help");
  EXPECT_EQ(y.status, 0);
  for (const char* key : {"eq 136", "Table 4.1", "occultation", "--seed"})
    EXPECT_NE(y.out.find(key), std::string::npos) << key;
}

}  // namespace
}  // namespace brdf::testing
