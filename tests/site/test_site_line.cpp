// The site's part of the per-line correction (lut/line/site_line.h) over a tilted plane: each
// pixel's facet-frame directions against closed forms (the plane's normal n = (-a, -b, 1) / |.|
// in the site's ENU frame, the look and sun directions given there: cos(w_s, n) and cos(w_i, n)
// to 5e-4, the site's 600 m tilting the verticals by 1e-4 rad; w_i . w_s equals the frame-free
// dot product of the sun and the view to 1e-12), materials by the nearest cell of the
// closed-form ground point (pixels within 0.2 m of a cell boundary skipped: the closed form
// ignores the 3 cm of the projection and the curvature), pixels whose closed-form ground point
// is outside the grid flagged off site and counted, the terrain shadow from the stored
// horizons, and a pack naming a material the table lacks refused with one line.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "lut/line/site_line.h"
#include "tests/site/site_test_util.h"

namespace brdf::site {
namespace {

constexpr double kA = 0.08, kB = -0.05, kH0 = 420.0, kCell = 10.0;

SiteGrid plane_grid() {
  SiteGrid g;
  g.lat0_deg = 47.3;
  g.lon0_deg = 8.52;
  g.cell_m = kCell;
  g.nx = 61;
  g.ny = 41;
  g.x0_m = -300;
  g.y0_m = -200;
  g.tile_cells = 32;
  return g;
}

std::string write_plane_site(const std::string& name, std::vector<std::string> names) {
  SiteContent c = test::analytic_site(
      plane_grid(), [](double x, double y) { return kH0 + kA * x + kB * y; }, std::move(names));
  const double nn = std::sqrt(kA * kA + kB * kB + 1.0);
  for (std::size_t k = 0; k < c.height_m.size(); ++k) {
    c.normal_enu[3 * k] = static_cast<float>(-kA / nn);
    c.normal_enu[3 * k + 1] = static_cast<float>(-kB / nn);
    c.normal_enu[3 * k + 2] = static_cast<float>(1.0 / nn);
  }
  // Cells west of x = -100 m see a 60 deg horizon in every sector.
  for (std::uint32_t j = 0; j < c.grid.ny; ++j)
    for (std::uint32_t i = 0; i < c.grid.nx; ++i)
      if (c.grid.x0_m + i * kCell < -100.0)
        for (std::uint32_t s = 0; s < c.grid.sectors; ++s)
          c.horizon_deg[(std::size_t{j} * c.grid.nx + i) * c.grid.sectors + s] = 60.0f;
  const std::string path = test::temp_path(name);
  site_file_writer(c).write(path);
  return path;
}

struct Swath {
  std::vector<double> ws_enu;  // towards the sensor
  double sun_enu[3];
};

// 200 pixels across +-55 deg in a plane rotated 20 deg from east, tilted 5 deg along track: the
// swath's ends leave the 600 x 400 m grid from 350 m above the plane.
Swath make_swath(std::uint32_t pixels) {
  Swath s;
  const double rot = 20.0 * test::kRad, pitch = 5.0 * test::kRad;
  for (std::uint32_t p = 0; p < pixels; ++p) {
    const double a = (-55.0 + 110.0 * p / (pixels - 1)) * test::kRad;
    const double across = std::sin(a), along = std::cos(a) * std::sin(pitch);
    const double down = std::cos(a) * std::cos(pitch);
    // look = across * (cos rot, sin rot, 0) + along * (-sin rot, cos rot, 0) - down * up.
    const double e = across * std::cos(rot) - along * std::sin(rot);
    const double n = across * std::sin(rot) + along * std::cos(rot);
    s.ws_enu.insert(s.ws_enu.end(), {-e, -n, down});
  }
  const double el = 45.0 * test::kRad, az = 135.0 * test::kRad;
  s.sun_enu[0] = std::sin(az) * std::cos(el);
  s.sun_enu[1] = std::cos(az) * std::cos(el);
  s.sun_enu[2] = std::sin(el);
  return s;
}

double dot3(const double* a, const double* b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

TEST(SiteLine, FacetFramesMaterialsOffSiteAndShadowOverATiltedPlane) {
  const std::vector<std::string> names = {"paint", "aluminium", "nickel"};
  const std::string path = write_plane_site("line_plane.site", names);
  const auto site = SiteReader::open(path);
  const std::vector<std::string> table = {"nickel", "glass", "paint", "aluminium"};
  const std::uint32_t pixels = 200;
  const line::SiteLineGeometry geometry(*site, table, "table.lut", pixels);
  line::SiteLine out = geometry.make_line();
  line::SiteCounts counts;
  const Swath sw = make_swath(pixels);
  const double z0 = kH0 + 350.0;
  const Vec3 origin = site->frame().enu_to_ecef({0.0, 0.0, z0});
  geometry.georeference(ecef_to_geodetic(origin), sw.ws_enu.data(), sw.sun_enu, out, counts);

  const double nn = std::sqrt(kA * kA + kB * kB + 1.0);
  const double n_site[3] = {-kA / nn, -kB / nn, 1.0 / nn};
  const SiteGrid g = plane_grid();
  std::uint64_t off_expected = 0, checked_materials = 0, shadow_expected = 0;
  for (std::uint32_t p = 0; p < pixels; ++p) {
    const double* ws = &sw.ws_enu[3 * p];
    // Closed form: the point (0, 0, z0) - s ws on z = h0 + a x + b y.
    const double s = (z0 - kH0) / (ws[2] - kA * ws[0] - kB * ws[1]);
    const double x = -s * ws[0], y = -s * ws[1];
    const double margin = std::min(
        {x - g.x0_m, g.x0_m + (g.nx - 1) * kCell - x, y - g.y0_m, g.y0_m + (g.ny - 1) * kCell - y});
    if (std::fabs(margin) < 0.5) continue;
    if (margin < 0) {
      ++off_expected;
      EXPECT_EQ(out.preset_flags[p], line::kFlagOffSite) << p;
      EXPECT_EQ(out.material[p], rt::kNoMaterial) << p;
      continue;
    }
    ASSERT_EQ(out.preset_flags[p], 0u) << p;
    const double* wi = &out.wi[3 * p];
    const double* wsf = &out.ws[3 * p];
    EXPECT_NEAR(dot3(wsf, wsf), 1.0, 1e-12);
    EXPECT_NEAR(dot3(wi, wi), 1.0, 1e-12);
    EXPECT_NEAR(dot3(wi, wsf), dot3(sw.sun_enu, ws), 1e-12) << p;
    EXPECT_NEAR(wsf[2], dot3(ws, n_site), 5e-4) << p;
    EXPECT_NEAR(wi[2], dot3(sw.sun_enu, n_site), 5e-4) << p;
    // Material: the nearest cell centre of the closed-form point, (i + j) % 3 by name.
    const double fi = (x - g.x0_m) / kCell, fj = (y - g.y0_m) / kCell;
    if (std::fabs(fi - std::floor(fi) - 0.5) > 0.02 &&
        std::fabs(fj - std::floor(fj) - 0.5) > 0.02) {
      const auto i = static_cast<std::uint32_t>(std::floor(fi + 0.5));
      const auto j = static_cast<std::uint32_t>(std::floor(fj + 0.5));
      const std::string& name = names[(i + j) % names.size()];
      const auto idx =
          static_cast<std::uint32_t>(std::find(table.begin(), table.end(), name) - table.begin());
      EXPECT_EQ(out.material[p], idx) << p << " " << name;
      ++checked_materials;
    }
    const bool west = g.x0_m + std::floor(fi + 0.5) * kCell < -100.0;
    if (std::fabs(x + 100.0 + 0.5 * kCell) > 0.5) {
      EXPECT_EQ(out.sun_blocked[p], west ? 1 : 0) << p << " x " << x;
      shadow_expected += west;
    }
  }
  EXPECT_GT(off_expected, 10u);
  EXPECT_GT(checked_materials, 100u);
  EXPECT_GT(shadow_expected, 10u);
  EXPECT_EQ(counts.off_site + counts.hits + counts.no_data, pixels);
  EXPECT_EQ(counts.no_data, 0u);
  // Every pixel off site is flagged and counted (the few within 0.5 m of the edge included).
  std::uint64_t flagged = 0;
  for (std::uint32_t p = 0; p < pixels; ++p) flagged += out.preset_flags[p] == line::kFlagOffSite;
  EXPECT_EQ(counts.off_site, flagged);
  EXPECT_GE(flagged, off_expected);
  EXPECT_LE(flagged, off_expected + 2);
  std::remove(path.c_str());
}

TEST(SiteLine, APackForAnotherTablesMaterialsIsRefused) {
  const std::string path = write_plane_site("line_other.site", {"paint", "copper", "slate"});
  const auto site = SiteReader::open(path);
  try {
    const line::SiteLineGeometry geometry(*site, {"paint", "nickel"}, "scene.lut", 16);
    FAIL() << "a pack naming copper and slate was accepted by a table without them";
  } catch (const lut::FormatError& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("copper, slate"), std::string::npos) << what;
    EXPECT_NE(what.find("scene.lut"), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  std::remove(path.c_str());
}

}  // namespace
}  // namespace brdf::site
