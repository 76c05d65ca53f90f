#include "host/flight_inputs.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>

#include <cpl_error.h>
#include <gdal.h>

#include "firmware/drivers/error_text.h"
#include "firmware/drivers/nav_source.h"
#include "firmware/geometry/solar_ephemeris.h"
#include "host/cube_io.h"
#include "lut/io/csv.h"
#include "lut/util/input_error.h"

namespace brdf::host {
namespace {

std::vector<LineNav> from_lines_csv(const std::string& path) {
  const io::CsvTable t = io::read_csv(path);
  const std::size_t kind = t.require("kind"), time = t.require("t_utc_s"),
                    lat = t.require("lat_deg"), lon = t.require("lon_deg"),
                    h = t.require("height_m"), roll = t.require("roll_deg"),
                    pitch = t.require("pitch_deg"), yaw = t.require("yaw_deg");
  const auto tq = t.find("time_quality"), nq = t.find("nav_quality");
  std::vector<LineNav> out;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    if (t.rows[r][kind] != "line") continue;
    LineNav n;
    n.t_utc_s = t.number(r, time);
    n.lat_deg = t.number(r, lat);
    n.lon_deg = t.number(r, lon);
    n.height_m = t.number(r, h);
    n.roll_deg = t.number(r, roll);
    n.pitch_deg = t.number(r, pitch);
    n.yaw_deg = t.number(r, yaw);
    // The ranges of the navigation record format (firmware/drivers/nav_source.h), checked by the
    // firmware's own record parser: a row the board cannot have written is refused, not used.
    char record[256];
    std::snprintf(record, sizeof record, "%.17g,%.17g,%.17g,%.17g,%.17g,%.17g,%.17g", n.t_utc_s,
                  n.lat_deg, n.lon_deg, n.height_m, n.roll_deg, n.pitch_deg, n.yaw_deg);
    fw::NavRecord checked;
    fw::ErrorText why;
    if (fw::parse_nav_record(record, checked, why) != fw::Status::kOk)
      throw InputError(t.where(r) + ": " + why.c_str());
    if (tq) n.time_locked = t.rows[r][*tq] == "pps_locked";
    if (nq) n.nav_stale = t.rows[r][*nq] == "stale" || t.rows[r][*nq] == "none";
    out.push_back(n);
  }
  return out;
}

std::vector<fw::NavRecord> nav_records(const std::string& path) {
  std::ifstream in(path);
  if (!in)
    throw InputError(path + ": cannot open the navigation file (" + std::strerror(errno) + ")");
  std::vector<fw::NavRecord> out;
  std::string line;
  int line_no = 0;
  bool first_content = true;
  fw::ErrorText why;
  while (std::getline(in, line)) {
    ++line_no;
    fw::NavRecord r;
    const fw::Status s = fw::parse_nav_record(line, r, why);
    if (s == fw::Status::kWouldBlock) continue;  // blank or comment
    if (s != fw::Status::kOk) {
      if (first_content && line.rfind("t_utc_s", 0) == 0) {  // a column header line
        first_content = false;
        continue;
      }
      throw InputError(path + ":" + std::to_string(line_no) + ": " + why.c_str());
    }
    first_content = false;
    if (!out.empty() && !(r.t_utc_s > out.back().t_utc_s))
      throw InputError(path + ":" + std::to_string(line_no) + ": time " +
                       std::to_string(r.t_utc_s) + " s is not after the previous record's");
    out.push_back(r);
  }
  return out;
}

double wrap180(double d) {
  d = std::fmod(d + 180.0, 360.0);
  if (d < 0) d += 360.0;
  return d - 180.0;
}

LineNav blend(const fw::NavRecord& a, const fw::NavRecord& b, double t) {
  const double f = (t - a.t_utc_s) / (b.t_utc_s - a.t_utc_s);
  auto lerp = [f](double x, double y) { return x + f * (y - x); };
  LineNav n;
  n.t_utc_s = t;
  n.lat_deg = lerp(a.lat_deg, b.lat_deg);
  n.lon_deg = wrap180(a.lon_deg + f * wrap180(b.lon_deg - a.lon_deg));
  n.height_m = lerp(a.height_m, b.height_m);
  n.roll_deg = lerp(a.roll_deg, b.roll_deg);
  n.pitch_deg = lerp(a.pitch_deg, b.pitch_deg);
  // The shorter way round, then back into the record format's [-360, 360] (350 -> 10 passes
  // 360; the endpoints are inside it and the step is at most 180, so one turn is enough).
  n.yaw_deg = a.yaw_deg + f * wrap180(b.yaw_deg - a.yaw_deg);
  if (n.yaw_deg > 360.0) n.yaw_deg -= 360.0;
  if (n.yaw_deg < -360.0) n.yaw_deg += 360.0;
  return n;
}

}  // namespace

