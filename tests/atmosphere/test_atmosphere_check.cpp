// `brdf bake` with [atmosphere] file and `brdf lut-check --atmosphere-truth` (lut/bake/check.h):
// the table measured against the synthetic line-by-line atmosphere's full-resolution signal.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <regex>
#include <string>

#include "lut/bake/reference.h"
#include "lut/bake/scene.h"
#include "lut/runtime/correction_table.h"
#include "lut/runtime/kernel.h"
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

TEST(AtmosphereCheck, WeightedPlanckTableMeetsTheBudgetAgainstTheTruth) {
  const testing::Scratch dir("atmosphere_check");
  dir.write("lbl.csv", testing::SyntheticAtmosphere().csv());
  const std::string scene = dir.write("s.toml", scene_text("[atmosphere]\nfile = \"lbl.csv\"\n"));
  const auto bake = dir.run(
      "bake --scene s.toml --out s.lut --quiet --check-theta-s 2 --check-geometries 4 "
      "--check-temperatures 2");
  ASSERT_EQ(bake.status, 0) << bake.out << bake.err;
  EXPECT_THAT(bake.out, HasSubstr("same-inputs error: worst"));
  EXPECT_THAT(bake.out, HasSubstr("atmosphere truth: table vs full-resolution truth: worst"));
  EXPECT_THAT(bake.out, HasSubstr("atmosphere-weighted band Planck table"));
  // The remaining share, eps and f inside a band, reported per material.
  EXPECT_THAT(bake.out, HasSubstr("in-band variation of eps and f"));
  EXPECT_THAT(bake.out, HasSubstr("material 'rough-nickel': emissivity "));
  for (std::size_t at = bake.out.find("in-band variation");
       at != std::string::npos && at < bake.out.size();) {
    const std::size_t end = bake.out.find('\n', at);
    const std::string line = bake.out.substr(at, end - at);
    if (line.find("in-band") == std::string::npos && line.find("  material '") != 0) break;
    std::printf("%s\n", line.c_str());
    at = end + 1;
  }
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
      "same-inputs %.3g K, truth %.3g K (p95 %.3g K), band model %.3g K; the plain band Planck "
      "would leave %.3g K\n",
      same, truth, p95, model, share);
  ASSERT_GT(same, 0) << js;
  // The band model is exact against the truth up to the float32 rounding of the sample
  // radiance (6e-8 relative, amplified by 1 / (tau eps): about 7e-5 K for rough nickel at
  // tau 0.45).
  EXPECT_LE(model, 2e-4);
  // The plain band Planck's share is what the weighted table removed (above the budget here).
  EXPECT_GT(share, 0.01);
  // The table adds at most its own same-inputs error (and float32 rounding) to the band model's.
  EXPECT_LE(truth, model + same + 1e-4);
  EXPECT_LE(truth, 0.01);
  EXPECT_LE(p95, truth);
  EXPECT_EQ(check.status, 0) << check.out;
  EXPECT_THAT(dir.run("lut-info s.lut").out, HasSubstr("atmosphere_crc32 = "));
  // The file carries the emission's table; brightness_temperature keeps the plain band Planck
  // (an at-sensor brightness temperature), which the weighted one differs from by up to the
  // plain table's share.
  const rt::CorrectionTable table = rt::load_table_file(dir.path("s.lut"));
  ASSERT_TRUE(table.has_emission_bt());
  const bake::Scene sc = bake::read_scene(scene);
  const bake::Reference ref(sc);
  const rt::Corrector corrector(table);
  double weighted_differs_K = 0;
  for (std::uint32_t b = 0; b < table.bands(); ++b)
    for (const double T : {280.0, 300.0, 320.0}) {
      const float L = static_cast<float>(ref.band_radiance(b, T));
      EXPECT_NEAR(corrector.brightness_temperature(b, L), T, 2e-3) << b;
      weighted_differs_K = std::max(weighted_differs_K, std::abs(ref.emission_bt(b, L) - T));
    }
  EXPECT_GT(weighted_differs_K, 5e-3);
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
