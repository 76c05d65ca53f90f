// A scene with the MBK nickel (examples/materials/rough_nickel_mbk.toml: the full series with
// the coherent part and the energy K) bakes within budget, and the emissivity it takes is
// 1 - (HDR_coherent + HDR_incoherent), close to 1 - F(theta_s) for a surface whose diffuse share
// is a small correction (reference: the Fresnel reflectance of Ordal's nickel, fresnel.h).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <string>
#include <unistd.h>

#include "lut/bake/baker.h"
#include "lut/bake/reference.h"
#include "lut/bake/scene.h"
#include "lut/io/nk_yaml.h"
#include "lut/physics/constants.h"
#include "lut/physics/fresnel.h"
#include "tiny_bake.h"

namespace brdf::bake {
namespace {

TEST(BakeMbk, RoughNickelBakesWithinBudgetWithEmissivityOneMinusFresnel) {
  const std::string dir = testing::examples_dir();
  const std::string path =
      ::testing::TempDir() + "mbk_nickel_" + std::to_string(::getpid()) + ".toml";
  {
    std::ofstream f(path);
    f << "name = \"mbk-nickel\"\n[sensor]\nbands = [[10.0, 0.1]]\nsaturation_K = 400\n"
         "[sun]\nzenith_deg = [20, 22]\n[view]\nfov_deg = 20\nroll_max_deg = 2\n"
         "pitch_max_deg = 1\n[terrain]\ntilt_max_deg = 6\n[temperature]\nobject_K = [280, 320]\n"
         "table_K = [220, 400]\n[[material]]\nname = \"rough-nickel-mbk\"\nmodel = \""
      << dir << "/materials/rough_nickel_mbk.toml\"\n";
  }
  const Scene s = read_scene(path);
  std::remove(path.c_str());
  BakeOptions opt;
  opt.check = {4, 10, 2, 1};
  const BakeResult r = bake(s, opt);
  EXPECT_TRUE(r.meets_budget) << r.report;
  EXPECT_LE(r.error.worst_bt_K, s.budget_bt_K) << r.report;

  // eq 29 with the coherent share: eps = 1 - rho_H within 0.01 of 1 - F(theta_s) at 10 um.
  const Reference ref(s);
  const phys::RefractiveIndex ni =
      io::read_nk_yaml(std::string(BRDF_DATA_DIR) + "/nk/Ni-Ordal.yml");
  for (double ts_deg : {0.0, 10.0, 18.0}) {
    const double ts = ts_deg * phys::kDegToRad;
    const double eps = 1.0 - ref.rho_h(0, 0, ts);
    const double F = phys::fresnel_unpolarized(std::cos(ts), ni.at(10.0));
    EXPECT_NEAR(eps, 1.0 - F, 0.01) << ts_deg;
    EXPECT_GT(eps, 0.0) << ts_deg;
  }
}

}  // namespace
}  // namespace brdf::bake