namespace {

std::string where_in(const EnviHeader& h, const char* key) {
  return h.path + ":" + std::to_string(h.line_of(key));
}

std::vector<double> header_numbers(const EnviHeader& h, const char* key, std::size_t n) {
  const auto v = h.field(key);
  if (!v)
    throw InputError(h.path + ": '" + key +
                     "' is missing (the header has other sensor model keys)");
  const std::vector<double> x = parse_number_list(*v, where_in(h, key));
  if (x.size() != n)
    throw InputError(where_in(h, key) + ": '" + key + "' has " + std::to_string(x.size()) +
                     " values, " + std::to_string(n) + " expected");
  for (double d : x)
    if (!std::isfinite(d)) throw InputError(where_in(h, key) + ": '" + key + "' is not finite");
  return x;
}

}  // namespace

std::optional<HeaderSensorModel> sensor_model_from_header(const EnviHeader& h) {
  const char* keys[] = {"sensor fov deg", "sensor boresight roll pitch yaw deg",
                        "sensor flip across track", "terrain slope aspect deg",
                        "ephemeris delta t s"};
  bool any = false;
  for (const char* k : keys) any = any || h.field(k).has_value();
  if (!any) return std::nullopt;
  HeaderSensorModel m;
  m.sensor.pixels = static_cast<std::uint32_t>(h.samples);
  m.sensor.fov_deg = header_numbers(h, keys[0], 1)[0];
  const std::vector<double> b = header_numbers(h, keys[1], 3);
  m.sensor.boresight_roll_deg = b[0];
  m.sensor.boresight_pitch_deg = b[1];
  m.sensor.boresight_yaw_deg = b[2];
  const double flip = header_numbers(h, keys[2], 1)[0];
  if (flip != 0 && flip != 1)
    throw InputError(where_in(h, keys[2]) + ": 'sensor flip across track' is 0 or 1, not " +
                     std::to_string(flip));
  m.sensor.flip_across_track = flip == 1;
  const std::vector<double> t = header_numbers(h, keys[3], 2);
  m.sensor.slope_deg = t[0];
  m.sensor.aspect_deg = t[1];
  m.delta_t_s = header_numbers(h, keys[4], 1)[0];
  return m;
}

std::string calibration_from_header(const EnviHeader& h) {
  const auto v = h.field("calibration file");
  if (!v) return "";
  std::string name = *v;
  while (!name.empty() && (name.front() == '{' || name.front() == ' ')) name.erase(0, 1);
  while (!name.empty() && (name.back() == '}' || name.back() == ' ')) name.pop_back();
  if (name.empty())
    throw InputError(where_in(h, "calibration file") + ": 'calibration file' is empty");
  const std::filesystem::path p(name);
  if (p.is_absolute()) return name;
  return (std::filesystem::path(h.path).parent_path() / p).string();
}

