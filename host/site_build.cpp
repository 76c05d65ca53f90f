#include "host/site_build.h"

#include <cpl_conv.h>
#include <cpl_error.h>
#include <cpl_string.h>
#include <gdal.h>
#include <gdal_alg.h>
#include <gdalwarper.h>
#include <ogr_spatialref.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <map>
#include <memory>
#include <numbers>
#include <set>
#include <sstream>
#include <thread>

#include "firmware/drivers/nav_source.h"
#include "host/cube_io.h"
#include "host/progress.h"
#include "lut/format/crc32.h"
#include "lut/physics/errors.h"
#include "lut/site/geodesy.h"

namespace brdf::host {

namespace {

using phys::InputError;
using site::Vec3;

constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr std::int32_t kClassNoData = std::numeric_limits<std::int32_t>::min();

struct DatasetCloser {
  void operator()(void* d) const {
    if (d) GDALClose(static_cast<GDALDatasetH>(d));
  }
};
using Dataset = std::unique_ptr<void, DatasetCloser>;

std::string trim(const std::string& s) {
  const auto a = s.find_first_not_of(" \t\r");
  if (a == std::string::npos) return "";
  return s.substr(a, s.find_last_not_of(" \t\r") - a + 1);
}

std::vector<std::string> split_csv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string f;
  while (std::getline(ss, f, ',')) out.push_back(trim(f));
  if (!line.empty() && line.back() == ',') out.emplace_back();
  return out;
}

std::uint32_t file_crc(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  std::vector<std::uint8_t> buf(1 << 16);
  std::uint32_t crc = 0;
  while (f) {
    f.read(reinterpret_cast<char*>(buf.data()), static_cast<std::streamsize>(buf.size()));
    crc = lut::crc32(std::span(buf.data(), static_cast<std::size_t>(f.gcount())), crc);
  }
  return crc;
}

Dataset open_raster(const std::string& path, const char* what) {
  ensure_gdal_registered();
  CPLPushErrorHandler(CPLQuietErrorHandler);
  Dataset d(GDALOpen(path.c_str(), GA_ReadOnly));
  CPLPopErrorHandler();
  if (!d) throw InputError(path + ": cannot open the " + std::string(what) + " as a raster");
  if (GDALGetRasterCount(d.get()) < 1)
    throw InputError(path + ": the " + std::string(what) + " has no band");
  return d;
}

// The raster's CRS, or InputError naming the file.
OGRSpatialReference raster_crs(GDALDatasetH d, const std::string& path, const char* what) {
  const OGRSpatialReferenceH h = GDALGetSpatialRef(d);
  if (h == nullptr)
    throw InputError(path + ": the " + std::string(what) +
                     " has no CRS (coordinate reference system); georeference it first (e.g. "
                     "gdal_translate -a_srs EPSG:XXXX)");
  OGRSpatialReference srs(*OGRSpatialReference::FromHandle(h));
  srs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  return srs;
}

std::string ortho_wkt(double lat0, double lon0) {
  OGRSpatialReference s;
  char buf[256];
  std::snprintf(
      buf, sizeof buf,
      "+proj=ortho +lat_0=%.12f +lon_0=%.12f +x_0=0 +y_0=0 +ellps=WGS84 +units=m +no_defs", lat0,
      lon0);
  s.importFromProj4(buf);
  char* wkt = nullptr;
  s.exportToWkt(&wkt);
  std::string out = wkt;
  CPLFree(wkt);
  return out;
}

std::string wkt_of(const OGRSpatialReference& s) {
  char* wkt = nullptr;
  s.exportToWkt(&wkt);
  std::string out = wkt ? wkt : "";
  CPLFree(wkt);
  return out;
}

// The DEM's vertical datum: its own (compound with an EPSG vertical CRS, or 3-D) or the
// option's; refuses a contradiction and silence. Returns the EPSG code of the vertical CRS
// (0 = ellipsoidal heights).
int vertical_epsg(const OGRSpatialReference& srs, const SiteBuildOptions& o, std::string& how) {
  int own = -1;  // unknown
  if (srs.IsCompound()) {
    const char* code = srs.GetAuthorityCode("COMPD_CS|VERT_CS");
    const char* auth = srs.GetAuthorityName("COMPD_CS|VERT_CS");
    if (code == nullptr || auth == nullptr || std::string(auth) != "EPSG")
      throw InputError(o.dem_path +
                       ": the DEM's vertical CRS has no EPSG code; give --dem-vertical");
    own = std::atoi(code);
  } else if (srs.GetAxesCount() == 3) {
    own = 0;
  }
  std::optional<int> given;
  if (o.dem_vertical)
    given = *o.dem_vertical == VerticalDatum::kEllipsoid ? 0
            : *o.dem_vertical == VerticalDatum::kEgm96   ? 5773
                                                         : 3855;
  if (own >= 0 && given && *given != own)
    throw InputError(o.dem_path + ": the DEM's own vertical CRS is EPSG:" + std::to_string(own) +
                     " but --dem-vertical says " + vertical_datum_name(*o.dem_vertical));
  if (own < 0 && !given)
    throw InputError(o.dem_path +
                     ": the DEM does not say its vertical datum (no vertical CRS); give "
                     "--dem-vertical ellipsoid|egm96|egm2008 (most DEMs hold geoid heights)");
  const int code = own >= 0 ? own : *given;
  how = code == 0 ? "heights above the WGS-84 ellipsoid"
                  : "geoid heights, vertical CRS EPSG:" + std::to_string(code) + " (" +
                        (own >= 0 ? "the DEM's" : "--dem-vertical") + "), converted with PROJ";
  return code;
}

// Geoid undulation N (ellipsoidal minus orthometric height) at each (lat, lon), through PROJ
// with its grid for EPSG:4326 + vertical `code` -> EPSG:4979; refused without the grid.
class GeoidModel {
 public:
  GeoidModel(int code, const std::string& dem_path) {
    OGRSpatialReference src, dst;
    const std::string src_def = "EPSG:4326+" + std::to_string(code);
    if (src.SetFromUserInput(src_def.c_str()) != OGRERR_NONE ||
        dst.importFromEPSG(4979) != OGRERR_NONE)
      throw InputError(dem_path +
                       ": PROJ does not know the vertical CRS EPSG:" + std::to_string(code));
    src.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    dst.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    OGRCoordinateTransformationOptions opt;
    opt.SetBallparkAllowed(false);  // a missing grid must fail, not become a no-op
    CPLPushErrorHandler(CPLQuietErrorHandler);
    ct_.reset(OGRCreateCoordinateTransformation(&src, &dst, opt));
    CPLPopErrorHandler();
    const std::string missing = dem_path + ": no geoid grid for EPSG:" + std::to_string(code) +
                                " in PROJ's data (egm96: Debian's proj-data, egm96_15.gtx; "
                                "egm2008: install us_nga_egm08_25.tif in PROJ's data directory)";
    if (!ct_) throw InputError(missing);
    double lon = 10, lat = 45, h = 0;
    CPLPushErrorHandler(CPLQuietErrorHandler);
    const bool ok = ct_->Transform(1, &lon, &lat, &h) != 0;
    CPLPopErrorHandler();
    // The geoid is 30-50 m from the ellipsoid at 45 N 10 E: a zero shift means no grid was used.
    if (!ok || !(std::fabs(h) > 1.0)) throw InputError(missing);
  }
  double undulation_m(double lat, double lon) const {
    double x = lon, y = lat, h = 0;
    if (!ct_->Transform(1, &x, &y, &h)) return std::numeric_limits<double>::quiet_NaN();
    return h;
  }

