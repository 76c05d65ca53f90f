// `brdf site` (host/site_build.h) on analytic terrain written as GeoTIFF: a tilted plane in UTM
// (heights, normals with the meridian convergence removed, sky view and classes in closed form),
// Horn's normals against `gdaldem slope` / `gdaldem aspect` on the same DEM, a Gaussian hill's
// horizons and shadows against its analytic horizon, and bad input (one line, exit status 2).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>

#include "host/site_build.h"
#include "lut/physics/errors.h"
#include "lut/runtime/correction_table.h"
#include "lut/site/georef.h"
#include "tests/site/geotiff_util.h"
#include "tests/site/site_test_util.h"

namespace brdf::site {
namespace {

constexpr double kLat0 = 47.3, kLon0 = 8.5;
constexpr double kDegPerM = 1.0 / 111200.0;

std::array<double, 4> box_about(double half_m) {
  const double dlat = half_m * kDegPerM, dlon = half_m * kDegPerM / std::cos(kLat0 * test::kRad);
  return {kLon0 - dlon, kLat0 - dlat, kLon0 + dlon, kLat0 + dlat};
}

void write_text(const std::string& path, const std::string& text) { std::ofstream(path) << text; }

// A plane in UTM zone 32 N about (kLat0, kLon0), 0.5 deg west of the central meridian.
struct UtmPlane {
  std::array<double, 2> c = test::project("EPSG:32632", kLat0, kLon0);
  double height(double e, double n) const { return 500.0 + 0.2 * (e - c[0]) - 0.1 * (n - c[1]); }
  // Class code of the 4 m class-map pixel holding (e, n): stripes of 100 m.
  int code(double e) const {
    return 10 + static_cast<int>(std::floor((e - (c[0] - 400)) / 100.0)) % 3;
  }
};

struct PlaneFiles {
  explicit PlaneFiles(const std::string& tag = "plane")
      : dem(test::temp_path(tag + "_dem.tif")),
        map(test::temp_path(tag + "_map.tif")),
        classes(test::temp_path(tag + "_classes.csv")) {}
  std::string dem, map, classes;
  ~PlaneFiles() {
    for (const auto& p : {dem, map, classes}) std::remove(p.c_str());
  }
};

PlaneFiles write_plane(const UtmPlane& pl, const std::string& srs = "EPSG:32632",
                       const std::string& tag = "plane") {
  PlaneFiles f(tag);
  test::RasterSpec dem{srs, pl.c[0] - 400, pl.c[1] + 400, 2.0, 400, 400};
  test::write_geotiff(f.dem, dem, GDT_Float32, [&](int col, int row) {
    return pl.height(dem.x0 + (col + 0.5) * 2.0, dem.y_top - (row + 0.5) * 2.0);
  });
  test::RasterSpec map{srs, pl.c[0] - 400, pl.c[1] + 400, 4.0, 200, 200};
  test::write_geotiff(f.map, map, GDT_Int16,
                      [&](int col, int) { return pl.code(map.x0 + (col + 0.5) * 4.0); });
  write_text(f.classes, "code,material\n10,paint\n11,aluminium\n12,none\n");
  return f;
}

host::SiteBuildOptions options(const PlaneFiles& f, double half_m) {
  host::SiteBuildOptions o;
  o.dem_path = f.dem;
  o.materials_path = f.map;
  o.classes_path = f.classes;
  o.dem_vertical = host::VerticalDatum::kEllipsoid;
  o.bbox = box_about(half_m);
  o.progress = false;
  return o;
}

TEST(SiteBuild, ATiltedPlaneInUtmGivesClosedFormHeightsNormalsSkyViewAndClasses) {
  const UtmPlane pl;
  const PlaneFiles f = write_plane(pl);
  host::SiteBuildReport rep;
  const SiteContent c = host::build_site(options(f, 150), rep);
  const SiteGrid& g = c.grid;
  EXPECT_EQ(g.cell_m, 2.0);  // the DEM's resolution
  EXPECT_EQ(rep.holes, 0u);
  EXPECT_EQ(c.material_names, (std::vector<std::string>{"paint", "aluminium"}));
  int checked = 0, class_checked = 0;
  double worst_unrotated = 0;
  for (std::uint32_t j = 3; j + 3 < g.ny; j += 7)
    for (std::uint32_t i = 3; i + 3 < g.nx; i += 5) {
      const std::size_t k = std::size_t{j} * g.nx + i;
      const double x = g.x0_m + i * g.cell_m, y = g.y0_m + j * g.cell_m;
      const auto ll = test::ortho_inverse(kLat0, kLon0, x, y);
      const auto en = test::project("EPSG:32632", ll[0], ll[1]);
      EXPECT_NEAR(c.height_m[k], pl.height(en[0], en[1]), 2e-3);  // f32 at 500 m: 3e-5
      // The UTM grid's convergence (grid north -> true north) and point scale, from PROJ.
      const auto en_n = test::project("EPSG:32632", ll[0] + 1e-5, ll[1]);
      const double gamma = std::atan2(en_n[0] - en[0], en_n[1] - en[1]);
      const auto e0 = test::ecef_of({ll[0], ll[1], 0}),
                 e1 = test::ecef_of({ll[0] + 1e-5, ll[1], 0});
      const double k_utm = std::hypot(en_n[0] - en[0], en_n[1] - en[1]) /
                           std::hypot(e1[0] - e0[0], e1[1] - e0[1], e1[2] - e0[2]);
      // Gradient in grid axes (0.2, -0.1) per grid metre -> per true metre, on true axes.
      const double ge = k_utm * (0.2 * std::cos(gamma) - (-0.1) * std::sin(gamma));
      const double gn = k_utm * (0.2 * std::sin(gamma) + (-0.1) * std::cos(gamma));
      const double len = std::sqrt(ge * ge + gn * gn + 1);
      const double want[3] = {-ge / len, -gn / len, 1 / len};
      const double unrotated[3] = {-0.2 / std::sqrt(1.05), 0.1 / std::sqrt(1.05),
                                   1 / std::sqrt(1.05)};
      for (int d = 0; d < 3; ++d) {
        EXPECT_NEAR(c.normal_enu[3 * k + d], want[d], 1e-4) << i << "," << j << " d" << d;
        worst_unrotated = std::max(worst_unrotated, std::fabs(unrotated[d] - want[d]));
      }
      // An open slope: (1 + cos S) / 2.
      EXPECT_NEAR(c.sky_view[k], (1 + want[2]) / 2, 2e-3);
      // Classes: nearest neighbour, away from the class pixels' edges.
      const double fe = std::fmod(en[0] - (pl.c[0] - 400), 4.0);
      if (fe > 0.01 && fe < 3.99) {
        const int code = pl.code(en[0]);
        const std::uint8_t want_m = code == 10 ? 0 : code == 11 ? 1 : kMaterialNone;
        EXPECT_EQ(c.material[k], want_m) << i << "," << j;
        ++class_checked;
      }
      ++checked;
    }
  EXPECT_GT(checked, 500);
  EXPECT_GT(class_checked, 400);
  // The convergence (-0.37 deg here) is larger than the tolerance: the check above sees it.
  EXPECT_GT(worst_unrotated, 1e-3);

  // Through the pack and a ray: the hit's cell carries the same normal.
  const std::string path = test::temp_path("plane_build.site");
  site_file_writer(c).write(path);
  const auto r = SiteReader::open(path);
  const std::uint32_t i = g.nx / 3, j = g.ny / 2;
  const double x = g.x0_m + i * g.cell_m, y = g.y0_m + j * g.cell_m;
  const auto ll = test::ortho_inverse(kLat0, kLon0, x, y);
  const Vec3 target = test::ecef_of({ll[0], ll[1], c.height_m[std::size_t{j} * g.nx + i]});
  const Vec3 sensor = test::ecef_of({ll[0] + 0.003, ll[1] - 0.002, 1800});
  const GroundHit hit = intersect(
      *r, {sensor, {target[0] - sensor[0], target[1] - sensor[1], target[2] - sensor[2]}});
  ASSERT_EQ(hit.status, HitStatus::kHit);
  EXPECT_EQ(hit.cell_i, i);
  EXPECT_EQ(hit.cell_j, j);
  for (int d = 0; d < 3; ++d)
    EXPECT_NEAR(hit.cell.normal_enu[d], c.normal_enu[3 * (std::size_t{j} * g.nx + i) + d], 1e-4);
  std::remove(path.c_str());
}

// The same plane over 40 km at 100 m cells: 15 km from the centre the site grid's own meridian
// convergence (0.16 deg) matters at the tolerance and must be removed too.
TEST(SiteBuild, AWideTiltedPlaneHasTrueNorthNormalsFarFromTheCentre) {
  const UtmPlane pl;
  PlaneFiles f("wide");
  test::RasterSpec dem{"EPSG:32632", pl.c[0] - 20000, pl.c[1] + 20000, 100.0, 400, 400};
  test::write_geotiff(f.dem, dem, GDT_Float32, [&](int col, int row) {
    return pl.height(dem.x0 + (col + 0.5) * 100.0, dem.y_top - (row + 0.5) * 100.0);
  });
  test::write_geotiff(f.map, dem, GDT_Byte, [](int, int) { return 10; });
  write_text(f.classes, "code,material\n10,paint\n");
  host::SiteBuildOptions o = options(f, 15000);
  o.horizon_distance_m = 1000;
  host::SiteBuildReport rep;
  const SiteContent c = host::build_site(o, rep);
  const SiteGrid& g = c.grid;
  ASSERT_EQ(g.cell_m, 100.0);
  int far = 0;
  for (std::uint32_t j = 3; j + 3 < g.ny; j += 11)
    for (std::uint32_t i = 3; i + 3 < g.nx; i += 11) {
      const std::size_t k = std::size_t{j} * g.nx + i;
      const double x = g.x0_m + i * g.cell_m, y = g.y0_m + j * g.cell_m;
      const auto ll = test::ortho_inverse(kLat0, kLon0, x, y);
      const auto en = test::project("EPSG:32632", ll[0], ll[1]);
      const auto en_n = test::project("EPSG:32632", ll[0] + 1e-5, ll[1]);
      const double gamma = std::atan2(en_n[0] - en[0], en_n[1] - en[1]);
      const auto e0 = test::ecef_of({ll[0], ll[1], 0}),
                 e1 = test::ecef_of({ll[0] + 1e-5, ll[1], 0});
      const double k_utm = std::hypot(en_n[0] - en[0], en_n[1] - en[1]) /
                           std::hypot(e1[0] - e0[0], e1[1] - e0[1], e1[2] - e0[2]);
      const double ge = k_utm * (0.2 * std::cos(gamma) + 0.1 * std::sin(gamma));
      const double gn = k_utm * (0.2 * std::sin(gamma) - 0.1 * std::cos(gamma));
      const double len = std::sqrt(ge * ge + gn * gn + 1);
      EXPECT_NEAR(c.normal_enu[3 * k], -ge / len, 1e-4) << i << "," << j;
      EXPECT_NEAR(c.normal_enu[3 * k + 1], -gn / len, 1e-4) << i << "," << j;
      EXPECT_NEAR(c.height_m[k], pl.height(en[0], en[1]), 5e-3);
      far += std::hypot(x, y) > 12000 ? 1 : 0;
    }
  EXPECT_GT(far, 30);
}

TEST(SiteBuild, HornNormalsMatchGdaldemSlopeAndAspectOnTheSameDem) {
  const std::string dem = test::temp_path("horn_dem.tif"),
                    slope = test::temp_path("horn_slope.tif"),
                    aspect = test::temp_path("horn_aspect.tif");
  const int nx = 120, ny = 90;
  const double px = 5.0;
  test::RasterSpec spec{"EPSG:32632", 500000, 5240000, px, nx, ny};
  test::write_geotiff(dem, spec, GDT_Float32, [&](int col, int row) {
    const double x = (col - 50) * px, y = (row - 40) * px;
    return 300 + 0.05 * x + 40 * std::exp(-(x * x + 0.5 * y * y) / (2 * 90.0 * 90.0)) +
           3 * std::sin(x / 17.0) * std::cos(y / 23.0);
  });
  std::string err;
  ASSERT_EQ(test::run_command("gdaldem slope -q " + dem + " " + slope, err), 0) << err;
  ASSERT_EQ(test::run_command("gdaldem aspect -q " + dem + " " + aspect, err), 0) << err;
  int w = 0, h = 0;
  std::vector<float> z = test::read_band(dem, w, h);
  const std::vector<float> s = test::read_band(slope, w, h), a = test::read_band(aspect, w, h);
  // The site grid's row order is south first.
  std::vector<float> south_first(z.size());
  for (int r = 0; r < ny; ++r)
    for (int col = 0; col < nx; ++col)
      south_first[static_cast<std::size_t>((ny - 1 - r) * nx + col)] =
          z[static_cast<std::size_t>(r * nx + col)];
  int compared = 0;
  for (int r = 1; r + 1 < ny; ++r)
    for (int col = 1; col + 1 < nx; ++col) {
      const Vec3 n = host::horn_normal(south_first, nx, ny, static_cast<std::uint32_t>(col),
                                       static_cast<std::uint32_t>(ny - 1 - r), px);
      const double slope_deg = std::acos(n[2]) / test::kRad;
      double aspect_deg = std::atan2(n[0], n[1]) / test::kRad;  // downslope, clockwise from north
      if (aspect_deg < 0) aspect_deg += 360;
      const std::size_t k = static_cast<std::size_t>(r * nx + col);
      EXPECT_NEAR(slope_deg, static_cast<double>(s[k]), 1e-3) << col << "," << r;
      if (slope_deg > 0.5) {
        double d = std::fabs(aspect_deg - static_cast<double>(a[k]));
        d = std::min(d, 360 - d);
        // gdaldem sums heights (~1200 m) in float32: an absolute gradient error of about
        // 7e-5 m / (8 x 5 m) = 2e-6, hence the aspect tolerance 1e-5 / tan(slope) rad, 5 times
        // that estimate (the
        // slope above agrees to 2e-4 deg for the same reason).
        EXPECT_LT(d, 1e-3 + 1e-5 / std::tan(slope_deg * test::kRad) / test::kRad)
            << col << "," << r;
        ++compared;
      }
    }
  EXPECT_GT(compared, 9000);
  for (const auto& p : {dem, slope, aspect}) std::remove(p.c_str());
}

double hill(double x, double y) {
  return 400 + 80 * std::exp(-(x * x + y * y) / (2 * 60.0 * 60.0));
}

TEST(SiteBuild, HillHorizonsAndShadowsFollowTheAnalyticHorizon) {
  const std::string srs =
      "+proj=ortho +lat_0=47.3 +lon_0=8.5 +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs";
  PlaneFiles f;
  test::RasterSpec dem{srs, -300, 300, 2.0, 300, 300};
  test::write_geotiff(f.dem, dem, GDT_Float32, [&](int col, int row) {
    return hill(dem.x0 + (col + 0.5) * 2.0, dem.y_top - (row + 0.5) * 2.0);
  });
  test::RasterSpec map{srs, -300, 300, 10.0, 60, 60};
  test::write_geotiff(f.map, map, GDT_Byte, [](int, int) { return 1; });
  write_text(f.classes, "code,material\n1,paint\n");
  host::SiteBuildOptions o = options(f, 240);
  host::SiteBuildReport rep;
  const SiteContent c = host::build_site(o, rep);
  const std::string path = test::temp_path("hill_build.site");
  site_file_writer(c).write(path);
  const auto r = SiteReader::open(path);
  const SiteGrid& g = r->grid();
  const double radius = 6378137.0 * std::sqrt(1 - test::kE2) /
                        (1 - test::kE2 * std::pow(std::sin(kLat0 * test::kRad), 2));
  int checked = 0;
  for (const double dist : {90.0, 140.0, 200.0})
    for (std::uint32_t sector = 0; sector < 16; ++sector) {
      // The observer `dist` from the top, on the side away from the sun's azimuth.
      const double az = sector * 22.5 * test::kRad;
      const double ox = -dist * std::sin(az), oy = -dist * std::cos(az);
      const auto i = static_cast<std::uint32_t>(std::lround((ox - g.x0_m) / g.cell_m));
      const auto j = static_cast<std::uint32_t>(std::lround((oy - g.y0_m) / g.cell_m));
      const double cx = g.x0_m + i * g.cell_m, cy = g.y0_m + j * g.cell_m;
      // Analytic horizon along true azimuth az (grid direction through the convergence).
      const auto ll = test::ortho_inverse(kLat0, kLon0, cx, cy);
      const auto p0 = test::ortho(kLat0, kLon0, ll[0], ll[1]);
      const auto pn = test::ortho(kLat0, kLon0, ll[0] + 1e-6, ll[1]);
      const double gam = std::atan2(pn[0] - p0[0], pn[1] - p0[1]);
      const double dx = std::sin(az + gam), dy = std::cos(az + gam);
      double best = -1e9;
      for (double d = 0.25; d < 600; d += 0.25) {
        const double x = cx + d * dx, y = cy + d * dy;
        if (std::fabs(x - g.x0_m) > (g.nx - 1) * g.cell_m || x < g.x0_m || y < g.y0_m ||
            y > g.y0_m + (g.ny - 1) * g.cell_m || x > g.x0_m + (g.nx - 1) * g.cell_m)
          break;
        best = std::max(best, std::atan2(hill(x, y) - hill(cx, cy) - d * d / (2 * radius), d));
      }
      const double want_deg = std::max(0.0, best / test::kRad);
      const CellAttributes a = r->cell(i, j);
      // Quantization 0.18 deg, the warp's bilinear sampling and the 5 % distance steps.
      EXPECT_NEAR(decode_horizon(a.horizon[sector]), want_deg, 0.4) << dist << " " << sector;
      // The sun 0.6 deg below and above that horizon, in this sector's azimuth.
      EXPECT_TRUE(terrain_shadowed(a, sector * 22.5, want_deg - 0.6));
      EXPECT_FALSE(terrain_shadowed(a, sector * 22.5, want_deg + 0.6));
      ++checked;
    }
  EXPECT_EQ(checked, 48);
  // Far from the hill, looking away from it: an open horizon and a sky view near 1.
  const CellAttributes corner = r->cell(2, 2);
  EXPECT_EQ(corner.horizon[8], 0);  // south (away from the hill)
  EXPECT_GT(corner.sky_view, 0.97);
  std::remove(path.c_str());
}

TEST(SiteBuild, DemHolesStayHolesAndAreCounted) {
  const UtmPlane pl;
  PlaneFiles f = write_plane(pl);
  const double nodata = -9999;
  test::RasterSpec dem{"EPSG:32632", pl.c[0] - 400, pl.c[1] + 400, 2.0, 400, 400};
  test::write_geotiff(
      f.dem, dem, GDT_Float32,
      [&](int col, int row) {
        if (col >= 195 && col < 205 && row >= 195 && row < 205) return nodata;
        return pl.height(dem.x0 + (col + 0.5) * 2.0, dem.y_top - (row + 0.5) * 2.0);
      },
      &nodata);
  host::SiteBuildReport rep;
  const SiteContent c = host::build_site(options(f, 60), rep);
  EXPECT_GT(rep.holes, 40u);  // about 10 x 10 cells, less the bilinear's reach into the hole
  EXPECT_LT(rep.holes, 130u);
  std::uint64_t nan = 0;
  for (const float h : c.height_m) nan += std::isnan(h) ? 1 : 0;
  EXPECT_EQ(nan, rep.holes);
  for (const float h : c.height_m)
    if (!std::isnan(h)) {
      EXPECT_GT(h, 400.0f);  // never a nodata value as a height
    }
}

// `brdf site` itself: one line on stderr, exit status 2.
int run_site(const std::string& args, std::string& err) {
  return test::run_command(std::string(BRDF_TOOL_PATH) + " site " + args, err);
}

std::string box_arg(double half_m) {
  const auto b = box_about(half_m);
  char buf[200];
  std::snprintf(buf, sizeof buf, "--bbox %.8f,%.8f,%.8f,%.8f", b[0], b[1], b[2], b[3]);
  return buf;
}

void expect_one_line(const std::string& err, const std::string& part) {
  EXPECT_NE(err.find(part), std::string::npos) << err;
  EXPECT_EQ(std::count(err.begin(), err.end(), '\n'), 1) << err;
}

TEST(SiteBuild, BadInputIsRefusedWithOneLineAndStatus2) {
  const UtmPlane pl;
  const PlaneFiles f = write_plane(pl);
  const std::string out = test::temp_path("bad.site");
  const std::string base =
      "--materials " + f.map + " --classes " + f.classes + " --out " + out + " " + box_arg(30);
  std::string err;
  // A DEM without a CRS.
  const PlaneFiles bare = write_plane(pl, "", "bare");
  EXPECT_EQ(run_site("--dem " + bare.dem + " --dem-vertical ellipsoid " + base, err), 2);
  expect_one_line(err, "has no CRS");
  // No vertical datum anywhere.
  EXPECT_EQ(run_site("--dem " + f.dem + " " + base, err), 2);
  expect_one_line(err, "does not say its vertical datum");
  // EGM2008 without its grid (proj-data ships EGM96 only).
  if (!std::ifstream("/usr/share/proj/us_nga_egm08_25.tif")) {
    EXPECT_EQ(run_site("--dem " + f.dem + " --dem-vertical egm2008 " + base, err), 2);
    expect_one_line(err, "no geoid grid");
  }
  // Unmapped class codes, listed.
  const std::string partial = test::temp_path("partial.csv");
  write_text(partial, "code,material\n10,paint\n");
  EXPECT_EQ(run_site("--dem " + f.dem + " --dem-vertical ellipsoid --materials " + f.map +
                         " --classes " + partial + " --out " + out + " " + box_arg(150),
                     err),
            2);
  expect_one_line(err, "not in the classes file: 11, 12");
  // A malformed classes file names its line.
  write_text(partial, "code,material\n10,paint\nten,nickel\n");
  EXPECT_EQ(run_site("--dem " + f.dem + " --dem-vertical ellipsoid --materials " + f.map +
                         " --classes " + partial + " --out " + out + " " + box_arg(30),
                     err),
            2);
  expect_one_line(err, partial + ":3: code 'ten' is not an integer");
  EXPECT_FALSE(std::ifstream(out).good());  // nothing written
  std::remove(partial.c_str());
}

TEST(SiteBuild, Egm96HeightsBecomeEllipsoidalThroughProjsGrid) {
  const UtmPlane pl;
  const PlaneFiles f = write_plane(pl);
  const std::string a = test::temp_path("ell.site"), b = test::temp_path("egm.site");
  std::string err;
  const std::string base =
      "--dem " + f.dem + " --materials " + f.map + " --classes " + f.classes + " " + box_arg(30);
  ASSERT_EQ(run_site(base + " --dem-vertical ellipsoid --out " + a, err), 0) << err;
  ASSERT_EQ(run_site(base + " --dem-vertical egm96 --out " + b, err), 0) << err;
  const auto ra = SiteReader::open(a), rb = SiteReader::open(b);
  // Independent: the grid file's own values, interpolated bilinearly here.
  int w = 0, h = 0;
  const std::vector<float> geoid = test::read_band("/usr/share/proj/egm96_15.gtx", w, h);
  ASSERT_FALSE(geoid.empty());
  double gt[6];
  {
    GDALDatasetH d = GDALOpen("/usr/share/proj/egm96_15.gtx", GA_ReadOnly);
    GDALGetGeoTransform(d, gt);
    GDALClose(d);
  }
  for (const std::uint32_t i : {3u, 10u, 20u}) {
    const SiteGrid& g = ra->grid();
    const auto ll = ra->frame().geodetic_of_grid(g.x0_m + i * g.cell_m, g.y0_m + i * g.cell_m);
    double lon = ll[1];
    if (lon < gt[0]) lon += 360;
    const double col = (lon - gt[0]) / gt[1] - 0.5, row = (ll[0] - gt[3]) / gt[5] - 0.5;
    const int c0 = static_cast<int>(std::floor(col)), r0 = static_cast<int>(std::floor(row));
    const double u = col - c0, v = row - r0;
    auto at = [&](int cc, int rr) {
      return static_cast<double>(geoid[static_cast<std::size_t>(rr * w + cc)]);
    };
    const double want = (1 - u) * (1 - v) * at(c0, r0) + u * (1 - v) * at(c0 + 1, r0) +
                        (1 - u) * v * at(c0, r0 + 1) + u * v * at(c0 + 1, r0 + 1);
    const double n = rb->cell(i, i).height_m - ra->cell(i, i).height_m;
    EXPECT_NEAR(n, want, 0.02) << i;  // f32 heights at 500 m: 3e-5; the 8-cell interpolation
    EXPECT_GT(n, 40.0);
  }
  EXPECT_NE(rb->provenance().find("EPSG:5773"), std::string::npos);
  // The same datum read from the DEM's own compound CRS, without the flag.
  const UtmPlane pl2;
  const PlaneFiles fc = write_plane(pl2, "EPSG:32632+5773", "compound");
  const std::string cpath = test::temp_path("compound.site");
  ASSERT_EQ(run_site("--dem " + fc.dem + " --materials " + fc.map + " --classes " + fc.classes +
                         " " + box_arg(30) + " --out " + cpath,
                     err),
            0)
      << err;
  const auto rc = SiteReader::open(cpath);
  EXPECT_EQ(rc->cell(10, 10).height_m, rb->cell(10, 10).height_m);
  EXPECT_NE(rc->provenance().find("the DEM's"), std::string::npos);
  std::string err2;
  EXPECT_EQ(run_site("--dem " + fc.dem + " --dem-vertical ellipsoid --materials " + fc.map +
                         " --classes " + fc.classes + " " + box_arg(30) + " --out " + cpath,
                     err2),
            2);
  expect_one_line(err2, "but --dem-vertical says ellipsoid");
  std::remove(cpath.c_str());
  std::remove(a.c_str());
  std::remove(b.c_str());
}

// --nav: the box around the positions widened by the largest height above the DEM's lowest
// point (records at 450 m over a DEM whose lowest point is 380 m: 70 m each side), from
// navigation records and from a lines CSV (only its `line` rows).
TEST(SiteBuild, TheNavAreaIsTheTrackWidenedByTheHeightAboveTheGround) {
  const UtmPlane pl;
  const PlaneFiles f = write_plane(pl, "EPSG:32632", "nav");
  const std::string records = test::temp_path("nav_records.csv"),
                    lines = test::temp_path("nav_lines.csv");
  write_text(records,
             "# t_utc_s,lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg\n"
             "1700000000.0,47.2995,8.5,450.0,0,0,0\n1700000001.0,47.3005,8.5,450.0,0,0,0\n");
  write_text(lines,
             "kind,sequence,last,count,reasons,t_utc_s,time_quality,drift_ppm,since_pps_s,trigger,"
             "nav_quality,lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg,sun_zenith_deg,"
             "sun_azimuth_deg,masked_pixels,lut_generation\n"
             "line,0,0,1,0,1700000000,pps_locked,0,0,0,ok,47.2995,8.5,450,0,0,0,40,120,0,1\n"
             "gap,1,3,3,1,,,,,,,,,,,,,,,,\n"
             "line,4,4,1,0,1700000001,pps_locked,0,0,0,ok,47.3005,8.5,450,0,0,0,40,120,0,1\n");
  int n = 0;
  const std::vector<float> z = test::read_band(f.dem, n, n);
  const double ground = *std::min_element(z.begin(), z.end());
  for (const auto& path : {records, lines}) {
    const auto box = host::nav_area(path, ground);
    const double margin_m = 450.0 - ground;
    EXPECT_NEAR((box[3] - 47.3005) * 111000.0, margin_m, 1e-6) << path;
    EXPECT_NEAR((47.2995 - box[1]) * 111000.0, margin_m, 1e-6);
    EXPECT_NEAR((box[2] - 8.5) * 111000.0 * std::cos(47.3 * test::kRad), margin_m, 1e-6);
  }
  // Through the command, signed: the pack covers that area and names its key.
  const std::string keybase = test::temp_path("navkey"), out = test::temp_path("nav.site");
  std::string err;
  ASSERT_EQ(test::run_command(std::string(BRDF_TOOL_PATH) + " keygen --out " + keybase, err), 0)
      << err;
  ASSERT_EQ(run_site("--dem " + f.dem + " --dem-vertical ellipsoid --materials " + f.map +
                         " --classes " + f.classes + " --nav " + records + " --sign " + keybase +
                         ".key" + " --out " + out,
                     err),
            0)
      << err;
  const auto r = SiteReader::open(out);
  EXPECT_TRUE(r->signed_pack());
  EXPECT_NEAR(r->grid().lat0_deg, 47.3, 1e-9);
  EXPECT_NEAR((r->grid().ny - 1) * r->grid().cell_m, 111.2 + 2 * (450.0 - ground), 4.0);
  write_text(records, "1700000000.0,47.2995,8.5\n");
  EXPECT_EQ(run_site("--dem " + f.dem + " --dem-vertical ellipsoid --materials " + f.map +
                         " --classes " + f.classes + " --nav " + records + " --out " + out,
                     err),
            2);
  expect_one_line(err, records + ":1: not a navigation record");
  for (const auto& p : {records, lines, out, keybase + ".key", keybase + ".pub"})
    std::remove(p.c_str());
}

TEST(SiteBuild, APackForMaterialsTheTableLacksIsRefusedWhenTheyMeet) {
  const rt::CorrectionTable t = rt::load_table_file(
      std::string(BRDF_SOURCE_DIR) + "/tests/fuzz/corpus/lut_file/ok-three-materials.lut");
  std::vector<std::string> table_names;
  for (const auto& m : t.materials) table_names.push_back(m.name);
  try {
    (void)resolve_materials({table_names[0], "granite"}, table_names, "x.site", "three.lut");
    FAIL();
  } catch (const lut::FormatError& e) {
    EXPECT_STREQ(e.what(), "x.site: material(s) not in the table three.lut: granite");
  }
  EXPECT_EQ(resolve_materials({table_names[1]}, table_names, "x.site", "three.lut")[0], 1);
}

}  // namespace
}  // namespace brdf::site