std::vector<LineNav> read_line_nav(const std::string& path, std::size_t cube_lines,
                                   const EnviHeader& cube_header, const std::string& cube_path) {
  std::string first;
  {
    std::ifstream in(path);
    if (!in)
      throw InputError(path + ": cannot open the navigation file (" + std::strerror(errno) + ")");
    while (std::getline(in, first))
      if (!first.empty() && first[0] != '#') break;
  }
  std::vector<LineNav> nav;
  if (first.rfind("kind,", 0) == 0) {
    nav = from_lines_csv(path);
    if (nav.size() < cube_lines)
      throw InputError(path + ": " + std::to_string(nav.size()) + " line rows for the " +
                       std::to_string(cube_lines) + " lines of " + cube_path + " (lines " +
                       std::to_string(nav.size()) + ".." + std::to_string(cube_lines - 1) +
                       " have no navigation)");
    nav.resize(cube_lines);
    return nav;
  }
  const std::vector<fw::NavRecord> rec = nav_records(path);
  const auto times_field = cube_header.field("line time utc");
  if (!times_field) {
    if (rec.size() < cube_lines)
      throw InputError(path + ": " + std::to_string(rec.size()) + " navigation records for the " +
                       std::to_string(cube_lines) + " lines of " + cube_path +
                       " (one record per line is needed when the cube header has no 'line time "
                       "utc'; lines " +
                       std::to_string(rec.size()) + ".." + std::to_string(cube_lines - 1) +
                       " have none)");
    for (std::size_t l = 0; l < cube_lines; ++l) {
      const fw::NavRecord& r = rec[l];
      nav.push_back({r.t_utc_s, r.lat_deg, r.lon_deg, r.height_m, r.roll_deg, r.pitch_deg,
                     r.yaw_deg, true, false});
    }
    return nav;
  }
  const std::vector<double> times = parse_number_list(
      *times_field, cube_header.path + ":" + std::to_string(cube_header.line_of("line time utc")));
  if (times.size() < cube_lines)
    throw InputError(cube_header.path + ": 'line time utc' lists " + std::to_string(times.size()) +
                     " times for " + std::to_string(cube_lines) + " lines");
  if (rec.size() < 2)
    throw InputError(path + ": " + std::to_string(rec.size()) +
                     " navigation records; interpolation at the line times needs at least 2");
  std::size_t k = 0;
  for (std::size_t l = 0; l < cube_lines; ++l) {
    const double t = times[l];
    if (t < rec.front().t_utc_s || t > rec.back().t_utc_s) {
      char buf[200];
      std::snprintf(buf, sizeof buf, "%.6f s, outside the records (%.6f .. %.6f s)", t,
                    rec.front().t_utc_s, rec.back().t_utc_s);
      throw InputError(path + ": no navigation for line " + std::to_string(l) + " of " + cube_path +
                       " at " + buf);
    }
    while (k + 2 < rec.size() && rec[k + 1].t_utc_s < t) ++k;
    nav.push_back(blend(rec[k], rec[k + 1], t));
  }
  return nav;
}

// ---------------------------------------------------------------------------------------------

AuxRaster::AuxRaster(const std::string& path, std::size_t samples, std::size_t lines,
                     const std::string& what) {
  const std::string hdr = header_path_for(path);
  header_ = read_envi_header(hdr);
  data_path_ = (hdr == path) ? data_path_for(hdr) : path;
  const EnviHeader& h = header_;
  std::error_code ec;
  const std::uint64_t have = std::filesystem::file_size(data_path_, ec);
  if (ec)
    throw InputError(data_path_ + ": cannot read the " + what + " raster (" + ec.message() + ")");
  if (have != h.header_offset + h.data_bytes())
    throw InputError(data_path_ + ": " + std::to_string(have) + " bytes, but " + hdr + " needs " +
                     std::to_string(h.header_offset + h.data_bytes()));
  if (h.samples != samples || h.lines < lines)
    throw InputError(data_path_ + ": the " + what + " raster is " + std::to_string(h.samples) +
                     " samples x " + std::to_string(h.lines) + " lines, the cube " +
                     std::to_string(samples) + " x " + std::to_string(lines));
  ensure_gdal_registered();
  CPLPushErrorHandler(CPLQuietErrorHandler);
  const char* drivers[] = {"ENVI", nullptr};
  dataset_ =
      GDALOpenEx(data_path_.c_str(), GDAL_OF_RASTER | GDAL_OF_READONLY, drivers, nullptr, nullptr);
  const std::string msg = CPLGetLastErrorMsg();
  CPLPopErrorHandler();
  if (!dataset_)
    throw InputError(data_path_ + ": GDAL cannot open the " + what + " raster: " + msg);
}

