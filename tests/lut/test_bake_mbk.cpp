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
#include "lut/physics/errors.h"
#include "lut/physics/fresnel.h"
#include "lut/runtime/coherent_glint.h"
#include "lut/runtime/kernel.h"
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

  // The coherent glint (issue 22 decision 4). The table holds C(theta_i) = exp(-g_s) F, here
  // against the closed form (g_s = (4 pi sigma_s cos theta_i / lambda)^2, sigma_s = 1 um, Ordal's
  // nickel at the band centre: the 0.1 um band's average differs by < 1e-3 relative).
  const rt::MaterialTable& mt = r.table.materials[0];
  ASSERT_TRUE(mt.has_coherent());
  for (std::uint32_t j = 0; j < mt.axis_coherent.n; j += 8) {
    const double ti = mt.axis_coherent.node(j);
    const double g = std::pow(4 * phys::kPi * 1.0 * std::cos(ti) / 10.0, 2);
    const double closed = std::exp(-g) * phys::fresnel_unpolarized(std::cos(ti), ni.at(10.0));
    EXPECT_NEAR(mt.coherent.value(j, 0), closed, 2e-3 * closed) << ti;
  }
  EXPECT_EQ(r.table.coherent.ifov_rad, s.ifov_rad());
  EXPECT_NEAR(s.ifov_rad(), 20 * phys::kDegToRad / 384, 1e-15);  // fov / default pixel count
  // At exact specular (theta_i = theta_s = 20 deg) the pixel's cone lies inside the sun's
  // mirror image: predicted tau L_sun C ~ 1e3 W m^-2 sr^-1 um^-1, far above the 400 K
  // saturation (~23): flagged and saturated, whatever the recorded radiance.
  const rt::Corrector k(r.table);
  std::vector<float> lp(1), e(1), t(1), gl(1), d(1);
  const phys::ScatterGeometry sg = phys::scatter_geometry_deg(20, 0, 20, 180);
  lp[0] = static_cast<float>(
      ref.forward(0, ref.solar(0, 0, sg), ref.rho_h(0, 0, 20 * phys::kDegToRad), 300));
  const rt::PixelGeometry spec = rt::geometry_from_angles_deg(20, 20, 180);
  const std::uint32_t f = k.correct_pixel(lp, spec, 0, {e, t, gl, d});
  EXPECT_NE(f & rt::kFlagCoherentGlint, 0u);
  EXPECT_NE(f & rt::kFlagSaturated, 0u);
  EXPECT_TRUE(std::isnan(t[0]));
  EXPECT_GT(ref.coherent_signal(0, 0, sg), 10 * ref.band(0).sat);
  EXPECT_TRUE(ref.coherent_saturates(0, 0, sg));
  // 5 deg off specular: outside the image (0.27 + 0.5 deg margin + IFOV/2), corrected.
  const rt::PixelGeometry off = rt::geometry_from_angles_deg(20, 15, 180);
  EXPECT_EQ(k.correct_pixel(lp, off, 0, {e, t, gl, d}) & rt::kFlagCoherentGlint, 0u);
}

// Cook-Torrance (and the Lambertian paints) have no coherent part: their tables carry none and
// the kernel never flags them, not even at exact specular.
TEST(BakeMbk, CookTorranceMaterialsNeverFlagTheCoherentGlint) {
  const BakeResult& r = testing::tiny_bake();
  const rt::Corrector k(r.table);
  std::vector<float> lp(2, 5.0f), e(2), t(2), gl(2), d(2);
  for (std::uint32_t m = 0; m < r.table.materials.size(); ++m) {
    EXPECT_FALSE(r.table.materials[m].has_coherent()) << m;
    for (const double th : {14.0, 16.0, 18.0}) {
      const rt::PixelGeometry spec = rt::geometry_from_angles_deg(th, th, 180);
      EXPECT_EQ(k.correct_pixel(lp, spec, m, {e, t, gl, d}) & rt::kFlagCoherentGlint, 0u) << m;
    }
  }
}

}  // namespace
}  // namespace brdf::bake

namespace brdf::bake {
namespace {

// The coherent glint's scene keys: [sensor] ifov_mrad (full angle) or fov_deg / pixels, and
// [terrain] normal_margin_deg, range-checked like every key.
TEST(BakeMbk, TheSceneGivesTheIfovAndTheNormalMargin) {
  const std::string head = "name = \"s\"\n[sensor]\nbands = [[10.0, 0.1]]\n";
  const std::string rest =
      "[sun]\nzenith_deg = 30\n[view]\nfov_deg = 20\n[[material]]\nname = \"p\"\n"
      "model = \"" +
      testing::examples_dir() + "/materials/lambertian_paint.toml\"\n";
  const Scene a = parse_scene(head + rest, "a.toml", ".");
  EXPECT_NEAR(a.ifov_rad(), 20 * phys::kDegToRad / 384, 1e-15);
  EXPECT_EQ(a.normal_margin_deg, 0.25);
  const Scene b = parse_scene(head + "pixels = 100\n" + rest, "b.toml", ".");
  EXPECT_NEAR(b.ifov_rad(), 20 * phys::kDegToRad / 100, 1e-15);
  const Scene c = parse_scene(
      head + "ifov_mrad = 1.5\n" + rest + "[terrain]\nnormal_margin_deg = 0.5\n", "c.toml", ".");
  EXPECT_DOUBLE_EQ(c.ifov_rad(), 1.5e-3);
  EXPECT_EQ(c.normal_margin_deg, 0.5);
  EXPECT_THROW(parse_scene(head + "ifov_mrad = 0\n" + rest, "d.toml", "."), phys::InputError);
  EXPECT_THROW(parse_scene(head + rest + "[terrain]\nnormal_margin_deg = 9\n", "e.toml", "."),
               phys::InputError);
}

}  // namespace
}  // namespace brdf::bake
