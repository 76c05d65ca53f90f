#include "host/replay.h"

#include <algorithm>
#include <atomic>
#include <cfloat>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <memory>
#include <mutex>
#include <sstream>
#include <thread>

#include "firmware/pipeline/calibration.h"
#include "firmware/pipeline/pixel_flags.h"
#include "host/flight_inputs.h"
#include "host/pictures.h"
#include "host/progress.h"
#include "lut/format/lut_file.h"
#include "lut/line/line_correction.h"
#include "lut/line/site_line.h"
#include "lut/util/input_error.h"
#include "lut/runtime/kernel.h"

namespace brdf::host {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

std::string strip_braces(std::string v) {
  while (!v.empty() && (v.front() == '{' || v.front() == ' ')) v.erase(0, 1);
  while (!v.empty() && (v.back() == '}' || v.back() == ' ')) v.pop_back();
  return v;
}

const char* extension(Interleave i) {
  switch (i) {
    case Interleave::kBsq: return ".bsq";
    case Interleave::kBil: return ".bil";
    case Interleave::kBip: return ".bip";
  }
  return ".img";
}

std::uint32_t resolve_material(const std::string& wanted, const rt::CorrectionTable& table,
                               const EnviHeader& cube, std::string& note) {
  auto names = [&] {
    std::string s;
    for (std::size_t m = 0; m < table.materials.size(); ++m)
      s += (m ? ", " : "") + std::to_string(m) + " = " + table.materials[m].name;
    return s;
  };
  auto by_name = [&](const std::string& n) -> std::optional<std::uint32_t> {
    for (std::size_t m = 0; m < table.materials.size(); ++m)
      if (table.materials[m].name == n) return static_cast<std::uint32_t>(m);
    return std::nullopt;
  };
  if (!wanted.empty()) {
    if (auto m = by_name(wanted)) {
      note = "material '" + wanted + "' (--material)";
      return *m;
    }
    char* end = nullptr;
    const long i = std::strtol(wanted.c_str(), &end, 10);
    if (end != wanted.c_str() && *end == '\0' && i >= 0 &&
        static_cast<std::size_t>(i) < table.materials.size()) {
      note = "material " + wanted + " = '" + table.materials[static_cast<std::size_t>(i)].name +
             "' (--material)";
      return static_cast<std::uint32_t>(i);
    }
    throw InputError("--material '" + wanted + "' is not in the table (" + names() + ")");
  }
  if (auto f = cube.field("lut material")) {
    const std::string n = strip_braces(*f);
    if (auto m = by_name(n)) {
      note = "material '" + n + "' (the cube header's 'lut material')";
      return *m;
    }
    throw InputError(cube.path + ": 'lut material' = '" + n + "' is not in the table (" + names() +
                     ")");
  }
  if (table.materials.size() == 1) {
    note = "material '" + table.materials[0].name + "' (the table's only material)";
    return 0;
  }
  throw InputError("the table has " + std::to_string(table.materials.size()) + " materials (" +
                   names() + "): choose one with --material or give a --materials raster");
}

struct Candidate {
  double score = -1;
  std::size_t x = 0, line = 0;
  std::uint32_t material = 0;
  std::vector<double> bt_sensor, t_brdf, t_lamb;
};

// One worker's line buffers, per-line correction and counts.
struct ThreadState {
  std::vector<double> wi, ws, normals;
  std::unique_ptr<line::LineCorrector> line;
  line::SiteLine site_line;  // with a site pack
  line::SiteCounts site_counts;
  std::vector<double> ws_enu;
  std::uint64_t masked = 0, invalid = 0, saturated = 0, outside = 0, nonphysical = 0, glint = 0;
  std::array<std::uint64_t, 32> flag_counts{};
  std::vector<std::pair<std::pair<std::size_t, std::size_t>, std::string>> invalid_where;
  double kernel_s = 0;
  Candidate max_glint, max_delta;
  std::vector<Candidate> chosen;
};

struct Maps {
  std::size_t step = 1, rows = 0, samples = 0;
  std::vector<float> temperature, glint, delta;
  std::vector<std::uint8_t> mask;
};

}  // namespace

std::size_t map_step(std::size_t lines) { return std::max<std::size_t>(1, (lines + 1199) / 1200); }

MapStyle map_orientation(const ReplayStats& st, std::size_t line_step) {
  MapStyle s;
  s.line_step = line_step;
  s.sample0_right_wing = st.sample0_right_wing;
  s.heading_deg = st.heading_deg;
  return s;
}