 private:
  std::unique_ptr<OGRCoordinateTransformation> ct_;
};

struct GridRaster {
  std::uint32_t nx, ny;
  double x0, y0, cell;
};

// Warps band 1 of `src` onto the grid (rows north first, as GDAL stores them) as `type`.
template <class T>
std::vector<T> warp_to_grid(GDALDatasetH src, const std::string& src_wkt,
                            const std::string& dst_wkt, const GridRaster& g, GDALDataType type,
                            GDALResampleAlg alg, T dst_nodata, const std::string& path) {
  GDALDriverH mem = GDALGetDriverByName("MEM");
  Dataset dst(
      GDALCreate(mem, "", static_cast<int>(g.nx), static_cast<int>(g.ny), 1, type, nullptr));
  double gt[6] = {g.x0 - 0.5 * g.cell, g.cell, 0, g.y0 + (g.ny - 0.5) * g.cell, 0, -g.cell};
  GDALSetGeoTransform(dst.get(), gt);
  GDALSetProjection(dst.get(), dst_wkt.c_str());
  GDALRasterBandH db = GDALGetRasterBand(dst.get(), 1);
  GDALSetRasterNoDataValue(db, static_cast<double>(dst_nodata));
  GDALFillRaster(db, static_cast<double>(dst_nodata), 0);

  GDALWarpOptions* wo = GDALCreateWarpOptions();
  wo->hSrcDS = src;
  wo->hDstDS = dst.get();
  wo->nBandCount = 1;
  wo->panSrcBands = static_cast<int*>(CPLMalloc(sizeof(int)));
  wo->panDstBands = static_cast<int*>(CPLMalloc(sizeof(int)));
  wo->panSrcBands[0] = wo->panDstBands[0] = 1;
  wo->eResampleAlg = alg;
  int has_nodata = 0;
  const double src_nodata = GDALGetRasterNoDataValue(GDALGetRasterBand(src, 1), &has_nodata);
  if (has_nodata) {
    wo->padfSrcNoDataReal = static_cast<double*>(CPLMalloc(sizeof(double)));
    wo->padfSrcNoDataReal[0] = src_nodata;
  }
  wo->padfDstNoDataReal = static_cast<double*>(CPLMalloc(sizeof(double)));
  wo->padfDstNoDataReal[0] = static_cast<double>(dst_nodata);
  wo->papszWarpOptions = CSLSetNameValue(wo->papszWarpOptions, "INIT_DEST", "NO_DATA");
  char** topt = nullptr;
  topt = CSLSetNameValue(topt, "SRC_SRS", src_wkt.c_str());
  topt = CSLSetNameValue(topt, "DST_SRS", dst_wkt.c_str());
  wo->pTransformerArg = GDALCreateGenImgProjTransformer2(src, dst.get(), topt);
  CSLDestroy(topt);
  if (wo->pTransformerArg == nullptr) {
    GDALDestroyWarpOptions(wo);
    throw InputError(path +
                     ": GDAL cannot transform its CRS to the site grid: " + CPLGetLastErrorMsg());
  }
  wo->pfnTransformer = GDALGenImgProjTransform;
  GDALWarpOperation op;
  CPLErr err = op.Initialize(wo);
  if (err == CE_None)
    err = op.ChunkAndWarpImage(0, 0, static_cast<int>(g.nx), static_cast<int>(g.ny));
  GDALDestroyGenImgProjTransformer(wo->pTransformerArg);
  GDALDestroyWarpOptions(wo);
  if (err != CE_None) throw InputError(path + ": warping failed: " + CPLGetLastErrorMsg());
  std::vector<T> out(std::size_t{g.nx} * g.ny);
  if (GDALRasterIO(db, GF_Read, 0, 0, static_cast<int>(g.nx), static_cast<int>(g.ny), out.data(),
                   static_cast<int>(g.nx), static_cast<int>(g.ny), type, 0, 0) != CE_None)
    throw InputError(path + ": reading the warped raster failed");
  return out;
}

// Rows north-first (GDAL) to south-first (the site pack).
template <class T>
void flip_rows(std::vector<T>& v, std::uint32_t nx, std::uint32_t ny) {
  for (std::uint32_t j = 0; j < ny / 2; ++j)
    std::swap_ranges(v.begin() + static_cast<std::ptrdiff_t>(std::size_t{j} * nx),
                     v.begin() + static_cast<std::ptrdiff_t>(std::size_t{j + 1} * nx),
                     v.begin() + static_cast<std::ptrdiff_t>(std::size_t{ny - 1 - j} * nx));
}

// The DEM's finest pixel side in metres near (lat, lon).
double dem_resolution_m(GDALDatasetH d, const OGRSpatialReference& srs, double lat) {
  double gt[6];
  GDALGetGeoTransform(d, gt);
  const double px = std::hypot(gt[1], gt[4]), py = std::hypot(gt[2], gt[5]);
  if (srs.IsGeographic()) {
    const double s = std::sin(lat * kDeg);
    const double w = std::sqrt(1 - site::kWgs84E2 * s * s);
    const double m = site::kWgs84A_m * (1 - site::kWgs84E2) / (w * w * w), n = site::kWgs84A_m / w;
    return std::min(py * kDeg * m, px * kDeg * n * std::cos(lat * kDeg));
  }
  return std::min(px, py) * srs.GetLinearUnits();
}

// The DEM band's minimum (its own datum), for the --nav margin.
double dem_minimum(GDALDatasetH d) {
  double mm[2] = {0, 0};
  GDALComputeRasterMinMax(GDALGetRasterBand(d, 1), TRUE, mm);
  return mm[0];
}

double bilinear(const std::vector<float>& h, std::uint32_t nx, std::uint32_t ny, double p,
                double q) {
  if (!(p >= 0 && q >= 0 && p <= nx - 1.0 && q <= ny - 1.0))
    return std::numeric_limits<double>::quiet_NaN();
  const auto i = std::min(static_cast<std::uint32_t>(p), nx - 2),
             j = std::min(static_cast<std::uint32_t>(q), ny - 2);
  const double u = p - i, v = q - j;
  const std::size_t k = std::size_t{j} * nx + i;
  return (1 - u) * (1 - v) * static_cast<double>(h[k]) +
         u * (1 - v) * static_cast<double>(h[k + 1]) +
         (1 - u) * v * static_cast<double>(h[k + nx]) + u * v * static_cast<double>(h[k + nx + 1]);
}

}  // namespace