AuxRaster::~AuxRaster() {
  if (dataset_) GDALClose(static_cast<GDALDatasetH>(dataset_));
}

void AuxRaster::read_lines(std::size_t first, std::size_t count, std::vector<double>& out) {
  const std::size_t ns = header_.samples, nb = header_.bands;
  out.resize(count * ns * nb);
  if (count == 0) return;
  CPLPushErrorHandler(CPLQuietErrorHandler);
  const CPLErr e = GDALDatasetRasterIO(
      static_cast<GDALDatasetH>(dataset_), GF_Read, 0, static_cast<int>(first),
      static_cast<int>(ns), static_cast<int>(count), out.data(), static_cast<int>(ns),
      static_cast<int>(count), GDT_Float64, static_cast<int>(nb), nullptr,
      static_cast<int>(nb * sizeof(double)), static_cast<int>(ns * nb * sizeof(double)),
      static_cast<int>(sizeof(double)));
  const std::string msg = CPLGetLastErrorMsg();
  CPLPopErrorHandler();
  if (e != CE_None) throw InputError(data_path_ + ": reading lines failed: " + msg);
}

// ---------------------------------------------------------------------------------------------

namespace {
fw::SensorModelConfig flat_of(fw::SensorModelConfig c) {
  c.slope_deg = 0;
  c.aspect_deg = 0;
  return c;
}
}  // namespace

NavGeometry::NavGeometry(const fw::SensorModelConfig& sensor, double delta_t_s)
    : sensor_(sensor), flat_(flat_of(sensor)), delta_t_s_(delta_t_s) {}

void NavGeometry::line(const LineNav& nav, const double* normals_enu, double* wi,
                       double* ws) const {
  const fw::SunAngles sun =
      fw::sun_angles(nav.t_utc_s, nav.lat_deg, nav.lon_deg, nav.height_m, delta_t_s_);
  const fw::Attitude att{nav.roll_deg, nav.pitch_deg, nav.yaw_deg};
  const std::size_t n = sensor_.pixels();
  if (!normals_enu) {
    // Exactly the firmware's computation (pipeline.cpp: to_surface of the sun, view_vectors).
    const fw::Vec3d s = sensor_.to_surface({sun.east, sun.north, sun.up});
    sensor_.view_vectors(att, ws);
    for (std::size_t p = 0; p < n; ++p)
      for (int k = 0; k < 3; ++k)
        wi[3 * p + static_cast<std::size_t>(k)] = s[static_cast<std::size_t>(k)];
    return;
  }
  flat_.view_vectors(att, ws);  // ENU
  const double sun_enu[3] = {sun.east, sun.north, sun.up};
  for (std::size_t p = 0; p < n; ++p) {
    const FacetFrame f = FacetFrame::from_normal_enu(normals_enu + 3 * p);
    const double v[3] = {ws[3 * p], ws[3 * p + 1], ws[3 * p + 2]};
    f.to_surface(v, ws + 3 * p);
    f.to_surface(sun_enu, wi + 3 * p);
  }
}

void NavGeometry::line_enu(const LineNav& nav, double* ws_enu, double sun_enu[3]) const {
  const fw::SunAngles sun =
      fw::sun_angles(nav.t_utc_s, nav.lat_deg, nav.lon_deg, nav.height_m, delta_t_s_);
  flat_.view_vectors({nav.roll_deg, nav.pitch_deg, nav.yaw_deg}, ws_enu);
  sun_enu[0] = sun.east;
  sun_enu[1] = sun.north;
  sun_enu[2] = sun.up;
}

}  // namespace brdf::host