namespace {

// The steps of a replay, in order: open the cube and a table that matches it, choose the
// materials, the geometry and the calibration, open the product writers, then per block read,
// correct (workers, line by line: geometry, the per-line correction, accounting) and write;
// finally merge the workers' counts and draw the pictures.

std::unique_ptr<CubeReader> open_cube(const ReplayInputs& in) {
  // A calibration file (given, or named by the header) converts counts instead of the
  // header's gain/offset.
  CubeReader::Options cube_options;
  cube_options.external_calibration =
      !in.calibration.empty() ||
      !calibration_from_header(read_envi_header(header_path_for(in.cube))).empty();
  return std::make_unique<CubeReader>(in.cube, cube_options);
}

// The table, validated completely before use (lut/runtime), with the cube's bands.
rt::CorrectionTable load_matching_table(const std::string& lut_path, const CubeReader& cube) {
  const EnviHeader& header = cube.header();
  const std::size_t nb = cube.bands();
  rt::CorrectionTable table = rt::load_table_file(lut_path);
  if (table.bands() != nb)
    throw InputError(lut_path + ": the table has " + std::to_string(table.bands()) + " bands, " +
                     cube.data_path() + " has " + std::to_string(nb));
  for (std::size_t b = 0; b < nb; ++b)
    if (std::abs(table.center_um[b] - header.wavelength_um[b]) > 1e-4 * table.center_um[b]) {
      char buf[160];
      std::snprintf(buf, sizeof buf,
                    "band %zu is centred at %.6f um in the cube, %.6f um in the table", b,
                    header.wavelength_um[b], table.center_um[b]);
      throw InputError(header.path + ": " + buf + " (" + lut_path + ")");
    }
  return table;
}

// Per-pixel materials from a raster, or one material for the whole cube.
struct MaterialSource {
  std::unique_ptr<AuxRaster> raster;
  std::uint32_t material = 0;
};

MaterialSource open_materials(const ReplayInputs& in, const rt::CorrectionTable& table,
                              const CubeReader& cube, std::size_t nl, ReplayStats& st) {
  MaterialSource m;
  if (!in.site.empty()) {
    // Each pixel's material is the site cell's (open_site, line by line).
    if (!in.materials.empty() || !in.material.empty())
      throw InputError("--site " + in.site +
                       " gives every pixel its material: --material and --materials do not apply");
    st.material_note = "per-pixel materials from the site pack " + in.site;
  } else if (!in.materials.empty()) {
    m.raster = std::make_unique<AuxRaster>(in.materials, cube.samples(), nl, "materials");
    if (m.raster->bands() != 1)
      throw InputError(m.raster->path() + ": a materials raster has 1 band, this one " +
                       std::to_string(m.raster->bands()));
    st.material_note = "per-pixel materials from " + m.raster->path();
  } else {
    m.material = resolve_material(in.material, table, cube.header(), st.material_note);
  }
  return m;
}

std::string describe_sensor(const fw::SensorModelConfig& m, double delta_t_s) {
  char buf[256];
  std::snprintf(buf, sizeof buf,
                "FOV %.9g deg, boresight %.9g/%.9g/%.9g deg, %sflipped, slope %.9g aspect %.9g "
                "deg, delta T %s",
                m.fov_deg, m.boresight_roll_deg, m.boresight_pitch_deg, m.boresight_yaw_deg,
                m.flip_across_track ? "" : "not ", m.slope_deg, m.aspect_deg,
                delta_t_s < 0 ? "built in" : (std::to_string(delta_t_s) + " s").c_str());
  return buf;
}

// Where each line's w_i and w_s come from: the firmware's geometry product, or the navigation
// through the sensor model (with optional per-pixel normals).
struct GeometrySource {
  std::unique_ptr<AuxRaster> geometry, normals;
  std::vector<LineNav> nav;
  fw::SensorModelConfig sensor;
  double delta_t_s = -1.0;
  std::unique_ptr<NavGeometry> nav_geometry;
  std::unique_ptr<site::SiteReader> site;
  std::unique_ptr<line::SiteLineGeometry> site_geometry;
};

void open_geometry_rasters(const ReplayInputs& in, std::size_t ns, std::size_t nl,
                           GeometrySource& g) {
  if (!in.geometry.empty()) {
    g.geometry = std::make_unique<AuxRaster>(in.geometry, ns, nl, "geometry");
    if (g.geometry->bands() != 6)
      throw InputError(g.geometry->path() +
                       ": a geometry raster has 6 bands (w_i x, y, z, w_s x, "
                       "y, z), this one " +
                       std::to_string(g.geometry->bands()));
  } else if (g.nav.empty()) {
    throw InputError("no geometry: give --nav (with the sensor model options) or --geometry");
  }
  if (!in.normals.empty()) {
    if (g.geometry) throw InputError("--normals applies to geometry from --nav, not to --geometry");
    g.normals = std::make_unique<AuxRaster>(in.normals, ns, nl, "normals");
    if (g.normals->bands() != 2 && g.normals->bands() != 3)
      throw InputError(g.normals->path() +
                       ": a normals raster has 3 bands (east, north, up) or 2 "
                       "(slope_deg, aspect_deg), this one " +
                       std::to_string(g.normals->bands()));
  }
}

// The sensor model: the cube header's unless the options are explicit (a difference is
// reported as a warning).
void choose_sensor_model(const ReplayInputs& in, const EnviHeader& header,
                         const std::optional<HeaderSensorModel>& declared, GeometrySource& g,
                         ReplayStats& st) {
  if (declared && !in.sensor_explicit) {
    g.sensor = declared->sensor;
    g.delta_t_s = declared->delta_t_s;
    st.geometry_note =
        "sensor model of the cube header (" + describe_sensor(g.sensor, g.delta_t_s) + ")";
  } else {
    st.geometry_note =
        "sensor model of the options (" + describe_sensor(g.sensor, g.delta_t_s) + ")";
    if (declared && describe_sensor(declared->sensor, declared->delta_t_s) !=
                        describe_sensor(g.sensor, g.delta_t_s))
      st.warnings.push_back(header.path + " declares the sensor model " +
                            describe_sensor(declared->sensor, declared->delta_t_s) +
                            "; the options' differs and is used");
  }
  try {
    g.nav_geometry = std::make_unique<NavGeometry>(g.sensor, g.delta_t_s);
  } catch (const std::invalid_argument& e) { throw InputError(header.path + ": " + e.what()); }
}

// The mean heading of the navigation (unset when the yaws cancel).
std::optional<double> mean_heading_deg(const std::vector<LineNav>& nav, std::size_t nl) {
  double e = 0, n = 0;
  for (std::size_t l = 0; l < nl; ++l) {
    e += std::sin(nav[l].yaw_deg * M_PI / 180.0);
    n += std::cos(nav[l].yaw_deg * M_PI / 180.0);
  }
  if (!(std::hypot(e, n) > 1e-9 * static_cast<double>(nl))) return std::nullopt;
  double h = std::atan2(e, n) * 180.0 / M_PI;
  if (h < 0) h += 360.0;
  return h;
}

GeometrySource open_geometry(const ReplayInputs& in, const CubeReader& cube, std::size_t nl,
                             ReplayStats& st) {
  const EnviHeader& header = cube.header();
  const std::size_t ns = cube.samples();
  GeometrySource g;
  if (!in.nav.empty()) g.nav = read_line_nav(in.nav, nl, header, cube.data_path());
  open_geometry_rasters(in, ns, nl, g);
  g.sensor = in.sensor;
  g.sensor.pixels = static_cast<std::uint32_t>(ns);
  g.delta_t_s = in.delta_t_s;
  const std::optional<HeaderSensorModel> declared = sensor_model_from_header(header);
  if (g.geometry)
    st.geometry_note = "geometry raster " + g.geometry->path();
  else
    choose_sensor_model(in, header, declared, g, st);
  st.sample0_right_wing = g.nav_geometry ? g.sensor.flip_across_track
                                         : (declared && declared->sensor.flip_across_track);
  if (!g.nav.empty()) st.heading_deg = mean_heading_deg(g.nav, nl);
  return g;
}

// The site pack: with navigation only (it replaces the sensor model's one facet and the
// normals raster); its materials resolved against the table's, or one line naming the missing.
void open_site(const ReplayInputs& in, const rt::CorrectionTable& table, std::size_t ns,
               GeometrySource& g, ReplayStats& st) {
  if (in.site.empty()) return;
  if (!g.nav_geometry || g.normals)
    throw InputError("--site " + in.site +
                     ": needs --nav (not --geometry) and takes the place of --normals");
  std::vector<std::string> names;
  for (const auto& m : table.materials) names.push_back(m.name);
  try {
    g.site = site::SiteReader::open(in.site, 16, true);
    g.site_geometry = std::make_unique<line::SiteLineGeometry>(*g.site, names, in.lut,
                                                               static_cast<std::uint32_t>(ns));
  } catch (const lut::FormatError& e) { throw InputError(e.what()); }
  st.geometry_note += "; every pixel georeferenced on the site pack " + in.site;
}

// Calibration of counts: the one given, else the one the header names (the firmware copies
// its calibration beside the products), else none (the header's gain/offset).
std::unique_ptr<fw::Calibration> open_calibration(const ReplayInputs& in, const CubeReader& cube,
                                                  ReplayStats& st) {
  const std::size_t ns = cube.samples(), nb = cube.bands();
  std::string cal_path = in.calibration;
  if (cal_path.empty() && cube.is_counts()) {
    cal_path = calibration_from_header(cube.header());
    if (!cal_path.empty())
      st.calibration_note = "calibration " + cal_path + " (the cube header's 'calibration file')";
  } else if (!cal_path.empty()) {
    st.calibration_note = "calibration " + cal_path + " (--calibration)";
  }
  if (cal_path.empty()) return nullptr;
  if (!cube.is_counts())
    throw InputError(cal_path + ": a calibration applies to counts; " + cube.data_path() +
                     " holds radiance");
  std::unique_ptr<fw::Calibration> calibration;
  try {
    calibration = std::make_unique<fw::Calibration>(fw::Calibration::read(cal_path));
  } catch (const std::exception& e) { throw InputError(e.what()); }
  if (calibration->pixels() != ns || calibration->bands() != nb)
    throw InputError(cal_path + ": calibration for " + std::to_string(calibration->pixels()) +
                     " pixels x " + std::to_string(calibration->bands()) + " bands, the cube is " +
                     std::to_string(ns) + " x " + std::to_string(nb));
  return calibration;
}

// Header fields every product carries: its sources and, with navigation, the sensor model.
std::vector<std::pair<std::string, std::string>> product_header_fields(const ReplayInputs& in,
                                                                       const CubeReader& cube,
                                                                       std::size_t nl,
                                                                       const GeometrySource& g,
                                                                       const ReplayStats& st) {
  std::vector<std::pair<std::string, std::string>> extra = {
      {"source cube", "{" + cube.data_path() + "}"},
      {"lut file", "{" + in.lut + "}"},
      {"replay material", "{" + st.material_note + "}"},
  };
  if (g.nav_geometry) {
    const fw::SensorModelConfig& sensor = g.sensor;
    char v[160];
    std::snprintf(v, sizeof v, "%.17g", sensor.fov_deg);
    extra.emplace_back("sensor fov deg", v);
    std::snprintf(v, sizeof v, "{%.17g, %.17g, %.17g}", sensor.boresight_roll_deg,
                  sensor.boresight_pitch_deg, sensor.boresight_yaw_deg);
    extra.emplace_back("sensor boresight roll pitch yaw deg", v);
    extra.emplace_back("sensor flip across track", sensor.flip_across_track ? "1" : "0");
    std::snprintf(v, sizeof v, "{%.17g, %.17g}", sensor.slope_deg, sensor.aspect_deg);
    extra.emplace_back("terrain slope aspect deg", v);
    std::snprintf(v, sizeof v, "%.17g", g.delta_t_s);
    extra.emplace_back("ephemeris delta t s", v);
  }
  for (const char* key : {"frame sequence", "line time utc", "time quality"})
    if (auto v = cube.header().field(key); v && nl == cube.lines()) extra.emplace_back(key, *v);
  return extra;
}

struct ProductDef {
  const char* name;
  const char* description;
  const char* units;
  EnviDataType type;
  bool spectral;
};
// The products of a replay, in the order write_block writes them.
enum ReplayProduct : std::size_t {
  kEmission,
  kTemperature,
  kGlint,
  kLambertianDelta,
  kGlintMask,
  kFlags,
  kReplayProductCount
};
const ProductDef kProductDefs[kReplayProductCount] = {
    {"emission", "surface-leaving emission", "W m-2 sr-1 um-1", EnviDataType::kF32, true},
    {"temperature", "surface temperature per band", "K", EnviDataType::kF32, true},
    {"glint", "solar glint fraction per band", "1", EnviDataType::kF32, true},
    {"lambertian_delta", "temperature of the Lambertian treatment minus BRDF-corrected", "K",
     EnviDataType::kF32, true},
    {"glint_mask", "glint mask (1 = glint above the table threshold)", "1", EnviDataType::kU8,
     false},
    {"flags", "pixel flags (docs/per-pixel-inputs.md: kernel, board and per-line bits)", "bits",
     EnviDataType::kU32, false},
};

RasterSpec product_spec(const ProductDef& d, RasterFormat fmt, const ReplayOptions& opt,
                        const std::string& base, std::size_t ns, std::size_t nl,
                        const rt::CorrectionTable& table,
                        const std::vector<std::pair<std::string, std::string>>& extra) {
  const std::size_t nb = table.bands();
  RasterSpec s;
  s.format = fmt;
  s.interleave = opt.interleave;
  s.path = base + d.name + (fmt == RasterFormat::kGeoTiff ? ".tif" : extension(opt.interleave));
  s.samples = ns;
  s.lines = nl;
  s.bands = d.spectral ? nb : 1;
  s.type = d.type;
  s.description = std::string(d.description) + " (brdf replay)";
  s.units = d.units;
  if (d.spectral) {
    s.wavelength_um = table.center_um;
    s.fwhm_um = table.fwhm_um;
    for (std::size_t b = 0; b < nb; ++b) {
      char n[64];
      std::snprintf(n, sizeof n, "%s %.4f um", d.name, table.center_um[b]);
      s.band_names.push_back(n);
    }
  } else {
    s.band_names = {d.name};
  }
  s.extra = extra;
  s.extra.emplace_back("product units", std::string("{") + d.units + "}");
  return s;
}

// Writers of every product in the chosen format, then (geotiff_too) their GeoTIFF copies.
std::vector<std::unique_ptr<RasterWriter>> open_product_writers(
    const ReplayOptions& opt, const std::string& base, std::size_t ns, std::size_t nl,
    const rt::CorrectionTable& table, const std::vector<std::pair<std::string, std::string>>& extra,
    ReplayStats& st) {
  std::vector<std::unique_ptr<RasterWriter>> writers;
  for (int copy = 0; copy < (opt.geotiff_too ? 2 : 1); ++copy) {
    const RasterFormat fmt = copy == 0 ? opt.format : RasterFormat::kGeoTiff;
    if (copy == 1 && opt.format == RasterFormat::kGeoTiff) break;
    for (const ProductDef& d : kProductDefs) {
      writers.push_back(
          std::make_unique<RasterWriter>(product_spec(d, fmt, opt, base, ns, nl, table, extra)));
      st.products.push_back(writers.back()->spec().path);
    }
  }
  return writers;
}

// With a site: PREFIX_igm (float64, lat_deg, lon_deg, height_m of each pixel's ground point,
// WGS-84 ellipsoidal; NaN off site and at DEM holes) and PREFIX_material (uint8, the table's
// material index; 255 = none, off site, no data), in the products' format and interleave.
std::vector<std::unique_ptr<RasterWriter>> open_site_writers(
    const ReplayOptions& opt, const std::string& base, std::size_t ns, std::size_t nl,
    const std::vector<std::pair<std::string, std::string>>& extra, ReplayStats& st) {
  std::vector<std::unique_ptr<RasterWriter>> writers;
  const auto spec = [&](const char* name, std::size_t bands, EnviDataType type,
                        const char* description, std::vector<std::string> names) {
    RasterSpec s;
    s.format = opt.format;
    s.interleave = opt.interleave;
    s.path =
        base + name + (opt.format == RasterFormat::kGeoTiff ? ".tif" : extension(opt.interleave));
    s.samples = ns;
    s.lines = nl;
    s.bands = bands;
    s.type = type;
    s.description = std::string(description) + " (brdf replay)";
    s.band_names = std::move(names);
    s.extra = extra;
    return s;
  };
  writers.push_back(std::make_unique<RasterWriter>(
      spec("igm", 3, EnviDataType::kF64,
           "ground point of each pixel (WGS-84, ellipsoidal height; NaN off site or no data)",
           {"lat_deg", "lon_deg", "height_m"})));
  writers.push_back(std::make_unique<RasterWriter>(
      spec("material", 1, EnviDataType::kU8,
           "material index of each pixel in the correction table (255 none, off site, no data)",
           {"material"})));
  for (const auto& w : writers) st.products.push_back(w->spec().path);
  return writers;
}

// Maps kept for pictures: every step-th line.
Maps allocate_maps(std::size_t ns, std::size_t nl, bool pictures) {
  Maps maps;
  maps.samples = ns;
  maps.step = map_step(nl);
  maps.rows = (nl + maps.step - 1) / maps.step;
  if (pictures) {
    maps.temperature.assign(maps.rows * ns, NAN);
    maps.glint.assign(maps.rows * ns, NAN);
    maps.delta.assign(maps.rows * ns, NAN);
    maps.mask.assign(maps.rows * ns, 0);
  }
  return maps;
}

// One block of lines, BIP (pixel x * bands + b of line l at (l * ns + x) * nb + b).
struct BlockBuffers {
  std::vector<float> rad, emission, temperature, glint, delta;
  std::vector<std::uint32_t> flags;
  std::vector<std::uint16_t> counts;
  std::vector<std::uint8_t> gmask;
  std::vector<std::uint32_t> mat;
  std::vector<double> geo, nrm, matraw;
  std::vector<float> cal_line;
  std::vector<double> igm;                  // with a site: 3 per pixel (lat, lon, height)
  std::vector<std::uint8_t> site_material;  // with a site: the table's index, 255 = none