const char* vertical_datum_name(VerticalDatum d) {
  switch (d) {
    case VerticalDatum::kEllipsoid: return "ellipsoid";
    case VerticalDatum::kEgm96: return "egm96";
    case VerticalDatum::kEgm2008: return "egm2008";
  }
  return "?";
}

VerticalDatum parse_vertical_datum(const std::string& t) {
  if (t == "ellipsoid") return VerticalDatum::kEllipsoid;
  if (t == "egm96") return VerticalDatum::kEgm96;
  if (t == "egm2008") return VerticalDatum::kEgm2008;
  throw InputError("--dem-vertical: '" + t + "' is not one of ellipsoid, egm96, egm2008");
}

ClassMapping read_classes(const std::string& path) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot open the classes file");
  ClassMapping m;
  std::string line;
  std::size_t n = 0;
  bool header = false;
  std::map<long, std::size_t> seen;
  while (std::getline(f, line)) {
    ++n;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const auto fields = split_csv(t);
    const std::string where = path + ":" + std::to_string(n) + ": ";
    if (!header) {
      if (fields.size() != 2 || fields[0] != "code" || fields[1] != "material")
        throw InputError(where + "the header must be `code,material`");
      header = true;
      continue;
    }
    if (fields.size() != 2)
      throw InputError(where + "expected 2 fields (code,material), got " +
                       std::to_string(fields.size()));
    char* end = nullptr;
    const long code = std::strtol(fields[0].c_str(), &end, 10);
    if (fields[0].empty() || *end != '\0')
      throw InputError(where + "code '" + fields[0] + "' is not an integer");
    if (fields[1].empty())
      throw InputError(where + "empty material name (use `none` for no correction)");
    if (seen.count(code))
      throw InputError(where + "code " + fields[0] + " already mapped on line " +
                       std::to_string(seen[code]));
    seen[code] = n;
    int index = -1;
    if (fields[1] != "none") {
      auto it = std::find(m.names.begin(), m.names.end(), fields[1]);
      if (it == m.names.end()) {
        if (m.names.size() >= site::kMaxMaterials)
          throw InputError(where + "more than 254 materials");
        m.names.push_back(fields[1]);
        it = m.names.end() - 1;
      }
      index = static_cast<int>(it - m.names.begin());
    }
    m.codes.emplace_back(code, index);
  }
  if (!header) throw InputError(path + ": empty classes file (the header must be `code,material`)");
  return m;
}

