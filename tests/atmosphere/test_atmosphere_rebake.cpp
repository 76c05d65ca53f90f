// `brdf bake --reuse OLD.lut` (bake::rebake_atmosphere): a new atmosphere without recomputing
// any BRDF table, against a full bake of the same scene; the refusals of a table baked for
// another scene.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "lut/bake/baker.h"
#include "lut/bake/scene.h"
#include "lut/format/lut_file.h"
#include "lut/runtime/kernel.h"
#include "tests/tools/tool_runner.h"

namespace brdf {
namespace {

using ::testing::HasSubstr;

const std::string kMaterials = std::string(BRDF_SOURCE_DIR) + "/examples/materials/";

// The four kinds of material the baker distinguishes (two log2 tables, a Lambertian paint, a
// dropped solar term), two bands, a high saturation so that no solar node reaches the cap
// (sens.cap depends on tau and L_path: the full bake's tolerances then do not).
std::string scene_text(const std::string& atmosphere, const std::string& bands =
                                                          "[[8.6, 0.1], "
                                                          "[11.2, 0.1]]") {
  return "name = \"rebake\"\n[sensor]\nbands = " + bands +
         "\nsaturation_K = 3000\n[sun]\nzenith_deg = [20, 22]\n[view]\nfov_deg = 20\n"
         "roll_max_deg = 2\npitch_max_deg = 1\n[terrain]\ntilt_max_deg = 6\n[temperature]\n"
         "object_K = [280, 320]\ntable_K = [220, 400]\n[atmosphere]\n" +
         atmosphere + "[[material]]\nname = \"polished-aluminium\"\nmodel = \"" + kMaterials +
         "polished_aluminium.toml\"\n[[material]]\nname = \"rough-nickel\"\nmodel = \"" +
         kMaterials + "rough_nickel.toml\"\n[[material]]\nname = \"lambertian-paint\"\nmodel = \"" +
         kMaterials + "lambertian_paint.toml\"\n[[material]]\nname = \"black-paint\"\nmodel = \"" +
         kMaterials + "black_paint.toml\"\n";
}

bake::BakeOptions quick_options() {
  bake::BakeOptions o;
  o.check.theta_s_samples = 2;
  o.check.geometries_per_theta_s = 4;
  o.check.temperatures = 2;
  return o;
}

const char* kAtmosphereA = "T_atm_K = 250\ntransmission = [0.9, 0.8]\npath_radiance = [0.3, 0.5]\n";

// Transmission and path radiance changed (downwelling and sun kept): the re-bake must equal a
// full bake of the new scene word for word (bound 0): ATMOS and the brightness tables are the
// full bake's own computation, the emissivity and solar tables do not depend on tau or L_path.
TEST(AtmosphereRebake, EqualsAFullBakeWordForWord) {
  const testing::Scratch dir("atmosphere_rebake");
  const bake::BakeOptions o = quick_options();
  const bake::Scene a = bake::read_scene(dir.write("a.toml", scene_text(kAtmosphereA)));
  const bake::BakeResult ra = bake::bake(a, o);
  bake::write_lut(ra, a, dir.path("a.lut"), o.tool_version);
  const bake::Scene b = bake::read_scene(dir.write(
      "b.toml",
      scene_text("T_atm_K = 250\ntransmission = [0.7, 0.75]\npath_radiance = [0.9, 1.1]\n")));
  const bake::BakeResult full = bake::bake(b, o);
  const bake::BakeResult re =
      bake::rebake_atmosphere(b, lut::LutFile::read(dir.path("a.lut")), o, true);
  EXPECT_TRUE(re.meets_budget) << re.report;
  const lut::FileWriter wx = rt::table_writer(full.table), wy = rt::table_writer(re.table),
                        wa = rt::table_writer(ra.table);
  const auto& x = wx.sections();
  const auto& y = wy.sections();
  ASSERT_EQ(x.size(), y.size());
  for (std::size_t i = 0; i < x.size(); ++i) {
    EXPECT_EQ(x[i].tag, y[i].tag);
    if (x[i].tag.rfind("MAT.", 0) == 0 && x[i].tag.find('.', 4) == std::string::npos) {
      // The material header: identical but for its last field, the floor radiance (below).
      ASSERT_EQ(x[i].bytes.size(), y[i].bytes.size());
      EXPECT_TRUE(std::equal(x[i].bytes.begin(), x[i].bytes.end() - 8, y[i].bytes.begin()))
          << x[i].tag;
      continue;
    }
    EXPECT_TRUE(x[i].bytes == y[i].bytes) << x[i].tag;
  }
  // The floor (1 % of the smallest band tolerance, eps_min in it): the re-bake takes eps_min
  // over the stored emissivity rows, the full bake also over its HDR values between them, so
  // the two differ by the emissivity's variation between nodes.
  for (std::size_t m = 0; m < full.table.materials.size(); ++m) {
    const double f_full = full.table.materials[m].floor_radiance;
    const double f_re = re.table.materials[m].floor_radiance;
    std::printf("material %zu: floor full %.9g, re-baked %.9g\n", m, f_full, f_re);
    EXPECT_NEAR(f_re / std::max(f_full, 1e-300), 1.0, f_full > 0 ? 1e-2 : 1e300) << m;
  }
  // The atmosphere did change (the test is not comparing a table with itself).
  ASSERT_EQ(y[2].tag, "ATMOS");
  EXPECT_FALSE(wa.sections()[2].bytes == y[2].bytes);
  std::printf("%s", re.report.c_str());
}

// A new sun (half the irradiance) and a new sky: the solar tables take log2(E'/E) = -1 as an
// offset and a re-derived floor. Per band, against the old table's own L_S:
//   L_S,new = r (L_S,old + F) 2^delta - F',  r = 1/2,
// delta the offset's re-encoding (at most half its LSB) plus float32 rounding of both kernel
// evaluations (2^y in double, L_S rounded to float: 6e-8 relative each).
TEST(AtmosphereRebake, SolarOffsetTakesTheIrradianceRatio) {
  const testing::Scratch dir("atmosphere_rebake_sun");
  const bake::BakeOptions o = quick_options();
  const bake::Scene a = bake::read_scene(dir.write("a.toml", scene_text(kAtmosphereA)));
  const bake::BakeResult ra = bake::bake(a, o);
  bake::write_lut(ra, a, dir.path("a.lut"), o.tool_version);
  const double e0 = ra.table.atmosphere.value(0, rt::kColSolarIrradiance);
  const double e1 = ra.table.atmosphere.value(1, rt::kColSolarIrradiance);
  char sun[200];
  std::snprintf(sun, sizeof sun, "solar_irradiance = [%.17g, %.17g]\n", 0.5 * e0, 0.5 * e1);
  const bake::Scene c = bake::read_scene(dir.write(
      "c.toml",
      scene_text("T_atm_K = 270\ntransmission = [0.9, 0.8]\npath_radiance = [0.3, 0.5]\n" +
                 std::string(sun))));
  const bake::BakeResult re =
      bake::rebake_atmosphere(c, lut::LutFile::read(dir.path("a.lut")), o, true);
  EXPECT_TRUE(re.meets_budget) << re.report;
  std::printf("%s", re.report.c_str());
  const rt::Corrector old_k(ra.table), new_k(re.table);
  int compared = 0;
  for (std::size_t m = 0; m < 2; ++m) {  // the two log2 tables
    const rt::MaterialTable& mo = ra.table.materials[m];
    const rt::MaterialTable& mn = re.table.materials[m];
    ASSERT_EQ(mn.solar, rt::SolarKind::kTable);
    for (const double ti_deg : {14.0, 20.0, 27.0})
      for (const double ts_deg : {0.0, 10.0, 14.0, 18.0})
        for (const double dphi_deg : {180.0, 170.0, 90.0}) {
          const double ti = ti_deg * 0.017453292519943295, ts = ts_deg * 0.017453292519943295,
                       dp = dphi_deg * 0.017453292519943295;
          const double wi[3] = {std::sin(ti), 0, std::cos(ti)};
          const double ws[3] = {std::sin(ts) * std::cos(dp), std::sin(ts) * std::sin(dp),
                                std::cos(ts)};
          const rt::PixelGeometry g = rt::prepare_geometry(wi, ws);
          float lo[2], ln[2];
          old_k.solar_radiance(g, static_cast<std::uint32_t>(m), lo);
          new_k.solar_radiance(g, static_cast<std::uint32_t>(m), ln);
          for (std::uint32_t b = 0; b < 2; ++b) {
            const double lsb = std::ldexp(1.0, -static_cast<int>(mn.offset.frac_bits[b]));
            const double old_ls = static_cast<double>(lo[b]);
            const double expect = 0.5 * (old_ls + mo.floor_radiance) - mn.floor_radiance;
            const double bound =
                0.5 * (old_ls + mo.floor_radiance) * (std::log(2.0) * 0.5 * lsb + 3e-7) + 1e-30;
            if (lo[b] == 0.0f)  // the old value was clamped at 0: the new one is at most this
              EXPECT_LE(static_cast<double>(ln[b]), std::max(expect, 0.0) + bound) << m << b;
            else if (ln[b] == 0.0f)  // the kernel's floor test: every band's L_S <= the floor
              EXPECT_LE(expect, mn.floor_radiance + bound) << m << " " << b;
            else
              EXPECT_NEAR(static_cast<double>(ln[b]), expect, bound) << m << " " << b;
            ++compared;
          }
        }
  }
  EXPECT_GT(compared, 100);
  // The Lambertian coefficient is scaled by the same ratio (to its fixed-point rounding).
  const rt::MaterialTable& lo = ra.table.materials[2];
  const rt::MaterialTable& ln = re.table.materials[2];
  ASSERT_EQ(ln.solar, rt::SolarKind::kLambertian);
  for (std::uint32_t b = 0; b < 2; ++b)
    EXPECT_NEAR(ln.lambertian.value(0, b) / lo.lambertian.value(0, b), 0.5, 1e-8);
  EXPECT_EQ(re.table.materials[3].solar, rt::SolarKind::kNone);
}

TEST(AtmosphereRebake, RefusesATableOfAnotherSceneWithOneLine) {
  const testing::Scratch dir("atmosphere_rebake_bad");
  dir.write("a.toml", scene_text(kAtmosphereA));
  const auto bake = dir.run(
      "bake --scene a.toml --out a.lut --quiet --check-theta-s 2 --check-geometries 4 "
      "--check-temperatures 2");
  ASSERT_EQ(bake.status, 0) << bake.out << bake.err;
  // Other bands.
  dir.write("bands.toml", scene_text(kAtmosphereA, "[[8.6, 0.1], [11.3, 0.1]]"));
  auto r = dir.run("bake --scene bands.toml --reuse a.lut --out n.lut --quick");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("cannot reuse for"));
  EXPECT_THAT(r.err, HasSubstr("band 1 is 11.2 um, FWHM 0.1 um; the scene's 11.3 um"));
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  // Another model file for a material.
  std::string other = scene_text(kAtmosphereA);
  other.replace(other.find("rough_nickel.toml"), 17, "matte_paint.toml");
  dir.write("model.toml", other);
  r = dir.run("bake --scene model.toml --reuse a.lut --out n.lut --quick");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("material 'rough-nickel': its model file differs"));
  // Another geometry.
  std::string geo = scene_text(kAtmosphereA);
  geo.replace(geo.find("fov_deg = 20"), 12, "fov_deg = 30");
  dir.write("geo.toml", geo);
  r = dir.run("bake --scene geo.toml --reuse a.lut --out n.lut --quick");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("theta_s domain"));
  // Not a table.
  dir.write("junk.lut", "not a table");
  r = dir.run("bake --scene a.toml --reuse junk.lut --out n.lut --quick");
  EXPECT_EQ(r.status, 2);
  EXPECT_THAT(r.err, HasSubstr("junk.lut"));
  // --quick alone.
  EXPECT_EQ(dir.run("bake --scene a.toml --out n.lut --quick").status, 2);
  // The same scene re-baked, quick: written, PROV says it was not measured.
  r = dir.run("bake --scene a.toml --reuse a.lut --out q.lut --quick");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(dir.run("lut-info q.lut").out, HasSubstr("meets_budget = not measured"));
}

