// Per-pixel georeferencing of push-broom lines (host/site_products.h) over a tilted-plane site:
// every ground point lies on the plane and on its pixel's look ray (checked with the test's
// own geodesy), materials come through the table's indices, pixels beyond the grid are off
// site (NaN, 255), and the ENVI products read back through GDAL hold exactly those values.
#include <gtest/gtest.h>

#include <cmath>

#include "host/site_products.h"
#include "tests/site/geotiff_util.h"
#include "tests/site/site_test_util.h"

namespace brdf::site {
namespace {

constexpr double kLat0 = 47.3, kLon0 = 8.5;

double plane(double x, double y) { return 400.0 + 0.2 * x - 0.1 * y; }

TEST(SiteProducts, EveryGroundPointIsOnThePlaneAndOnItsLookRay) {
  SiteGrid g;
  g.lat0_deg = kLat0;
  g.lon0_deg = kLon0;
  g.x0_m = -300;
  g.y0_m = -260;
  g.cell_m = 2;
  g.nx = 301;
  g.ny = 261;
  g.tile_cells = 64;
  const SiteContent c = test::analytic_site(g, plane);
  const std::string path = test::temp_path("products.site");
  site_file_writer(c).write(path);
  const auto site = SiteReader::open(path);
  const std::vector<std::string> table = {"nickel", "paint", "aluminium"};

  fw::SensorModelConfig sensor;
  sensor.pixels = 64;
  sensor.fov_deg = 60;
  const auto map = resolve_materials(site->material_names(), table, path, "t.lut");
  const host::SiteLineGeoref georef(*site, sensor, table, "t.lut");
  const fw::SensorModel model(sensor);
  std::vector<double> ws(3 * 64);
  const std::string prefix = test::temp_path("products");
  host::SiteProducts products(prefix, 64, 3);
  std::vector<std::vector<GroundHit>> lines(3);
  for (int l = 0; l < 3; ++l) {
    host::LineNav nav;
    nav.lat_deg = kLat0 + (l - 1) * 0.0005;
    nav.lon_deg = kLon0 + 0.0003;
    nav.height_m = 1200;
    nav.roll_deg = 3.0 * l;
    nav.pitch_deg = -2.0;
    nav.yaw_deg = 10.0;
    georef.line(nav, lines[static_cast<std::size_t>(l)]);
    products.write_line(static_cast<std::size_t>(l), lines[static_cast<std::size_t>(l)], georef);
    model.view_vectors({nav.roll_deg, nav.pitch_deg, nav.yaw_deg}, ws.data());
    const Vec3 o = test::ecef_of({nav.lat_deg, nav.lon_deg, nav.height_m});
    const double la = nav.lat_deg * test::kRad, lo = nav.lon_deg * test::kRad;
    const Vec3 east{-std::sin(lo), std::cos(lo), 0},
        north{-std::sin(la) * std::cos(lo), -std::sin(la) * std::sin(lo), std::cos(la)},
        up{std::cos(la) * std::cos(lo), std::cos(la) * std::sin(lo), std::sin(la)};
    int hits = 0, first = -1, last = -1;
    for (int p = 0; p < 64; ++p) {
      const GroundHit& h = lines[static_cast<std::size_t>(l)][static_cast<std::size_t>(p)];
      if (h.status != HitStatus::kHit) continue;
      ++hits;
      if (first < 0) first = p;
      last = p;
      const auto xy = test::ortho(kLat0, kLon0, h.geodetic.lat_deg, h.geodetic.lon_deg);
      EXPECT_NEAR(h.geodetic.height_m, plane(xy[0], xy[1]), 1e-3) << l << " " << p;
      // On the look ray: -w_s in the aircraft's ENU, by the test's own basis.
      Vec3 d{};
      for (int k = 0; k < 3; ++k)
        d[k] = -(ws[3 * p] * east[k] + ws[3 * p + 1] * north[k] + ws[3 * p + 2] * up[k]);
      const Vec3 gp = test::ecef_of({h.geodetic.lat_deg, h.geodetic.lon_deg, h.geodetic.height_m});
      const Vec3 v{gp[0] - o[0], gp[1] - o[1], gp[2] - o[2]};
      const Vec3 cr{v[1] * d[2] - v[2] * d[1], v[2] * d[0] - v[0] * d[2],
                    v[0] * d[1] - v[1] * d[0]};
      EXPECT_LT(std::hypot(cr[0], cr[1], cr[2]), 2e-3) << l << " " << p;  // metres off the ray
      EXPECT_GT(v[0] * d[0] + v[1] * d[1] + v[2] * d[2], 0.0);
      // The table's index of the nearest cell's material.
      const long ci = std::lround((xy[0] - g.x0_m) / g.cell_m),
                 cj = std::lround((xy[1] - g.y0_m) / g.cell_m);
      EXPECT_EQ(georef.table_material(h), map[static_cast<std::size_t>((ci + cj) % 3)]);
    }
    // A 60 deg swath from ~800 m above the plane is wider than the 600 m grid: both edges are
    // off site, the middle is one contiguous run of hits.
    EXPECT_GT(first, 0);
    EXPECT_LT(last, 63);
    EXPECT_EQ(hits, last - first + 1);
    EXPECT_EQ(lines[static_cast<std::size_t>(l)][0].status, HitStatus::kOffSite);
  }
  products.close();

  int w = 0, h = 0;
  GDALAllRegister();
  GDALDatasetH igm = GDALOpen((prefix + "_igm.bip").c_str(), GA_ReadOnly);
  ASSERT_NE(igm, nullptr);
  EXPECT_EQ(GDALGetRasterCount(igm), 3);
  EXPECT_EQ(GDALGetRasterDataType(GDALGetRasterBand(igm, 1)), GDT_Float64);
  std::vector<double> band(64 * 3);
  for (int b = 0; b < 3; ++b) {
    ASSERT_EQ(GDALRasterIO(GDALGetRasterBand(igm, b + 1), GF_Read, 0, 0, 64, 3, band.data(), 64, 3,
                           GDT_Float64, 0, 0),
              CE_None);
    for (int l = 0; l < 3; ++l)
      for (int p = 0; p < 64; ++p) {
        const GroundHit& hit = lines[static_cast<std::size_t>(l)][static_cast<std::size_t>(p)];
        const double v = band[static_cast<std::size_t>(l * 64 + p)];
        if (hit.status != HitStatus::kHit) {
          EXPECT_TRUE(std::isnan(v));
          continue;
        }
        const double want = b == 0   ? hit.geodetic.lat_deg
                            : b == 1 ? hit.geodetic.lon_deg
                                     : hit.geodetic.height_m;
        EXPECT_EQ(v, want);
      }
  }
  GDALClose(igm);
  const std::vector<float> mat = test::read_band(prefix + "_material.bip", w, h);
  ASSERT_EQ(mat.size(), 64u * 3u);
  for (int l = 0; l < 3; ++l)
    for (int p = 0; p < 64; ++p)
      EXPECT_EQ(
          static_cast<int>(mat[static_cast<std::size_t>(l * 64 + p)]),
          georef.table_material(lines[static_cast<std::size_t>(l)][static_cast<std::size_t>(p)]));
  for (const auto* ext : {"_igm.bip", "_igm.hdr", "_material.bip", "_material.hdr"})
    std::remove((prefix + ext).c_str());
  std::remove(path.c_str());
}

}  // namespace
}  // namespace brdf::site