std::array<double, 4> nav_area(const std::string& path, double ground_min_m) {
  std::ifstream f(path);
  if (!f) throw InputError(path + ": cannot open the navigation file");
  std::string line;
  std::size_t n = 0;
  int c_lat = -1, c_lon = -1, c_h = -1, c_kind = -1;
  double w = 1e9, s = 1e9, e = -1e9, north = -1e9, agl = 0;
  std::size_t used = 0;
  auto take = [&](double lat, double lon, double h) {
    w = std::min(w, lon), e = std::max(e, lon), s = std::min(s, lat), north = std::max(north, lat);
    agl = std::max(agl, h - ground_min_m);
    ++used;
  };
  while (std::getline(f, line)) {
    ++n;
    const std::string t = trim(line);
    if (t.empty() || t[0] == '#') continue;
    const std::string where = path + ":" + std::to_string(n) + ": ";
    if (c_lat < 0 && t.find("lat_deg") != std::string::npos) {  // a CSV header (lines CSV)
      const auto cols = split_csv(t);
      for (std::size_t k = 0; k < cols.size(); ++k) {
        if (cols[k] == "lat_deg") c_lat = static_cast<int>(k);
        if (cols[k] == "lon_deg") c_lon = static_cast<int>(k);
        if (cols[k] == "height_m") c_h = static_cast<int>(k);
        if (cols[k] == "kind") c_kind = static_cast<int>(k);
      }
      if (c_lon < 0 || c_h < 0) throw InputError(where + "header without lon_deg or height_m");
      continue;
    }
    if (c_lat >= 0) {
      const auto fields = split_csv(t);
      if (c_kind >= 0 && (static_cast<int>(fields.size()) <= c_kind ||
                          fields[static_cast<std::size_t>(c_kind)] != "line"))
        continue;
      const int need = std::max({c_lat, c_lon, c_h});
      if (static_cast<int>(fields.size()) <= need) throw InputError(where + "too few fields");
      try {
        take(std::stod(fields[static_cast<std::size_t>(c_lat)]),
             std::stod(fields[static_cast<std::size_t>(c_lon)]),
             std::stod(fields[static_cast<std::size_t>(c_h)]));
      } catch (const std::logic_error&) {
        throw InputError(where + "a position field is not a number");
      }
      continue;
    }
    fw::NavRecord r;
    fw::ErrorText why;
    if (fw::parse_nav_record(t, r, why) != fw::Status::kOk)
      throw InputError(where + "not a navigation record: " + std::string(why.c_str()));
    take(r.lat_deg, r.lon_deg, r.height_m);
  }
  if (used == 0) throw InputError(path + ": no navigation positions");
  const double margin_m = std::max(agl, 0.0);  // tan(45 deg) = 1
  const double lat_c = 0.5 * (s + north);
  const double dlat = margin_m / 111000.0, dlon = margin_m / (111000.0 * std::cos(lat_c * kDeg));
  return {w - dlon, s - dlat, e + dlon, north + dlat};
}