  BlockBuffers(std::size_t block, std::size_t ns, std::size_t nb, std::uint32_t material,
               bool counts_in, bool site)
      : rad(block * ns * nb),
        emission(rad.size()),
        temperature(rad.size()),
        glint(rad.size()),
        delta(rad.size()),
        flags(block * ns),
        gmask(block * ns),
        mat(block * ns, material) {
    if (counts_in) {
      counts.resize(block * ns * nb);
      cal_line.resize(ns * nb);
    }
    if (site) {
      igm.resize(3 * block * ns);
      site_material.resize(block * ns);
    }
  }
};

// Everything a block's workers read: the run's inputs, fixed before the first block.
struct ReplayContext {
  const ReplayOptions& opt;
  LineObserver* observer;
  CubeReader& cube;
  const rt::Corrector& corrector;
  const MaterialSource& materials;
  const GeometrySource& geometry;
  const fw::Calibration* calibration;
  std::size_t ns, nb;
};

// Reads lines [first, first + count) into the block: radiance (counts through the calibration,
// which also flags saturated and bad elements), geometry, normals and material rasters.
void read_block(const ReplayContext& c, std::size_t first, std::size_t count, BlockBuffers& buf,
                ReplayStats& st) {
  const std::size_t ns = c.ns, nb = c.nb;
  std::fill(buf.flags.begin(), buf.flags.end(), 0u);
  std::span<float> rad_block(buf.rad.data(), count * ns * nb);
  if (c.calibration) {
    c.cube.read_counts_bil(first, count,
                           std::span<std::uint16_t>(buf.counts.data(), count * ns * nb));
    fw::CalibrationStats cs;
    for (std::size_t l = 0; l < count; ++l) {
      c.calibration->apply(buf.counts.data() + l * ns * nb, buf.cal_line.data(),
                           buf.flags.data() + l * ns, cs);
      for (std::size_t b = 0; b < nb; ++b)
        for (std::size_t x = 0; x < ns; ++x)
          rad_block[(l * ns + x) * nb + b] = buf.cal_line[b * ns + x];
    }
    st.saturated_samples += cs.saturated_samples;
  } else {
    st.saturated_samples += c.cube.read_lines(first, count, rad_block);
  }
  if (c.geometry.geometry) c.geometry.geometry->read_lines(first, count, buf.geo);
  if (c.geometry.normals) c.geometry.normals->read_lines(first, count, buf.nrm);
  if (c.materials.raster) {
    c.materials.raster->read_lines(first, count, buf.matraw);
    for (std::size_t i = 0; i < count * ns; ++i) {
      const double v = buf.matraw[i];
      buf.mat[i] =
          (v >= 0 && v < 65536 && v == std::floor(v)) ? static_cast<std::uint32_t>(v) : 0xFFFFFFFFu;
    }
  }
}

// The normals of line l of the block in ENU, from a 3-band (east, north, up) or a 2-band
// (slope_deg, aspect_deg as gdaldem writes them) raster.
void line_normals_enu(const AuxRaster& normals, const BlockBuffers& buf, std::size_t l,
                      std::size_t ns, double* out) {
  for (std::size_t x = 0; x < ns; ++x) {
    const double* v = &buf.nrm[(l * ns + x) * normals.bands()];
    if (normals.bands() == 3) {
      for (int k = 0; k < 3; ++k) out[3 * x + static_cast<std::size_t>(k)] = v[k];
    } else {
      // gdaldem slope/aspect: the facet faces the downslope azimuth A.
      const double s = v[0] * M_PI / 180.0, a = v[1] * M_PI / 180.0;
      const bool flat = !(v[1] >= 0);  // gdaldem writes -9999 aspect on flat ground
      out[3 * x] = flat ? 0.0 : std::sin(s) * std::sin(a);
      out[3 * x + 1] = flat ? 0.0 : std::sin(s) * std::cos(a);
      out[3 * x + 2] = flat ? 1.0 : std::cos(s);
    }
  }
}

// Over a site: every pixel georeferenced, w_i and w_s in its facet frame (ThreadState), its
// material, the off-site / no-data presets and the ground points of the igm and material
// products (line l of the block).
void site_line_geometry(const ReplayContext& c, BlockBuffers& buf, std::size_t l, std::size_t line,
                        ThreadState& t) {
  const std::size_t ns = c.ns;
  const LineNav& nav = c.geometry.nav[line];
  double sun_enu[3];
  c.geometry.nav_geometry->line_enu(nav, t.ws_enu.data(), sun_enu);
  c.geometry.site_geometry->georeference({nav.lat_deg, nav.lon_deg, nav.height_m}, t.ws_enu.data(),
                                         sun_enu, t.site_line, t.site_counts);
  std::copy(t.site_line.wi.begin(), t.site_line.wi.end(), t.wi.begin());
  std::copy(t.site_line.ws.begin(), t.site_line.ws.end(), t.ws.begin());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t x = 0; x < ns; ++x) {
    const std::size_t p = l * ns + x;
    buf.mat[p] = t.site_line.material[x];
    buf.flags[p] |= t.site_line.preset_flags[x];
    const site::GroundHit& hit = t.site_line.hits[x];
    const bool on = hit.status == site::HitStatus::kHit;
    buf.igm[3 * p] = on ? hit.geodetic.lat_deg : nan;
    buf.igm[3 * p + 1] = on ? hit.geodetic.lon_deg : nan;
    buf.igm[3 * p + 2] = on ? hit.geodetic.height_m : nan;
    buf.site_material[p] = t.site_line.material[x] == rt::kNoMaterial
                               ? site::kMaterialNone
                               : static_cast<std::uint8_t>(t.site_line.material[x]);
  }
}

