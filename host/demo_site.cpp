#include "host/demo_site.h"

#include <cpl_conv.h>
#include <gdal.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <vector>

#include "host/site_pictures.h"
#include "lut/util/input_error.h"

namespace brdf::host {
namespace {

constexpr double kDegToRad = 0.017453292519943295;

// The pyramid: centre, distance from its centre to its foot and to its flat top, face slope.
constexpr double kPyramidX = 0, kPyramidY = -250, kPyramidFoot = 190, kPyramidTop = 60;
constexpr double kPyramidSlopeDeg = 12;
// The hill: centre, height, Gaussian sigma.
constexpr double kHillX = 0, kHillY = 320, kHillHeight = 45, kHillSigma = 120;

bool inside(double x, double y, double x0, double x1, double y0, double y1) {
  return x >= x0 && x <= x1 && y >= y0 && y <= y1;
}

// The UTM zone's EPSG code of a WGS-84 point (northern 326zz, southern 327zz).
int utm_epsg(double lat_deg, double lon_deg) {
  const int zone = std::clamp(static_cast<int>(std::floor((lon_deg + 180.0) / 6.0)) + 1, 1, 60);
  return (lat_deg >= 0 ? 32600 : 32700) + zone;
}

struct UtmFrame {
  int epsg = 0;
  double east0 = 0, north0 = 0;  // the centre
  std::string wkt;
};

UtmFrame utm_frame(double lat_deg, double lon_deg) {
  UtmFrame f;
  f.epsg = utm_epsg(lat_deg, lon_deg);
  OGRSpatialReference wgs84, utm;
  wgs84.importFromEPSG(4326);
  utm.importFromEPSG(f.epsg);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&wgs84, &utm));
  double x = lon_deg, y = lat_deg;
  if (!ct || !ct->Transform(1, &x, &y))
    throw InputError("demo site: cannot project the centre to UTM (EPSG:" + std::to_string(f.epsg) +
                     ")");
  f.east0 = x;
  f.north0 = y;
  char* wkt = nullptr;
  utm.exportToWkt(&wkt);
  f.wkt = wkt;
  CPLFree(wkt);
  return f;
}

// A single-band GeoTIFF in UTM: value(x, y) at pixel centres, x east and y north of the centre.
void write_utm_geotiff(const std::string& path, const UtmFrame& f, double half_width_m,
                       double cell_m, GDALDataType type,
                       const std::function<double(double, double)>& value) {
  const int n = static_cast<int>(std::lround(2 * half_width_m / cell_m));
  GDALDriverH drv = GDALGetDriverByName("GTiff");
  GDALDatasetH d = GDALCreate(drv, path.c_str(), n, n, 1, type, nullptr);
  if (d == nullptr) throw InputError(path + ": cannot create the GeoTIFF");
  double gt[6] = {f.east0 - half_width_m, cell_m, 0, f.north0 + half_width_m, 0, -cell_m};
  GDALSetGeoTransform(d, gt);
  GDALSetProjection(d, f.wkt.c_str());
  GDALRasterBandH b = GDALGetRasterBand(d, 1);
  std::vector<double> row(static_cast<std::size_t>(n));
  bool ok = true;
  for (int r = 0; r < n && ok; ++r) {
    const double y = half_width_m - (r + 0.5) * cell_m;
    for (int c = 0; c < n; ++c)
      row[static_cast<std::size_t>(c)] = value(-half_width_m + (c + 0.5) * cell_m, y);
    ok = GDALRasterIO(b, GF_Write, 0, r, n, 1, row.data(), n, 1, GDT_Float64, 0, 0) == CE_None;
  }
  GDALClose(d);
  if (!ok) throw InputError(path + ": cannot write the GeoTIFF");
}