Vec3 horn_normal(const std::vector<float>& h, std::uint32_t nx, std::uint32_t ny, std::uint32_t i,
                 std::uint32_t j, double cell_m) {
  const double z0 = h[std::size_t{j} * nx + i];
  // z(di, dj): the neighbour, or the centre where it is missing (edge, hole).
  auto z = [&](int di, int dj) {
    const long a = static_cast<long>(i) + di, b = static_cast<long>(j) + dj;
    if (a < 0 || b < 0 || a >= static_cast<long>(nx) || b >= static_cast<long>(ny)) return z0;
    const double v = h[static_cast<std::size_t>(b) * nx + static_cast<std::size_t>(a)];
    return std::isnan(v) ? z0 : v;
  };
  // Horn (1981): 3x3 weights 1 2 1 (j grows north here).
  const double dzdx =
      ((z(1, 1) + 2 * z(1, 0) + z(1, -1)) - (z(-1, 1) + 2 * z(-1, 0) + z(-1, -1))) / (8 * cell_m);
  const double dzdy =
      ((z(-1, 1) + 2 * z(0, 1) + z(1, 1)) - (z(-1, -1) + 2 * z(0, -1) + z(1, -1))) / (8 * cell_m);
  const double len = std::sqrt(dzdx * dzdx + dzdy * dzdy + 1.0);
  return {-dzdx / len, -dzdy / len, 1.0 / len};
}

double sky_view_factor(const Vec3& n, const std::vector<double>& horizon_rad) {
  const std::size_t s = horizon_rad.size();
  const double dphi = 2 * kPi / static_cast<double>(s);
  double sum = 0;
  for (std::size_t k = 0; k < s; ++k) {
    const double phi = dphi * static_cast<double>(k);
    const double along = n[0] * std::sin(phi) + n[1] * std::cos(phi);  // horizontal normal . d
    // The sky is above the horizontal (below it lies ground, at a site's scale), above the
    // terrain's horizon and above the facet's own plane: the highest of the three.
    const double facet = std::atan2(-along, n[2]);
    const double terrain = std::isnan(horizon_rad[k]) ? 0.0 : std::max(horizon_rad[k], 0.0);
    const double hz = std::max(terrain, facet);
    // Integral over elevation e from hz to pi/2 of (n . d(e, phi)) cos e de.
    sum +=
        along * (kPi / 4 - hz / 2 - std::sin(2 * hz) / 4) + n[2] * std::cos(hz) * std::cos(hz) / 2;
  }
  return std::clamp(sum * dphi / kPi, 0.0, 1.0);
}