// w_i and w_s of every pixel of line l of the block (line = first + l), in ThreadState.
void line_geometry(const ReplayContext& c, BlockBuffers& buf, std::size_t l, std::size_t line,
                   ThreadState& t) {
  const std::size_t ns = c.ns;
  if (c.geometry.geometry) {
    for (std::size_t x = 0; x < ns; ++x)
      for (std::size_t k = 0; k < 3; ++k) {
        t.wi[3 * x + k] = buf.geo[(l * ns + x) * 6 + k];
        t.ws[3 * x + k] = buf.geo[(l * ns + x) * 6 + 3 + k];
      }
    return;
  }
  if (c.geometry.site_geometry) {
    site_line_geometry(c, buf, l, line, t);
    return;
  }
  const double* n_enu = nullptr;
  if (c.geometry.normals) {
    line_normals_enu(*c.geometry.normals, buf, l, ns, t.normals.data());
    n_enu = t.normals.data();
  }
  c.geometry.nav_geometry->line(c.geometry.nav[line], n_enu, t.wi.data(), t.ws.data());
}

// The navigation's and the time's quality of the line as firmware flags.
std::uint32_t line_quality_flags(const GeometrySource& g, std::size_t line) {
  std::uint32_t line_flags = 0;
  if (!g.nav.empty()) {
    if (g.nav[line].nav_stale) line_flags |= fw::kFwNavStale;
    if (!g.nav[line].time_locked) line_flags |= fw::kFwTimeNotLocked;
  }
  return line_flags;
}