// The WGS-84 box of the points within +-half east and north of the centre (UTM).
std::array<double, 4> wgs84_box(const UtmFrame& f, double half) {
  OGRSpatialReference wgs84, utm;
  wgs84.importFromEPSG(4326);
  utm.importFromEPSG(f.epsg);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> ct(OGRCreateCoordinateTransformation(&utm, &wgs84));
  // The largest lat/lon box inside the square: W, E from the middle of the west and east
  // edges' extremes, S, N likewise (the square's edges are nearly meridians and parallels).
  double xs[4] = {f.east0 - half, f.east0 + half, f.east0, f.east0};
  double ys[4] = {f.north0, f.north0, f.north0 - half, f.north0 + half};
  double corners_x[4] = {f.east0 - half, f.east0 + half, f.east0 - half, f.east0 + half};
  double corners_y[4] = {f.north0 - half, f.north0 - half, f.north0 + half, f.north0 + half};
  if (!ct || !ct->Transform(4, xs, ys) || !ct->Transform(4, corners_x, corners_y))
    throw InputError("demo site: cannot project the area to WGS-84");
  const double west = std::max({xs[0], corners_x[0], corners_x[2]});
  const double east = std::min({xs[1], corners_x[1], corners_x[3]});
  const double south = std::max({ys[2], corners_y[0], corners_y[1]});
  const double north = std::min({ys[3], corners_y[2], corners_y[3]});
  return {west, south, east, north};
}

}  // namespace

double demo_site_height_m(const DemoSiteConfig& c, double x, double y) {
  const double regional = 0.005 * x;
  const double r2 = (x - kHillX) * (x - kHillX) + (y - kHillY) * (y - kHillY);
  const double hill = kHillHeight * std::exp(-0.5 * r2 / (kHillSigma * kHillSigma));
  const double d = std::max(std::abs(x - kPyramidX), std::abs(y - kPyramidY));
  const double pyramid = std::tan(kPyramidSlopeDeg * kDegToRad) *
                         std::clamp(kPyramidFoot - d, 0.0, kPyramidFoot - kPyramidTop);
  return c.base_height_m + regional + hill + pyramid;
}

int demo_site_class(double x, double y) {
  if (inside(x, y, 200, 280, 150, 220)) return 9;    // a pond: no correction
  if (inside(x, y, -50, 50, -420, -330)) return 3;   // glossy panels, the pyramid's south face
  if (inside(x, y, -160, -80, -40, 40)) return 2;    // a roof on flat ground
  if (inside(x, y, 100, 170, -280, -220)) return 2;  // the pyramid's east face
  return 1;
}

DemoSite write_demo_site(const std::string& dir, const DemoSiteConfig& config) {
  const auto t0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(dir);
  GDALAllRegister();
  DemoSite out;
  out.dem = dir + "/dem.tif";
  out.materials = dir + "/materials.tif";
  out.classes = dir + "/classes.csv";
  out.pack = dir + "/demo.site";
  out.material_png = dir + "/site_materials.png";
  out.shaded_dem_png = dir + "/site_shaded_dem.png";
  const UtmFrame utm = utm_frame(config.lat_deg, config.lon_deg);
  write_utm_geotiff(out.dem, utm, config.half_width_m, config.dem_cell_m, GDT_Float32,
                    [&](double x, double y) { return demo_site_height_m(config, x, y); });
  write_utm_geotiff(out.materials, utm, config.half_width_m, config.map_cell_m, GDT_Byte,
                    [](double x, double y) { return demo_site_class(x, y); });
  {
    std::ofstream f(out.classes);
    f << "code,material\n3," << config.glossy << "\n2," << config.rough << "\n1," << config.paint
      << "\n9,none\n";
    if (!f) throw InputError(out.classes + ": cannot write");
  }
  SiteBuildOptions o;
  o.dem_path = out.dem;
  o.materials_path = out.materials;
  o.classes_path = out.classes;
  o.dem_vertical = VerticalDatum::kEllipsoid;
  // The pack's area: inside the rasters by two DEM cells, so that every cell has a height.
  o.bbox = wgs84_box(utm, config.half_width_m - 2 * config.dem_cell_m);
  o.cell_m = config.dem_cell_m;
  o.progress = false;
  o.tool_version = config.tool_version;
  const site::SiteContent content = build_site(o, out.report);
  site::site_file_writer(content).write(out.pack);
  const auto pack = site::SiteReader::open(out.pack);
  write_site_material_png(out.material_png, *pack);
  write_shaded_dem_png(out.shaded_dem_png, *pack, config.sun_azimuth_deg, config.sun_elevation_deg);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace brdf::host