site::SiteContent build_site(const SiteBuildOptions& o, SiteBuildReport& report) {
  // Inputs first, the cheap checks before any long work.
  const ClassMapping classes = read_classes(o.classes_path);
  const Dataset dem = open_raster(o.dem_path, "DEM");
  const OGRSpatialReference dem_srs = raster_crs(dem.get(), o.dem_path, "DEM");
  std::string datum;
  const int vcode = vertical_epsg(dem_srs, o, datum);
  std::optional<GeoidModel> geoid;
  if (vcode != 0) geoid.emplace(vcode, o.dem_path);
  const Dataset map = open_raster(o.materials_path, "material map");
  const OGRSpatialReference map_srs = raster_crs(map.get(), o.materials_path, "material map");
  if (!GDALDataTypeIsInteger(GDALGetRasterDataType(GDALGetRasterBand(map.get(), 1))))
    throw InputError(o.materials_path + ": the material map must hold integer class codes");

  // The area and the grid.
  std::array<double, 4> box{};
  if (o.bbox) {
    box = *o.bbox;
  } else if (!o.nav_path.empty()) {
    box = nav_area(o.nav_path, dem_minimum(dem.get()));
  } else {
    throw InputError("give the area: --nav NAV.csv or --bbox W,S,E,N");
  }
  if (!(box[0] < box[2] && box[1] < box[3] && box[1] > -89 && box[3] < 89 && box[0] >= -180 &&
        box[2] <= 180))
    throw InputError("--bbox: W,S,E,N must satisfy W < E, S < N, |lat| < 89, |lon| <= 180");
  const double lat0 = 0.5 * (box[1] + box[3]), lon0 = 0.5 * (box[0] + box[2]);
  const site::LocalFrame frame(lat0, lon0);
  double xmin = 1e300, xmax = -1e300, ymin = 1e300, ymax = -1e300;
  for (int k = 0; k <= 64; ++k) {
    const double f = k / 64.0;
    for (const auto& ll : {std::array<double, 2>{box[1], box[0] + f * (box[2] - box[0])},
                           std::array<double, 2>{box[3], box[0] + f * (box[2] - box[0])},
                           std::array<double, 2>{box[1] + f * (box[3] - box[1]), box[0]},
                           std::array<double, 2>{box[1] + f * (box[3] - box[1]), box[2]}}) {
      const auto xy = frame.grid_of(ll[0], ll[1]);
      xmin = std::min(xmin, xy[0]), xmax = std::max(xmax, xy[0]);
      ymin = std::min(ymin, xy[1]), ymax = std::max(ymax, xy[1]);
    }
  }
  const double cell = o.cell_m > 0
                          ? o.cell_m
                          : std::round(dem_resolution_m(dem.get(), dem_srs, lat0) * 1000) / 1000;
  if (!(cell > 0))
    throw InputError(o.dem_path + ": cannot determine the DEM's resolution; give --cell-m");
  const double nxd = std::ceil((xmax - xmin) / cell) + 1, nyd = std::ceil((ymax - ymin) / cell) + 1;
  if (nxd > 200000 || nyd > 200000 || nxd * nyd > 4e9)
    throw InputError("the area is " + std::to_string(static_cast<long>(nxd)) + " x " +
                     std::to_string(static_cast<long>(nyd)) + " cells at " + std::to_string(cell) +
                     " m: too large (give a larger --cell-m)");
  site::SiteGrid g;
  g.lat0_deg = lat0;
  g.lon0_deg = lon0;
  g.cell_m = cell;
  g.nx = static_cast<std::uint32_t>(std::max(2.0, nxd));
  g.ny = static_cast<std::uint32_t>(std::max(2.0, nyd));
  g.x0_m = xmin;
  g.y0_m = ymin;
  g.sectors = o.sectors;
  g.tile_cells = site::kDefaultTileCells;
  while (std::uint64_t{g.tiles_x()} * g.tiles_y() > 4000) g.tile_cells *= 2;

  // Warp (GDAL rows north first -> the pack's south first).
  const std::string grid_wkt = ortho_wkt(lat0, lon0);
  OGRSpatialReference dem_h(dem_srs);
  if (dem_h.IsCompound() || dem_h.GetAxesCount() == 3) dem_h.DemoteTo2D(nullptr);
  if (dem_h.IsCompound()) dem_h.StripVertical();
  const GridRaster gr{g.nx, g.ny, g.x0_m, g.y0_m, g.cell_m};
  std::vector<float> h =
      warp_to_grid<float>(dem.get(), wkt_of(dem_h), grid_wkt, gr, GDT_Float32, GRA_Bilinear,
                          std::numeric_limits<float>::quiet_NaN(), o.dem_path);
  std::vector<std::int32_t> codes =
      warp_to_grid<std::int32_t>(map.get(), wkt_of(map_srs), grid_wkt, gr, GDT_Int32,
                                 GRA_NearestNeighbour, kClassNoData, o.materials_path);
  flip_rows(h, g.nx, g.ny);
  flip_rows(codes, g.nx, g.ny);

  // Classes: every code must be mapped.
  std::map<long, int> code_index(classes.codes.begin(), classes.codes.end());
  std::set<long> unmapped;
  site::SiteContent c;
  c.grid = g;
  const std::size_t n = g.cells();
  c.material.resize(n);
  report = SiteBuildReport{};
  report.material_cells.assign(classes.names.size() + 1, 0);
  for (std::size_t k = 0; k < n; ++k) {
    if (codes[k] == kClassNoData) {
      c.material[k] = site::kMaterialNone;
      ++report.no_class;
      continue;
    }
    const auto it = code_index.find(codes[k]);
    if (it == code_index.end()) {
      unmapped.insert(codes[k]);
      continue;
    }
    c.material[k] = it->second < 0 ? site::kMaterialNone : static_cast<std::uint8_t>(it->second);
  }
  if (!unmapped.empty()) {
    std::string list;
    std::size_t shown = 0;
    for (const long u : unmapped) {
      if (shown++ == 20) {
        list += ", ... (" + std::to_string(unmapped.size()) + " codes)";
        break;
      }
      list += (list.empty() ? "" : ", ") + std::to_string(u);
    }
    throw InputError(o.classes_path + ": code(s) of " + o.materials_path +
                     " not in the classes file: " + list);
  }
  for (std::size_t k = 0; k < n; ++k)
    ++report.material_cells[c.material[k] == site::kMaterialNone ? classes.names.size()
                                                                 : c.material[k]];

  // Heights above the ellipsoid (the geoid on every 8th cell, bilinear between: EGM96's
  // 15' grid is smooth on that scale).
  std::vector<double> lat(n), lon(n);
  for (std::uint32_t j = 0; j < g.ny; ++j)
    for (std::uint32_t i = 0; i < g.nx; ++i) {
      const auto ll = frame.geodetic_of_grid(g.x0_m + i * g.cell_m, g.y0_m + j * g.cell_m);
      lat[std::size_t{j} * g.nx + i] = ll[0];
      lon[std::size_t{j} * g.nx + i] = ll[1];
    }
  if (geoid) {
    const std::uint32_t step = 8, sx = (g.nx - 1) / step + 2, sy = (g.ny - 1) / step + 2;
    std::vector<float> und(std::size_t{sx} * sy);
    for (std::uint32_t b = 0; b < sy; ++b)
      for (std::uint32_t a = 0; a < sx; ++a) {
        const auto ll =
            frame.geodetic_of_grid(g.x0_m + a * step * g.cell_m, g.y0_m + b * step * g.cell_m);
        und[std::size_t{b} * sx + a] = static_cast<float>(geoid->undulation_m(ll[0], ll[1]));
      }
    for (std::uint32_t j = 0; j < g.ny; ++j)
      for (std::uint32_t i = 0; i < g.nx; ++i) {
        float& v = h[std::size_t{j} * g.nx + i];
        if (!std::isnan(v))
          v += static_cast<float>(bilinear(und, sx, sy, i / double(step), j / double(step)));
      }
  }
  for (const float v : h) report.holes += std::isnan(v) ? 1 : 0;
  c.height_m = h;

  // Normals, horizons, sky view.
  c.normal_enu.resize(3 * n);
  c.sky_view.resize(n);
  c.horizon_deg.resize(n * g.sectors);
  const double s0 = std::sin(lat0 * kDeg), w0 = std::sqrt(1 - site::kWgs84E2 * s0 * s0);
  const double radius_m = site::kWgs84A_m * std::sqrt(1 - site::kWgs84E2) / (w0 * w0);  // sqrt(M N)
  const double max_d =
      o.horizon_distance_m > 0 ? o.horizon_distance_m : std::hypot(g.nx, g.ny) * g.cell_m;
  Progress bar("site", g.ny, double(g.nx) * g.sectors, o.progress && stderr_is_terminal());
  // One row of normals, horizons and sky views (rows are independent: computed by workers).
  auto row = [&](std::uint32_t j, std::vector<double>& hz) {
    for (std::uint32_t i = 0; i < g.nx; ++i) {
      const std::size_t k = std::size_t{j} * g.nx + i;
      const double h0 = h[k];
      if (std::isnan(h0)) {
        c.normal_enu[3 * k + 2] = 1.0f;
        c.sky_view[k] = 0.0f;
        continue;
      }
      const double gamma = frame.convergence_rad(lat[k], lon[k]);
      const double cg = std::cos(gamma), sg = std::sin(gamma);
      const Vec3 ng = horn_normal(h, g.nx, g.ny, i, j, g.cell_m);
      // Grid axes -> local ENU: east = (cos g, -sin g), north = (sin g, cos g) in the grid.
      const Vec3 n_enu{ng[0] * cg - ng[1] * sg, ng[0] * sg + ng[1] * cg, ng[2]};
      for (int d = 0; d < 3; ++d)
        c.normal_enu[3 * k + static_cast<std::size_t>(d)] =
            static_cast<float>(n_enu[static_cast<std::size_t>(d)]);
      for (std::uint32_t sk = 0; sk < g.sectors; ++sk) {
        const double phi = 2 * kPi * sk / g.sectors;
        // Direction of azimuth phi (true north) in grid axes.
        const double dx = std::sin(phi) * cg + std::cos(phi) * sg,
                     dy = -std::sin(phi) * sg + std::cos(phi) * cg;
        // The largest tangent of the elevation (monotone in the angle: one atan at the end).
        double best_tan = -std::numeric_limits<double>::infinity();
        for (double d = g.cell_m; d <= max_d;) {
          const double p = i + d * dx / g.cell_m, q = j + d * dy / g.cell_m;
          if (!(p >= 0 && q >= 0 && p <= g.nx - 1.0 && q <= g.ny - 1.0)) break;  // left the grid
          const double hh = bilinear(h, g.nx, g.ny, p, q);
          if (!std::isnan(hh))
            best_tan = std::max(best_tan, (hh - h0 - d * d / (2 * radius_m)) / d);
          d = d < 8 * g.cell_m ? d + g.cell_m : d * 1.05;
        }
        const double best =
            std::isinf(best_tan) ? std::numeric_limits<double>::quiet_NaN() : std::atan(best_tan);
        hz[sk] = best;
        c.horizon_deg[k * g.sectors + sk] = static_cast<float>(best / kDeg);
      }
      c.sky_view[k] = static_cast<float>(sky_view_factor(n_enu, hz));
    }
    bar.advance(1);
  };
  std::atomic<std::uint32_t> next_row{0};
  auto worker = [&] {
    std::vector<double> hz(g.sectors);
    for (std::uint32_t j = next_row++; j < g.ny; j = next_row++) row(j, hz);
  };
  const unsigned n_threads = std::max(1u, std::min(8u, std::thread::hardware_concurrency()));
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < n_threads; ++t) pool.emplace_back(worker);
  worker();
  for (auto& t : pool) t.join();
  bar.finish();

  c.material_names = classes.names;
  {
    std::ifstream cf(o.classes_path);
    std::stringstream ss;
    ss << cf.rdbuf();
    c.classes_text = ss.str();
  }
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "format: brdf site pack %u\ntool: brdf site %s\ngrid: ellipsoidal orthographic "
                "about lat0 %.9f lon0 %.9f, "
                "%u x %u cells of %.3f m, tiles of %u, %u horizon sectors\n",
                site::kSiteVersion, o.tool_version.c_str(), lat0, lon0, g.nx, g.ny, g.cell_m,
                g.tile_cells, g.sectors);
  c.provenance = buf;
  std::snprintf(buf, sizeof buf,
                "dem: %s crc32 %08x\nmaterials: %s crc32 %08x\nclasses: %s crc32 %08x\n",
                o.dem_path.c_str(), file_crc(o.dem_path), o.materials_path.c_str(),
                file_crc(o.materials_path), o.classes_path.c_str(), file_crc(o.classes_path));
  c.provenance += buf;
  c.provenance += "vertical: " + datum + "\n";
  std::snprintf(buf, sizeof buf,
                "area: W %.9f S %.9f E %.9f N %.9f (%s)\nholes: %llu cells\nno class: %llu cells\n",
                box[0], box[1], box[2], box[3], o.bbox ? "--bbox" : ("--nav " + o.nav_path).c_str(),
                static_cast<unsigned long long>(report.holes),
                static_cast<unsigned long long>(report.no_class));
  c.provenance += buf;

  report.nx = g.nx;
  report.ny = g.ny;
  report.cell_m = g.cell_m;
  report.lat0_deg = lat0;
  report.lon0_deg = lon0;
  report.datum = datum;
  return c;
}

}  // namespace brdf::host