// The per-line correction (lut/line, the board's own) of line l of the block.
void correct_line(const ReplayContext& c, BlockBuffers& buf, std::size_t l, std::size_t line,
                  ThreadState& t) {
  const std::size_t ns = c.ns, n = ns * c.nb, p0 = l * ns, o0 = p0 * c.nb;
  line::LineInputs in;
  in.line_flags = line_quality_flags(c.geometry, line);
  in.radiance_W_m2_sr_um = std::span<const float>(&buf.rad[o0], n);
  in.layout = line::Layout::kPixelInterleaved;
  in.wi = t.wi.data();
  in.ws = t.ws.data();
  in.material = std::span<const std::uint32_t>(&buf.mat[p0], ns);
  if (c.geometry.site_geometry) in.sun_blocked = t.site_line.sun_blocked;
  t.line->correct(
      c.corrector, static_cast<std::uint32_t>(ns), in,
      {std::span<float>(&buf.emission[o0], n), std::span<float>(&buf.temperature[o0], n),
       std::span<float>(&buf.glint[o0], n), std::span<float>(&buf.delta[o0], n),
       std::span<std::uint32_t>(&buf.flags[p0], ns)});
}

// Input flags the radiance itself shows: +FLT_MAX (saturated counts) or NaN (a bad element).
std::uint32_t radiance_input_flags(const float* rad, std::size_t nb) {
  std::uint32_t f = 0;
  for (std::size_t b = 0; b < nb; ++b) {
    if (rad[b] == FLT_MAX)
      f |= fw::kFwSaturatedCounts;
    else if (std::isnan(rad[b]))
      f |= fw::kFwBadPixel;
  }
  return f;
}

// Why a pixel's input is invalid: its first bad band, else its unknown material.
std::string invalid_input_reason(const float* rad, std::size_t nb, std::uint32_t material) {
  for (std::size_t b = 0; b < nb; ++b)
    if (!(rad[b] >= 0) || !std::isfinite(rad[b])) {
      char buf[96];
      std::snprintf(buf, sizeof buf, "band %zu radiance %g", b, static_cast<double>(rad[b]));
      return buf;
    }
  return "material index " + std::to_string(material) + " unknown";
}

void count_flags(std::uint32_t fl, bool is_masked, ThreadState& t) {
  t.masked += is_masked;
  t.invalid += (fl & rt::kFlagInvalidInput) != 0;
  t.saturated += (fl & (std::uint32_t{rt::kFlagSaturated} | fw::kFwSaturatedCounts)) != 0;
  t.outside += (fl & rt::kFlagOutsideDomain) != 0;
  t.nonphysical += (fl & rt::kFlagNonPhysical) != 0;
  t.glint += (fl & rt::kFlagGlint) != 0;
  for (int k = 0; k < 32; ++k) t.flag_counts[static_cast<std::size_t>(k)] += (fl >> k) & 1u;
}

// Band summaries of one pixel for the maps and the spectrum choice.
struct PixelSummary {
  double tsum = 0, dsum = 0, gmax = -1;
  int tn = 0, dn = 0;
};

PixelSummary summarize_pixel(const BlockBuffers& buf, std::size_t o, std::size_t nb) {
  PixelSummary s;
  for (std::size_t b = 0; b < nb; ++b) {
    if (std::isfinite(buf.temperature[o + b])) {
      s.tsum += static_cast<double>(buf.temperature[o + b]);
      ++s.tn;
    }
    if (std::isfinite(buf.delta[o + b])) {
      s.dsum += static_cast<double>(buf.delta[o + b]);
      ++s.dn;
    }
    if (std::isfinite(buf.glint[o + b]))
      s.gmax = std::max(s.gmax, static_cast<double>(buf.glint[o + b]));
  }
  return s;
}

void map_pixel(const PixelSummary& s, std::uint32_t fl, std::size_t line, std::size_t x,
               std::size_t ns, Maps& maps) {
  // A Lambertian treatment outside the table voids only the difference map (its values are
  // NaN there); T_o and the glint fraction of the pixel are good.
  const bool map_masked = (fl & ((fw::kMaskingFlags & ~std::uint32_t{rt::kFlagLambertianRange}) |
                                 fw::kFwSaturatedCounts | fw::kFwBadPixel)) != 0;
  const std::size_t r = (line / maps.step) * ns + x;
  maps.temperature[r] = s.tn && !map_masked ? static_cast<float>(s.tsum / s.tn) : NAN;
  maps.delta[r] = s.dn && !map_masked ? static_cast<float>(s.dsum / s.dn) : NAN;
  maps.glint[r] = s.gmax >= 0 && !map_masked ? static_cast<float>(s.gmax) : NAN;
  maps.mask[r] = map_masked;
}