// A material with a coherent part (the MBK nickel): the coherent glint's tau_b L_sun,b is the
// atmosphere's, so the re-bake recomputes it (with the blackbody sun and inline values it scales
// with the view path's transmission: 0.6 / 0.9 here), while the coefficients C_b(theta_i) =
// exp(-g_s) F are the surface's and stay the old table's, equal to a full bake's.
TEST(AtmosphereRebake, TheCoherentGlintsSunFollowsTheNewAtmosphere) {
  const testing::Scratch dir("atmosphere_rebake_coherent");
  const bake::BakeOptions o = quick_options();
  const auto nickel = [&](const std::string& tau) {
    return "name = \"rebake-mbk\"\n[sensor]\nbands = [[10.0, 0.1]]\nsaturation_K = 400\n"
           "[sun]\nzenith_deg = [20, 22]\n[view]\nfov_deg = 20\nroll_max_deg = 2\n"
           "pitch_max_deg = 1\n[terrain]\ntilt_max_deg = 6\n[temperature]\nobject_K = [280, 320]\n"
           "table_K = [220, 400]\n[atmosphere]\nT_atm_K = 250\ntransmission = " +
           tau + "\npath_radiance = 0.2\n[[material]]\nname = \"rough-nickel-mbk\"\nmodel = \"" +
           kMaterials + "rough_nickel_mbk.toml\"\n";
  };
  const bake::Scene a = bake::read_scene(dir.write("a.toml", nickel("0.9")));
  const bake::BakeResult ra = bake::bake(a, o);
  ASSERT_TRUE(ra.table.materials[0].has_coherent());
  bake::write_lut(ra, a, dir.path("a.lut"), o.tool_version);
  const bake::Scene b = bake::read_scene(dir.write("b.toml", nickel("0.6")));
  const bake::BakeResult full = bake::bake(b, o);
  const bake::BakeResult re =
      bake::rebake_atmosphere(b, lut::LutFile::read(dir.path("a.lut")), o, false);
  const double sun_old = ra.table.coherent.sun_at_sensor.value(0, 0);
  const double sun_new = re.table.coherent.sun_at_sensor.value(0, 0);
  EXPECT_NEAR(sun_new / sun_old, 0.6 / 0.9, 1e-6);
  EXPECT_EQ(sun_new, full.table.coherent.sun_at_sensor.value(0, 0));
  const rt::MaterialTable& c_re = re.table.materials[0];
  const rt::MaterialTable& c_full = full.table.materials[0];
  ASSERT_EQ(c_re.coherent.raw.size(), c_full.coherent.raw.size());
  EXPECT_EQ(c_re.coherent.raw, c_full.coherent.raw);
  EXPECT_EQ(re.table.coherent.ifov_rad, full.table.coherent.ifov_rad);
  EXPECT_EQ(re.table.coherent.normal_margin_rad, full.table.coherent.normal_margin_rad);
}

}  // namespace
}  // namespace brdf
