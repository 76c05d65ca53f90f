#pragma once
// Writes small GeoTIFFs for the site tests through GDAL, and runs commands.
#include <cpl_conv.h>
#include <gdal.h>
#include <ogr_spatialref.h>

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <functional>
#include <string>
#include <vector>

namespace brdf::site::test {

struct RasterSpec {
  std::string srs;  // user input for OGRSpatialReference ("EPSG:32632", "+proj=..."); "" = none
  double x0 = 0, y_top = 0, px = 1;  // upper-left corner and square pixel side
  int nx = 1, ny = 1;
};

// value(col, row) at pixel centres (row 0 north, GDAL's order).
inline void write_geotiff(const std::string& path, const RasterSpec& s, GDALDataType type,
                          const std::function<double(int, int)>& value,
                          const double* nodata = nullptr) {
  GDALAllRegister();
  GDALDriverH drv = GDALGetDriverByName("GTiff");
  GDALDatasetH d = GDALCreate(drv, path.c_str(), s.nx, s.ny, 1, type, nullptr);
  double gt[6] = {s.x0, s.px, 0, s.y_top, 0, -s.px};
  GDALSetGeoTransform(d, gt);
  if (!s.srs.empty()) {
    OGRSpatialReference srs;
    srs.SetFromUserInput(s.srs.c_str());
    char* wkt = nullptr;
    srs.exportToWkt(&wkt);
    GDALSetProjection(d, wkt);
    CPLFree(wkt);
  }
  GDALRasterBandH b = GDALGetRasterBand(d, 1);
  if (nodata) GDALSetRasterNoDataValue(b, *nodata);
  std::vector<double> row(static_cast<std::size_t>(s.nx));
  for (int r = 0; r < s.ny; ++r) {
    for (int c = 0; c < s.nx; ++c) row[static_cast<std::size_t>(c)] = value(c, r);
    if (GDALRasterIO(b, GF_Write, 0, r, s.nx, 1, row.data(), s.nx, 1, GDT_Float64, 0, 0) != CE_None)
      break;
  }
  GDALClose(d);
}

inline std::vector<float> read_band(const std::string& path, int& nx, int& ny) {
  GDALAllRegister();
  GDALDatasetH d = GDALOpen(path.c_str(), GA_ReadOnly);
  if (!d) return {};
  nx = GDALGetRasterXSize(d);
  ny = GDALGetRasterYSize(d);
  std::vector<float> v(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  if (GDALRasterIO(GDALGetRasterBand(d, 1), GF_Read, 0, 0, nx, ny, v.data(), nx, ny, GDT_Float32, 0,
                   0) != CE_None)
    v.clear();
  GDALClose(d);
  return v;
}

// Runs a shell command; returns its exit status and fills `err` with its stderr.
inline int run_command(const std::string& cmd, std::string& err) {
  static int counter = 0;
  const std::string errfile =
      "/tmp/brdf_site_cmd_" + std::to_string(::getpid()) + "_" + std::to_string(counter++) + ".err";
  const int rc = std::system((cmd + " 2>" + errfile + " >/dev/null").c_str());
  err.clear();
  if (FILE* f = std::fopen(errfile.c_str(), "r")) {
    char buf[4096];
    std::size_t n;
    while ((n = std::fread(buf, 1, sizeof buf, f)) > 0) err.append(buf, n);
    std::fclose(f);
  }
  std::remove(errfile.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

// (x, y) in `srs` of a WGS-84 (lat, lon), through PROJ.
inline std::array<double, 2> project(const std::string& srs_text, double lat, double lon) {
  OGRSpatialReference src, dst;
  src.SetWellKnownGeogCS("WGS84");
  src.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  dst.SetFromUserInput(srs_text.c_str());
  dst.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  OGRCoordinateTransformation* ct = OGRCreateCoordinateTransformation(&src, &dst);
  double x = lon, y = lat;
  ct->Transform(1, &x, &y);
  OGRCoordinateTransformation::DestroyCT(ct);
  return {x, y};
}

}  // namespace brdf::site::test