void capture_spectrum(const ReplayContext& c, const BlockBuffers& buf, std::size_t p,
                      std::size_t line, std::size_t x, double score, Candidate& cand) {
  const std::size_t nb = c.nb, o = p * nb;
  cand.score = score;
  cand.x = x;
  cand.line = line;
  cand.material = buf.mat[p];
  cand.bt_sensor.assign(nb, NAN);
  cand.t_brdf.assign(nb, NAN);
  cand.t_lamb.assign(nb, NAN);
  for (std::size_t b = 0; b < nb; ++b) {
    cand.bt_sensor[b] =
        c.corrector.brightness_temperature(static_cast<std::uint32_t>(b), buf.rad[o + b]);
    cand.t_brdf[b] = buf.temperature[o + b];
    cand.t_lamb[b] =
        static_cast<double>(buf.temperature[o + b]) + static_cast<double>(buf.delta[o + b]);
  }
}

// After the correction: input flags, the glint mask, counts, the
// maps and the spectrum candidates of line l of the block.
void account_line(const ReplayContext& c, BlockBuffers& buf, std::size_t l, std::size_t line,
                  Maps& maps, ThreadState& t) {
  const std::size_t ns = c.ns, nb = c.nb;
  for (std::size_t x = 0; x < ns; ++x) {
    const std::size_t p = l * ns + x, o = p * nb;
    std::uint32_t& fl = buf.flags[p];
    fl |= radiance_input_flags(&buf.rad[o], nb);
    buf.gmask[p] = (fl & rt::kFlagGlint) ? 1 : 0;
    const bool is_masked =
        (fl & (fw::kMaskingFlags | fw::kFwSaturatedCounts | fw::kFwBadPixel)) != 0;
    count_flags(fl, is_masked, t);
    if ((fl & rt::kFlagInvalidInput) && t.invalid_where.size() < 8)
      t.invalid_where.push_back({{line, x}, invalid_input_reason(&buf.rad[o], nb, buf.mat[p])});
    const PixelSummary s = summarize_pixel(buf, o, nb);
    if (c.opt.pictures && line % maps.step == 0) map_pixel(s, fl, line, x, ns, maps);
    if (!is_masked && s.tn == static_cast<int>(nb)) {
      if (s.gmax > t.max_glint.score) capture_spectrum(c, buf, p, line, x, s.gmax, t.max_glint);
      const double ad = s.dn ? std::abs(s.dsum / s.dn) : -1;
      if (ad > t.max_delta.score && buf.mat[p] != t.max_glint.material)
        capture_spectrum(c, buf, p, line, x, ad, t.max_delta);
    }
    for (Candidate& cand : t.chosen)
      if (cand.x == x && cand.line == line) capture_spectrum(c, buf, p, line, x, 0, cand);
  }
}

void observe_line(const ReplayContext& c, const BlockBuffers& buf, std::size_t l, std::size_t line,
                  const ThreadState& t, unsigned tid) {
  const std::size_t ns = c.ns, nb = c.nb;
  LineView v;
  v.line = line;
  v.samples = ns;
  v.bands = nb;
  v.radiance = &buf.rad[l * ns * nb];
  v.wi = t.wi.data();
  v.ws = t.ws.data();
  v.material = &buf.mat[l * ns];
  v.emission = &buf.emission[l * ns * nb];
  v.temperature = &buf.temperature[l * ns * nb];
  v.glint = &buf.glint[l * ns * nb];
  v.lambertian_delta = &buf.delta[l * ns * nb];
  v.flags = &buf.flags[l * ns];
  c.observer->on_line(v, tid);
}

// The block's lines shared among `threads` workers (one: in the calling thread).
void correct_block(const ReplayContext& c, std::size_t first, std::size_t count, BlockBuffers& buf,
                   Maps& maps, std::vector<ThreadState>& ts, Progress& progress) {
  std::atomic<std::size_t> next{0};
  auto work = [&](unsigned tid) {
    ThreadState& t = ts[tid];
    for (std::size_t l; (l = next.fetch_add(1)) < count;) {
      const std::size_t line = first + l;
      line_geometry(c, buf, l, line, t);
      const auto t_k = Clock::now();
      correct_line(c, buf, l, line, t);
      t.kernel_s += seconds_since(t_k);
      account_line(c, buf, l, line, maps, t);
      if (c.observer) observe_line(c, buf, l, line, t, tid);
      progress.advance(1);
    }
  };
  if (ts.size() == 1) {
    work(0);
  } else {
    std::vector<std::thread> pool;
    for (unsigned t = 0; t < ts.size(); ++t) pool.emplace_back(work, t);
    for (auto& th : pool) th.join();
  }
}

void write_block(std::vector<std::unique_ptr<RasterWriter>>& writers, std::size_t first,
                 std::size_t count, std::size_t ns, std::size_t nb, const BlockBuffers& buf) {
  const std::size_t n = count * ns * nb;
  for (std::size_t w = 0; w < writers.size(); ++w) {
    RasterWriter& wr = *writers[w];
    switch (static_cast<ReplayProduct>(w % kReplayProductCount)) {
      case kEmission:
        wr.write_lines(first, count, std::span<const float>(buf.emission.data(), n));
        break;
      case kTemperature:
        wr.write_lines(first, count, std::span<const float>(buf.temperature.data(), n));
        break;
      case kGlint: wr.write_lines(first, count, std::span<const float>(buf.glint.data(), n)); break;
      case kLambertianDelta:
        wr.write_lines(first, count, std::span<const float>(buf.delta.data(), n));
        break;
      case kGlintMask:
        wr.write_lines(first, count, std::span<const std::uint8_t>(buf.gmask.data(), count * ns));
        break;
      case kFlags:
        wr.write_lines(first, count, std::span<const std::uint32_t>(buf.flags.data(), count * ns));
        break;
      case kReplayProductCount: break;
    }
  }
}

std::vector<ThreadState> make_thread_states(unsigned threads, std::size_t ns, std::size_t nb,
                                            const ReplayOptions& opt, const GeometrySource& g) {
  std::vector<ThreadState> ts(threads);
  for (auto& t : ts) {
    if (g.site_geometry) {
      t.site_line = g.site_geometry->make_line();
      t.ws_enu.resize(3 * ns);
    }
    t.wi.resize(3 * ns);
    t.ws.resize(3 * ns);
    t.normals.resize(3 * ns);
    t.line = std::make_unique<line::LineCorrector>(static_cast<std::uint32_t>(ns),
                                                   static_cast<std::uint32_t>(nb));
    for (const auto& p : opt.spectrum_pixels) {
      Candidate c;
      c.x = p.first;
      c.line = p.second;
      c.score = -2;  // not seen yet
      t.chosen.push_back(c);
    }
  }
  return ts;
}

// The spectra the pictures show: the chosen pixels, else the largest glint and |delta|.
struct Spectra {
  Candidate max_glint, max_delta;
  std::vector<Candidate> chosen;
};

