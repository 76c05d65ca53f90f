// The demo's synthetic site (host/demo_site.h): the pack built from the product's own GeoTIFFs
// holds the terrain's closed-form heights and normals (a planar pyramid face, the flat ground's
// regional slope, the hilltop), the three materials where the map puts them, `none` for the
// pond, and the two pictures.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "host/demo_site.h"
#include "lut/site/site_pack.h"
#include "tests/site/site_test_util.h"

namespace brdf::host {
namespace {

constexpr double kRad = site::test::kRad;

struct Facet {
  double tilt_deg, aspect_deg;
};
Facet facet(const site::CellAttributes& c) {
  const double e = c.normal_enu[0], n = c.normal_enu[1], u = c.normal_enu[2];
  return {std::atan2(std::hypot(e, n), u) / kRad, std::fmod(std::atan2(e, n) / kRad + 360, 360)};
}

TEST(DemoSite, PackHoldsTheTerrainAndMaterialsItWasMadeOf) {
  DemoSiteConfig cfg;
  const std::string dir = site::test::temp_path("demo_site");
  const DemoSite ds = write_demo_site(dir, cfg);
  const auto pack = site::SiteReader::open(ds.pack);
  const site::SiteGrid& g = pack->grid();
  EXPECT_NEAR(g.cell_m, 5.0, 1e-9);
  EXPECT_EQ(ds.report.holes, 0u);
  // The cell nearest to (x east, y north) of the site's centre (UTM metres: scale 0.9996,
  // 0.15 m at 380 m, far below a cell).
  auto cell_at = [&](double x, double y) {
    const auto xy0 = pack->frame().grid_of(cfg.lat_deg, cfg.lon_deg);
    const auto i = static_cast<std::uint32_t>(std::lround((xy0[0] + x - g.x0_m) / g.cell_m));
    const auto j = static_cast<std::uint32_t>(std::lround((xy0[1] + y - g.y0_m) / g.cell_m));
    return pack->cell(i, j);
  };
  auto material = [&](const site::CellAttributes& c) {
    return c.material == site::kMaterialNone ? std::string("none")
                                             : pack->material_names()[c.material];
  };
  // The pyramid's south face under the panels: planar, 12 deg, facing south (180 deg), with the
  // regional slope (0.5 % rising east) added: tan(t) (0, -1) + (0.005, 0) as a gradient.
  const site::CellAttributes panel = cell_at(0, -380);
  const Facet pf = facet(panel);
  const double gx = 0.005, gy = std::tan(12 * kRad);
  EXPECT_NEAR(pf.tilt_deg, std::atan(std::hypot(gx, gy)) / kRad, 0.02);
  EXPECT_NEAR(pf.aspect_deg, std::fmod(std::atan2(-gx, -gy) / kRad + 360, 360), 0.1);
  EXPECT_EQ(material(panel), "polished-nickel");
  EXPECT_NEAR(panel.height_m, 600 + std::tan(12 * kRad) * (190 - 130), 0.05);  // 130 m in
  // Flat ground: the regional slope (rising east) and the hill's far tail (its gradient here
  // by central differences of the terrain's formula).
  const site::CellAttributes ground = cell_at(-400, 0);
  const double hx = (demo_site_height_m(cfg, -399, 0) - demo_site_height_m(cfg, -401, 0)) / 2;
  const double hy = (demo_site_height_m(cfg, -400, 1) - demo_site_height_m(cfg, -400, -1)) / 2;
  EXPECT_NEAR(facet(ground).tilt_deg, std::atan(std::hypot(hx, hy)) / kRad, 0.01);
  EXPECT_NEAR(facet(ground).aspect_deg, std::fmod(std::atan2(-hx, -hy) / kRad + 360, 360), 0.3);
  EXPECT_EQ(material(ground), "matte-paint");
  EXPECT_NEAR(ground.height_m, 600 - 2.0, 0.05);
  // The hilltop: 45 m above the base, flat.
  const site::CellAttributes top = cell_at(0, 320);
  EXPECT_NEAR(top.height_m, 645, 0.1);
  EXPECT_EQ(material(cell_at(-120, 0)), "rough-aluminium");
  EXPECT_EQ(material(cell_at(135, -250)), "rough-aluminium");
  EXPECT_EQ(material(cell_at(240, 185)), "none");
  EXPECT_GT(std::filesystem::file_size(ds.material_png), 1000u);
  EXPECT_GT(std::filesystem::file_size(ds.shaded_dem_png), 1000u);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace brdf::host
