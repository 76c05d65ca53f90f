// The baker's domains from a site pack (lut/bake/site_domain.h, `[site] file` in the scene): the
// closed-form incidence range against a dense search of the sun's box, a flat area giving the
// sun's own zenith range, a steep patch giving its slope, a time window's azimuth arc against
// the angles to SPA's sun sampled over the window, an absent material not baked, a pack naming
// a material the scene lacks refused in one line, and the table baked within budget on its
// domain.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>

#include "lut/bake/baker.h"
#include "lut/bake/domain.h"
#include "lut/bake/scene.h"
#include "lut/bake/site_domain.h"
#include "lut/physics/errors.h"
#include "lut/physics/sun_position.h"
#include "lut/site/site_pack.h"
#include "tests/site/site_test_util.h"

namespace brdf::bake {
namespace {

constexpr double kRad = site::test::kRad;

// Angle (deg) between a normal of tilt t, aspect a and the direction of zenith z, azimuth phi.
double angle_deg(double t, double a, double z, double phi) {
  const double c = std::cos(t * kRad) * std::cos(z * kRad) +
                   std::sin(t * kRad) * std::sin(z * kRad) * std::cos((phi - a) * kRad);
  return std::acos(std::clamp(c, -1.0, 1.0)) / kRad;
}

// The same range by a dense search over the box (zenith every 0.05 deg, azimuth every 0.1 deg).
AngleRange searched_range(double t, double a, const SunBox& sun) {
  const double arc =
      sun.any_azimuth ? 360.0 : std::fmod(sun.azimuth_hi_deg - sun.azimuth_lo_deg + 720.0, 360.0);
  AngleRange r{1e9, -1e9};
  const int nz = static_cast<int>((sun.zenith_hi_deg - sun.zenith_lo_deg) / 0.05) + 1;
  const int np = static_cast<int>(arc / 0.1) + 1;
  for (int iz = 0; iz <= nz; ++iz)
    for (int ip = 0; ip <= np; ++ip) {
      const double z = sun.zenith_lo_deg + (sun.zenith_hi_deg - sun.zenith_lo_deg) * iz / nz;
      const double phi = sun.azimuth_lo_deg + arc * ip / np;
      const double d = angle_deg(t, a, z, phi);
      r.lo_deg = std::min(r.lo_deg, d);
      r.hi_deg = std::max(r.hi_deg, d);
    }
  return r;
}

TEST(SiteDomain, IncidenceRangeMatchesADenseSearchOfTheSunsBox) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> tilt(0, 45), aspect(0, 360);
  const SunBox boxes[] = {
      {30, 40, true, 0, 360},     // any azimuth
      {20, 35, false, 100, 160},  // a morning arc
      {50, 62, false, 340, 25},   // an arc across north
      {5, 12, false, 170, 190},   // near noon, high sun
  };
  for (const SunBox& box : boxes)
    for (int k = 0; k < 60; ++k) {
      const double t = tilt(rng), a = aspect(rng);
      const AngleRange exact = incidence_range(t, a, box);
      const AngleRange searched = searched_range(t, a, box);
      // The search only visits directions inside the box: it cannot go beyond the true range,
      // and comes within its sampling step of it.
      EXPECT_LE(exact.lo_deg, searched.lo_deg + 1e-9) << t << " " << a;
      EXPECT_GE(exact.hi_deg, searched.hi_deg - 1e-9) << t << " " << a;
      EXPECT_NEAR(exact.lo_deg, searched.lo_deg, 0.06) << t << " " << a;
      EXPECT_NEAR(exact.hi_deg, searched.hi_deg, 0.06) << t << " " << a;
    }
  // Closed forms at any azimuth: [max(0, z_lo - t, t - z_hi), z_hi + t].
  const SunBox any{30, 40, true, 0, 360};
  EXPECT_DOUBLE_EQ(incidence_range(0, 0, any).lo_deg, 30);
  EXPECT_DOUBLE_EQ(incidence_range(0, 0, any).hi_deg, 40);
  EXPECT_DOUBLE_EQ(incidence_range(25, 77, any).lo_deg, 5);
  EXPECT_DOUBLE_EQ(incidence_range(25, 77, any).hi_deg, 65);
  EXPECT_DOUBLE_EQ(incidence_range(35, 0, any).lo_deg, 0);
  EXPECT_DOUBLE_EQ(incidence_range(50, 0, any).lo_deg, 10);
}

// A 48 x 40 site of 2 m cells in tiles of 16: paint on flat ground, rough nickel on a patch
// tilted 25 deg facing `patch_aspect_deg`, holes and `none` cells around; the scene also names
// polished aluminium, which no cell holds.
std::string write_site(const std::string& name, double patch_aspect_deg,
                       std::vector<std::string> names = {"lambertian-paint", "rough-nickel"}) {
  site::SiteGrid g;
  g.lat0_deg = 40.0;
  g.lon0_deg = -105.0;
  g.x0_m = -47;
  g.y0_m = -39;
  g.cell_m = 2;
  g.nx = 48;
  g.ny = 40;
  g.tile_cells = 16;
  site::SiteContent c = site::test::analytic_site(
      g, [](double, double) { return 1600.0; }, std::move(names));
  for (std::uint32_t j = 0; j < g.ny; ++j)
    for (std::uint32_t i = 0; i < g.nx; ++i) {
      const std::size_t k = std::size_t{j} * g.nx + i;
      c.material[k] = 0;
      if (i >= 30 && i < 44 && j >= 20 && j < 34) {
        c.material[k] = 1;
        const double t = 25 * kRad, a = patch_aspect_deg * kRad;
        c.normal_enu[3 * k] = static_cast<float>(std::sin(t) * std::sin(a));
        c.normal_enu[3 * k + 1] = static_cast<float>(std::sin(t) * std::cos(a));
        c.normal_enu[3 * k + 2] = static_cast<float>(std::cos(t));
      }
      if (j == 3) c.material[k] = site::kMaterialNone;
    }
  // A hole under a steep normal: holes are skipped (no pixel is corrected there).
  const std::size_t hole = 5 * g.nx + 5;
  c.height_m[hole] = std::numeric_limits<float>::quiet_NaN();
  c.normal_enu[3 * hole] = 0.8f;
  c.normal_enu[3 * hole + 2] = 0.6f;
  const std::string path = site::test::temp_path(name);
  site::site_file_writer(c).write(path);
  return path;
}

std::string write_scene(const std::string& name, const std::string& site_file,
                        const std::string& sun, const std::string& extra = "") {
  const std::string materials = std::string(BRDF_SOURCE_DIR) + "/examples/materials/";
  const std::string path = site::test::temp_path(name);
  std::ofstream(path) << "name = \"site-domain\"\n[sensor]\nbands = [[8.6, 0.1], [11.2, 0.1]]\n"
                      << sun << "\n[view]\nfov_deg = 20\nroll_max_deg = 2\npitch_max_deg = 1\n"
                      << "[site]\nfile = \"" << site_file << "\"\n"
                      << extra << "[temperature]\nobject_K = [280, 320]\ntable_K = [220, 400]\n"
                      << "[[material]]\nname = \"lambertian-paint\"\nmodel = \"" << materials
                      << "lambertian_paint.toml\"\n"
                      << "[[material]]\nname = \"polished-aluminium\"\nmodel = \"" << materials
                      << "polished_aluminium.toml\"\n"
                      << "[[material]]\nname = \"rough-nickel\"\nmodel = \"" << materials
                      << "rough_nickel.toml\"\n";
  return path;
}

std::string file_name(const std::string& path) {
  return std::filesystem::path(path).filename().string();
}

// The view zenith bound of the scene's [view] (lut/bake/domain.h): fov/2 + roll, and pitch.
double view_max_deg() { return std::acos(std::cos(12 * kRad) * std::cos(1 * kRad)) / kRad; }

TEST(SiteDomain, FlatAreaGivesTheSunsRangeAndASteepPatchItsSlope) {
  const std::string pack = write_site("flat_steep.site", 180);
  // The site file is relative to the scene file (both in the temporary directory).
  const std::string scene =
      write_scene("flat_steep.toml", file_name(pack), "[sun]\nzenith_deg = [30, 40]");
  const Scene s = read_scene(scene);
  ASSERT_TRUE(s.site);
  ASSERT_EQ(s.materials.size(), 2u);  // polished aluminium lies nowhere: not baked
  EXPECT_EQ(s.materials[0].name, "lambertian-paint");
  EXPECT_EQ(s.materials[1].name, "rough-nickel");
  ASSERT_EQ(s.site->absent.size(), 1u);
  EXPECT_EQ(s.site->absent[0], "polished-aluminium");
  const double margin = 0.02, v = view_max_deg();
  const SiteMaterialDomain& flat = s.site->materials[0];
  EXPECT_EQ(flat.cells, 48u * 40u - 14u * 14u - 48u - 1u);  // not the row of none, nor the hole
  EXPECT_NEAR(flat.tilt_max_deg, 0, 1e-9);
  EXPECT_NEAR(flat.theta_i_lo_deg, 30 - margin, 1e-9);
  EXPECT_NEAR(flat.theta_i_hi_deg, 40 + margin, 1e-9);
  EXPECT_NEAR(flat.theta_s_hi_deg, v + margin, 1e-9);
  const SiteMaterialDomain& steep = s.site->materials[1];
  EXPECT_EQ(steep.cells, 14u * 14u);
  EXPECT_NEAR(steep.tilt_max_deg, 25, 0.01);  // Q1.15 normals
  EXPECT_NEAR(steep.tilt_p99_deg, 25, 0.02);
  EXPECT_NEAR(steep.theta_i_lo_deg, 5 - margin, 0.01);
  EXPECT_NEAR(steep.theta_i_hi_deg, 65 + margin, 0.01);
  EXPECT_NEAR(steep.theta_s_hi_deg, 25 + v + margin, 0.01);
  // The table's domain is the envelope; every line names its material.
  const GeometryDomain d = derive_domain(s);
  EXPECT_NEAR(d.theta_i_lo_rad / kRad, 5 - margin, 0.01);
  EXPECT_NEAR(d.theta_i_hi_rad / kRad, 65 + margin, 0.01);
  EXPECT_NEAR(d.theta_s_hi_rad / kRad, 25 + v + margin, 0.01);
  ASSERT_EQ(s.site->lines.size(), 4u);
  EXPECT_NE(s.site->lines[1].find("polished-aluminium"), std::string::npos);
  EXPECT_NE(s.site->lines[1].find("not baked"), std::string::npos);
}

TEST(SiteDomain, TimeWindowArcContainsTheSunSampledBySpa) {
  // Boulder, 2024-06-21 15:00-16:00 UTC (morning): the sun in the east-south-east.
  const char* sun =
      "[sun]\ntime_start = \"2024-06-21T15:00:00Z\"\ntime_end = \"2024-06-21T16:00:00Z\"\n"
      "latitude_deg = 40.0\nlongitude_deg = -105.0\nelevation_m = 1600";
  for (const double aspect : {100.0, 280.0}) {  // the slope facing the sun, then away from it
    const std::string pack = write_site("spa.site", aspect);
    const Scene s = read_scene(write_scene("spa.toml", file_name(pack), sun));
    const SiteMaterialDomain& steep = s.site->materials[1];
    // Independent: the angle between the patch's normal and SPA's sun every minute.
    double lo = 1e9, hi = -1e9;
    const double jd0 = phys::julian_day(phys::parse_iso8601_utc("2024-06-21T15:00:00Z"));
    for (int minute = 0; minute <= 60; ++minute) {
      const phys::SunPosition p = phys::sun_position_at_julian_day(
          jd0 + minute / 1440.0, 40.0, -105.0, 1600.0, phys::RefractionAtmosphere{});
      const double d = angle_deg(25, aspect, p.apparent_zenith_deg, p.azimuth_deg);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    // The box (zenith range x azimuth arc) holds every sampled direction, and the azimuth arc
    // makes it far tighter than the any-azimuth bound [z_lo - 25, z_hi + 25].
    EXPECT_LE(steep.theta_i_lo_deg, lo + 0.01) << aspect;
    EXPECT_GE(steep.theta_i_hi_deg, hi - 0.01) << aspect;
    const GeometryDomain d0 = derive_domain(s);
    EXPECT_LT(steep.theta_i_hi_deg - steep.theta_i_lo_deg,
              0.5 * (d0.sun_zenith_max_deg - d0.sun_zenith_min_deg + 50))
        << aspect;
  }
}

TEST(SiteDomain, APackNamingAMaterialTheSceneLacksIsOneLine) {
  const std::string pack = write_site("unknown.site", 180, {"lambertian-paint", "copper"});
  const std::string scene = write_scene("unknown.toml", file_name(pack), "[sun]\nzenith_deg = 30");
  try {
    read_scene(scene);
    FAIL() << "a pack naming copper was accepted";
  } catch (const phys::InputError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("copper"), std::string::npos) << what;
    EXPECT_NE(what.find(scene), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  // [terrain] tilt_max_deg and [site] together: the site decides the tilts.
  const std::string good = write_site("both.site", 180);
  EXPECT_THROW(read_scene(write_scene("both.toml", file_name(good), "[sun]\nzenith_deg = 30",
                                      "[terrain]\ntilt_max_deg = 10\n")),
               phys::InputError);
  // A missing pack: one line naming it.
  EXPECT_THROW(read_scene(write_scene("missing.toml", "no-such.site", "[sun]\nzenith_deg = 30")),
               phys::InputError);
}

TEST(SiteDomain, TheTableBakesWithinBudgetOnItsDomain) {
  const std::string pack = write_site("bake.site", 180);
  const Scene s =
      read_scene(write_scene("bake.toml", file_name(pack), "[sun]\nzenith_deg = [30, 40]"));
  BakeOptions opt;
  opt.check = {4, 10, 2, 1};
  const BakeResult r = bake(s, opt);
  EXPECT_TRUE(r.meets_budget) << r.report;
  ASSERT_EQ(r.table.materials.size(), 2u);
  EXPECT_EQ(r.table.materials[0].name, "lambertian-paint");
  EXPECT_EQ(r.table.materials[1].name, "rough-nickel");
  EXPECT_NEAR(r.table.theta_i_lo, s.site->theta_i_lo_deg * kRad, 1e-12);
  EXPECT_NEAR(r.table.theta_i_hi, s.site->theta_i_hi_deg * kRad, 1e-12);
  EXPECT_NEAR(r.table.theta_s_hi, s.site->theta_s_hi_deg * kRad, 1e-12);
  // The report carries one line per material (the absent one too).
  EXPECT_NE(r.report.find("material polished-aluminium: no cell"), std::string::npos) << r.report;
  EXPECT_NE(r.report.find("material rough-nickel: 196 cells"), std::string::npos) << r.report;
}

}  // namespace
}  // namespace brdf::bake