// Adds the workers' counts to the stats and picks the spectra.
Spectra merge_thread_states(const std::vector<ThreadState>& ts, std::size_t n_chosen,
                            ReplayStats& st) {
  std::vector<std::pair<std::pair<std::size_t, std::size_t>, std::string>> invalid_where;
  Spectra sp;
  sp.chosen.resize(n_chosen);
  for (const ThreadState& t : ts) {
    st.masked_pixels += t.masked;
    st.invalid_input_pixels += t.invalid;
    st.saturated_pixels += t.saturated;
    st.outside_domain_pixels += t.outside;
    st.nonphysical_pixels += t.nonphysical;
    st.glint_pixels += t.glint;
    for (std::size_t k = 0; k < 32; ++k) st.flag_counts[k] += t.flag_counts[k];
    st.seconds_kernel += t.kernel_s;
    st.site_hits += t.site_counts.hits;
    st.off_site_pixels += t.site_counts.off_site;
    st.no_data_pixels += t.site_counts.no_data;
    st.no_material_pixels += t.site_counts.no_material;
    st.shadowed_pixels += t.site_counts.shadowed;
    invalid_where.insert(invalid_where.end(), t.invalid_where.begin(), t.invalid_where.end());
    if (t.max_glint.score > sp.max_glint.score) sp.max_glint = t.max_glint;
    for (std::size_t i = 0; i < sp.chosen.size(); ++i)
      if (t.chosen[i].score > sp.chosen[i].score) sp.chosen[i] = t.chosen[i];
  }
  for (const ThreadState& t : ts)
    if (t.max_delta.score > sp.max_delta.score && t.max_delta.material != sp.max_glint.material)
      sp.max_delta = t.max_delta;
  std::sort(invalid_where.begin(), invalid_where.end());
  for (std::size_t i = 0; i < invalid_where.size() && i < 5; ++i)
    st.first_invalid.push_back("line " + std::to_string(invalid_where[i].first.first) + " sample " +
                               std::to_string(invalid_where[i].first.second) + ": " +
                               invalid_where[i].second);
  return sp;
}

void draw_map_pictures(const std::string& base, const Maps& maps, std::size_t ns, ReplayStats& st) {
  const MapStyle oriented = map_orientation(st, maps.step);
  MapStyle s = oriented;
  s.title = "Surface temperature T_o (band mean), BRDF-corrected";
  s.units = "K";
  st.pictures.push_back(base + "temperature.png");
  write_map_png(st.pictures.back(), maps.temperature, maps.rows, ns, s, &maps.mask);
  s = oriented;
  s.title = "Solar glint fraction tau L_S / L_p (band maximum)";
  s.units = "1 (fraction)";
  s.scale = ColorScale::kMagma;
  s.lo = 0.0;
  st.pictures.push_back(base + "glint.png");
  write_map_png(st.pictures.back(), maps.glint, maps.rows, ns, s, &maps.mask);
  s = oriented;
  s.title = "Lambertian minus BRDF-corrected temperature (band mean)";
  s.units = "K";
  s.scale = ColorScale::kDiverging;
  st.pictures.push_back(base + "lambertian_delta.png");
  write_map_png(st.pictures.back(), maps.delta, maps.rows, ns, s, &maps.mask);
}

void draw_spectrum_pictures(const std::string& base, const ReplayOptions& opt, const Spectra& sp,
                            const rt::CorrectionTable& table, ReplayStats& st) {
  std::vector<Candidate> spectra;
  if (!opt.spectrum_pixels.empty()) {
    for (std::size_t i = 0; i < sp.chosen.size(); ++i) {
      if (sp.chosen[i].score < -1)
        st.warnings.push_back("spectrum pixel (" + std::to_string(opt.spectrum_pixels[i].first) +
                              ", " + std::to_string(opt.spectrum_pixels[i].second) +
                              ") is outside the replayed lines");
      else
        spectra.push_back(sp.chosen[i]);
    }
  } else {
    if (sp.max_glint.score >= 0) spectra.push_back(sp.max_glint);
    if (sp.max_delta.score >= 0) spectra.push_back(sp.max_delta);
  }
  for (const Candidate& c : spectra) {
    SpectrumPlot plot;
    const std::string mname =
        c.material < table.materials.size() ? table.materials[c.material].name : "?";
    char title[200];
    std::snprintf(title, sizeof title, "Pixel (sample %zu, line %zu), %s", c.x, c.line,
                  mname.c_str());
    plot.title = title;
    plot.y_label = "temperature (K)";
    plot.wavelength_um = table.center_um;
    plot.series.push_back({"at-sensor brightness T", c.bt_sensor, 2, 5});
    plot.series.push_back({"T_o, BRDF-corrected", c.t_brdf, 0, 0});
    plot.series.push_back({"T_o, Lambertian assumption", c.t_lamb, 1, 1});
    const std::string path =
        base + "spectrum_s" + std::to_string(c.x) + "_l" + std::to_string(c.line) + ".png";
    write_spectrum_png(path, plot);
    st.pictures.push_back(path);
    st.spectrum_pixels.push_back({c.x, c.line});
  }
}

unsigned worker_count(const ReplayOptions& opt) {
  unsigned threads = opt.threads ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
  return static_cast<unsigned>(
      std::min<std::size_t>(threads, std::max<std::size_t>(1, opt.block_lines)));
}

}  // namespace

ReplayStats replay(const ReplayInputs& in, const ReplayOptions& opt, LineObserver* observer) {
  const auto t_start = Clock::now();
  ReplayStats st;
  const std::unique_ptr<CubeReader> cube = open_cube(in);
  const std::size_t ns = cube->samples(), nb = cube->bands();
  const std::size_t nl = opt.max_lines ? std::min(opt.max_lines, cube->lines()) : cube->lines();
  st.lines = nl;
  st.samples = ns;
  st.bands = nb;
  st.pixels = std::uint64_t{nl} * ns;

  const rt::CorrectionTable table = load_matching_table(in.lut, *cube);
  const rt::Corrector corrector(table);
  for (const auto& m : table.materials) st.material_names.push_back(m.name);
  const MaterialSource materials = open_materials(in, table, *cube, nl, st);
  GeometrySource geometry = open_geometry(in, *cube, nl, st);
  const std::unique_ptr<fw::Calibration> calibration = open_calibration(in, *cube, st);

  std::filesystem::create_directories(opt.out_dir);
  const std::string base = (std::filesystem::path(opt.out_dir) / opt.prefix).string() + "_";
  std::vector<std::unique_ptr<RasterWriter>> writers = open_product_writers(
      opt, base, ns, nl, table, product_header_fields(in, *cube, nl, geometry, st), st);
  Maps maps = allocate_maps(ns, nl, opt.pictures);
  open_site(in, table, ns, geometry, st);
  std::vector<std::unique_ptr<RasterWriter>> site_writers;
  if (geometry.site_geometry)
    site_writers = open_site_writers(opt, base, ns, nl,
                                     product_header_fields(in, *cube, nl, geometry, st), st);

  const unsigned threads = worker_count(opt);
  st.threads = threads;
  if (observer) observer->start(threads, table);
  std::vector<ThreadState> ts = make_thread_states(threads, ns, nb, opt, geometry);
  const ReplayContext context{opt,      observer,          *cube, corrector, materials,
                              geometry, calibration.get(), ns,    nb};
  const std::size_t block = std::max<std::size_t>(1, opt.block_lines);
  BlockBuffers buf(block, ns, nb, materials.material, calibration != nullptr,
                   geometry.site_geometry != nullptr);
  Progress progress(opt.label, nl, static_cast<double>(ns * nb),
                    opt.progress && stderr_is_terminal());
  for (std::size_t first = 0; first < nl; first += block) {
    const std::size_t count = std::min(block, nl - first);
    const auto t_read = Clock::now();
    read_block(context, first, count, buf, st);
    st.seconds_read += seconds_since(t_read);
    correct_block(context, first, count, buf, maps, ts, progress);
    const auto t_write = Clock::now();
    write_block(writers, first, count, ns, nb, buf);
    if (!site_writers.empty()) {
      site_writers[0]->write_lines(first, count,
                                   std::span<const double>(buf.igm.data(), 3 * count * ns));
      site_writers[1]->write_lines(
          first, count, std::span<const std::uint8_t>(buf.site_material.data(), count * ns));
    }
    st.seconds_write += seconds_since(t_write);
  }
  progress.finish();
  for (auto& w : writers) w->close();
  for (auto& w : site_writers) w->close();

  const Spectra spectra = merge_thread_states(ts, opt.spectrum_pixels.size(), st);
  if (opt.pictures) {
    draw_map_pictures(base, maps, ns, st);
    draw_spectrum_pictures(base, opt, spectra, table, st);
  }
  st.seconds_total = seconds_since(t_start);
  const double samples = static_cast<double>(st.pixels) * static_cast<double>(nb);
  st.kernel_samples_per_s = st.seconds_kernel > 0 ? samples / st.seconds_kernel : 0;
  st.total_samples_per_s = st.seconds_total > 0 ? samples / st.seconds_total : 0;
  return st;
}

