// `brdf bake` with [atmosphere] file and `brdf lut-check --atmosphere-truth` (lut/bake/check.h):
// the table measured against the synthetic line-by-line atmosphere's full-resolution signal.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <regex>
#include <string>

#include "lut/bake/scene.h"
#include "synthetic_atmosphere.h"
#include "tests/tools/tool_runner.h"

namespace brdf {
namespace {

using ::testing::HasSubstr;

const std::string kMaterials = std::string(BRDF_SOURCE_DIR) + "/examples/materials/";

// Three bands on strong lines of the synthetic atmosphere, a paint and rough nickel.
std::string scene_text(const std::string& atmosphere_table) {
  return "name = \"atm-check\"\n[sensor]\nbands = [[8.6, 0.1], [10.4, 0.1], [11.2, 0.1]]\n"
         "saturation_K = 400\n[sun]\nzenith_deg = [20, 22]\n[view]\nfov_deg = 20\n"
         "[terrain]\ntilt_max_deg = 6\n[temperature]\nobject_K = [280, 320]\n"
         "table_K = [220, 400]\n" +
         atmosphere_table + "[[material]]\nname = \"paint\"\nmodel = \"" + kMaterials +
         "lambertian_paint.toml\"\n[[material]]\nname = \"rough-nickel\"\nmodel = \"" + kMaterials +
         "rough_nickel.toml\"\n";
}

double json_number(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\": ([-0-9.eE+]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return -1;
  return std::stod(m[1]);
}

const char* kCheckCounts = " --theta-s 2 --geometries 4 --temperatures 2";

TEST(AtmosphereCheck, PerBandIntegralsLeaveTheEmissionShareAgainstTheTruth) {
  const testing::Scratch dir("atmosphere_check");
  dir.write("lbl.csv", testing::SyntheticAtmosphere().csv());
  const std::string scene = dir.write("s.toml", scene_text("[atmosphere]\nfile = \"lbl.csv\"\n"));
  const auto bake = dir.run(
      "bake --scene s.toml --out s.lut --quiet --check-theta-s 2 --check-geometries 4 "
      "--check-temperatures 2");
  ASSERT_EQ(bake.status, 0) << bake.out << bake.err;
  EXPECT_THAT(bake.out, HasSubstr("same-inputs error: worst"));
  EXPECT_THAT(bake.out, HasSubstr("atmosphere truth: table vs full-resolution truth: worst"));
  EXPECT_THAT(bake.out, HasSubstr("leaves up to"));
  const auto check = dir.run("lut-check s.lut --atmosphere-truth lbl.csv --json c.json" +
                             std::string(kCheckCounts));
  const std::string js = dir.read("c.json");
  const double same = json_number(js, "worst_bt_error_K");
  const double truth = json_number(js, "truth_worst_bt_error_K");
  const double model = json_number(js, "truth_band_model_worst_K");
  const double p95 = json_number(js, "truth_p95_bt_error_K");
  double share = 0;
  for (const auto& a : bake::read_scene(scene).atmosphere_bands)
    share = std::max(share, a.emission_error_K);
  std::printf(
      "same-inputs %.3g K, truth %.3g K (p95 %.3g K), band model %.3g K, emission share "
      "%.3g K\n",
      same, truth, p95, model, share);
  ASSERT_GT(same, 0) << js;
  // Only the emission is inexact: the band model's error is the emission share, up to the
  // float32 rounding of the sample radiance (6e-8 relative, amplified by 1 / (tau eps): about
  // 7e-5 K for rough nickel at tau 0.45) and temperatures between the minimax grid's nodes.
  EXPECT_LE(model, share + 2e-4);
  EXPECT_GT(model, 0.3 * share);
  // The table adds at most its own same-inputs error (and float32 rounding) to the band model's.
  EXPECT_LE(truth, model + same + 1e-4);
  EXPECT_LE(p95, truth);
  // The exit status says whether the truth error is within the budget.
  EXPECT_EQ(check.status, truth <= 0.01 ? 0 : 3) << check.out;
  EXPECT_THAT(dir.run("lut-info s.lut").out, HasSubstr("atmosphere_crc32 = "));
  // A changed atmosphere file is reported.
  dir.write("lbl.csv", testing::SyntheticAtmosphere(8).csv());
  const auto changed = dir.run("lut-check s.lut" + std::string(kCheckCounts));
  EXPECT_THAT(changed.err, HasSubstr("warning: atmosphere file"));
}

TEST(AtmosphereCheck, BandAveragedConstantsMeasuredAgainstTheTruth) {
  const testing::Scratch dir("atmosphere_check_avg");
  const testing::SyntheticAtmosphere atm;
  dir.write("lbl.csv", atm.csv());
  // The band-averaged atmosphere: plain averages over each band's response.
  const bake::Scene exact =
      bake::read_scene(dir.write("x.toml", scene_text("[atmosphere]\nfile = \"lbl.csv\"\n")));
  std::string tau, path, down, sun;
  for (std::size_t b = 0; b < exact.bands.size(); ++b) {
    const io::BandQuadrature q = io::band_quadrature(*exact.atmosphere, exact.bands[b], b);
    char buf[200];
    std::snprintf(buf, sizeof buf, "%s%.17g", b ? ", " : "", q.mean_tau());
    tau += buf;
    std::snprintf(buf, sizeof buf, "%s%.17g", b ? ", " : "", q.path_radiance());
    path += buf;
    std::snprintf(buf, sizeof buf, "%s%.17g", b ? ", " : "", q.mean_down());
    down += buf;
    std::snprintf(buf, sizeof buf, "%s%.17g", b ? ", " : "", q.mean_sun(5800));
    sun += buf;
  }
  dir.write("s.toml",
            scene_text("[atmosphere]\ntransmission = [" + tau + "]\npath_radiance = [" + path +
                       "]\ndownwelling = [" + down + "]\nsolar_irradiance = [" + sun + "]\n"));
  const auto bake = dir.run(
      "bake --scene s.toml --out s.lut --quiet --check-theta-s 2 --check-geometries 4 "
      "--check-temperatures 2");
  ASSERT_EQ(bake.status, 0) << bake.out << bake.err;
  EXPECT_THAT(bake.out, ::testing::Not(HasSubstr("atmosphere truth")));  // no file named
  const auto check = dir.run("lut-check s.lut --atmosphere-truth lbl.csv --json c.json" +
                             std::string(kCheckCounts));
  EXPECT_EQ(check.status, 3) << check.out;
  EXPECT_THAT(check.out, HasSubstr("OUTSIDE BUDGET against the truth"));
  const std::string js = dir.read("c.json");
  const double truth = json_number(js, "truth_worst_bt_error_K");
  std::printf("band-averaged constants against the truth: worst %.3g K, p95 %.3g K\n", truth,
              json_number(js, "truth_p95_bt_error_K"));
  EXPECT_GE(truth, 0.1);
  // A truth file that does not cover a band: one line, status 2.
  dir.write("short.csv",
            "wavelength_um,transmission,path_radiance_W_m2_sr_um,downwelling_W_m2_sr_um\n"
            "9,1,0,0\n13,1,0,0\n");
  const auto bad =
      dir.run("lut-check s.lut --atmosphere-truth short.csv" + std::string(kCheckCounts));
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.err, HasSubstr("short.csv: band 0 (8.6 um, FWHM 0.1 um) needs"));
}

}  // namespace
}  // namespace brdf