ProductComparison compare_products(const std::string& ours, const std::string& theirs) {
  ProductComparison c;
  const EnviHeader a = read_envi_header(header_path_for(ours));
  const EnviHeader b = read_envi_header(header_path_for(theirs));
  c.ours = header_path_for(ours) == ours ? data_path_for(a.path) : ours;
  c.theirs = header_path_for(theirs) == theirs ? data_path_for(b.path) : theirs;
  if (a.samples != b.samples || a.lines != b.lines || a.bands != b.bands ||
      a.data_type != b.data_type || a.interleave != b.interleave || a.byte_order != b.byte_order)
    throw InputError(c.ours + " and " + c.theirs + " differ in shape, type or interleave");
  std::ifstream fa(c.ours, std::ios::binary), fb(c.theirs, std::ios::binary);
  if (!fa || !fb) throw InputError("cannot open " + c.ours + " or " + c.theirs);
  fa.seekg(static_cast<std::streamoff>(a.header_offset));
  fb.seekg(static_cast<std::streamoff>(b.header_offset));
  const std::size_t size = a.sample_bytes();
  const std::uint64_t total = std::uint64_t{a.samples} * a.lines * a.bands;
  c.samples = total;
  std::vector<char> ba(1 << 20), bb(1 << 20);
  std::uint64_t index = 0;
  while (index < total) {
    const std::size_t n =
        static_cast<std::size_t>(std::min<std::uint64_t>(ba.size() / size, total - index));
    fa.read(ba.data(), static_cast<std::streamsize>(n * size));
    fb.read(bb.data(), static_cast<std::streamsize>(n * size));
    if (!fa || !fb) throw InputError("short read comparing " + c.ours + " and " + c.theirs);
    for (std::size_t i = 0; i < n; ++i) {
      if (std::memcmp(&ba[i * size], &bb[i * size], size) == 0) continue;
      if (c.differing++ == 0) {
        const std::uint64_t k = index + i;
        std::uint64_t line = 0, band = 0, x = 0;
        switch (a.interleave) {
          case Interleave::kBil:
            line = k / (a.samples * a.bands);
            band = (k / a.samples) % a.bands;
            x = k % a.samples;
            break;
          case Interleave::kBip:
            line = k / (a.samples * a.bands);
            x = (k / a.bands) % a.samples;
            band = k % a.bands;
            break;
          case Interleave::kBsq:
            band = k / (a.samples * a.lines);
            line = (k / a.samples) % a.lines;
            x = k % a.samples;
            break;
        }
        std::ostringstream os;
        os << "line " << line << " band " << band << " sample " << x;
        if (a.data_type == EnviDataType::kF32) {
          float va, vb;
          std::memcpy(&va, &ba[i * size], 4);
          std::memcpy(&vb, &bb[i * size], 4);
          os.precision(9);
          os << ": ours " << va << ", theirs " << vb;
        }
        c.first_difference = os.str();
      }
    }
    index += n;
  }
  return c;
}

std::string format_replay_summary(const ReplayStats& s) {
  std::ostringstream o;
  char buf[256];
  std::snprintf(buf, sizeof buf, "replayed %zu lines x %zu samples x %zu bands (%s)\n", s.lines,
                s.samples, s.bands, s.material_note.c_str());
  o << buf;
  if (!s.geometry_note.empty()) o << "geometry: " << s.geometry_note << "\n";
  if (!s.calibration_note.empty()) o << "counts: " << s.calibration_note << "\n";
  std::snprintf(buf, sizeof buf,
                "kernel: %.1f M pixel-band samples/s per core (%u threads); end to end %.1f M "
                "samples/s, %.2f s (read %.2f s, write %.2f s)\n",
                s.kernel_samples_per_s * 1e-6, s.threads, s.total_samples_per_s * 1e-6,
                s.seconds_total, s.seconds_read, s.seconds_write);
  o << buf;
  std::snprintf(buf, sizeof buf,
                "pixels: %llu, masked %llu (invalid input %llu, saturated %llu, outside the table "
                "domain %llu, non-physical %llu), glint %llu\n",
                static_cast<unsigned long long>(s.pixels),
                static_cast<unsigned long long>(s.masked_pixels),
                static_cast<unsigned long long>(s.invalid_input_pixels),
                static_cast<unsigned long long>(s.saturated_pixels),
                static_cast<unsigned long long>(s.outside_domain_pixels),
                static_cast<unsigned long long>(s.nonphysical_pixels),
                static_cast<unsigned long long>(s.glint_pixels));
  o << buf;
  if (s.site_hits + s.off_site_pixels + s.no_data_pixels > 0) {
    std::snprintf(buf, sizeof buf,
                  "site: %llu pixels on the terrain (material none %llu, terrain shadow %llu), "
                  "off site %llu, DEM hole %llu\n",
                  static_cast<unsigned long long>(s.site_hits),
                  static_cast<unsigned long long>(s.no_material_pixels),
                  static_cast<unsigned long long>(s.shadowed_pixels),
                  static_cast<unsigned long long>(s.off_site_pixels),
                  static_cast<unsigned long long>(s.no_data_pixels));
    o << buf;
  }
  for (const auto& w : s.first_invalid) o << "  masked (invalid input): " << w << "\n";
  for (const auto& w : s.warnings) o << "warning: " << w << "\n";
  for (const auto& p : s.products) o << "product: " << p << "\n";
  for (const auto& p : s.pictures) o << "picture: " << p << "\n";
  return o.str();
}

}  // namespace brdf::host
