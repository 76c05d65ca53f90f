#pragma once
// What a replay needs besides the cube: navigation per line, per-pixel geometry, surface
// normals and materials.
//
// Navigation files (one of):
//   * the firmware's per-line CSV (PREFIX_NNNN_lines.csv, firmware/drivers/envi_sink.h): rows of
//     kind "line" are the cube's lines in order (marker rows are skipped); columns t_utc_s,
//     lat_deg, lon_deg, height_m, roll_deg, pitch_deg, yaw_deg, time_quality, nav_quality;
//   * navigation records in the firmware's record format (firmware/drivers/nav_source.h:
//     t_utc_s,lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg, one per line, '#' comments),
//     either exactly one record per cube line, or at any rate when the cube header carries
//     "line time utc" (the firmware writes it), in which case each line's values are linearly
//     interpolated at its time (yaw and longitude along the shorter arc).
// A file with fewer lines than the cube, or whose records do not cover a line's time, is refused
// with the file, the cube line and the time that is missing.
//
// Geometry per pixel (unit vectors in the local surface frame, z = the facet normal, as the
// kernel takes them): either the firmware's "geometry" product (6 float64 bands w_i x,y,z and
// w_s x,y,z), which reproduces the board's inputs bit for bit, or computed from navigation:
// the firmware's own sensor model (firmware/geometry/sensor_model.h) for w_s and its solar
// ephemeris (firmware/geometry/solar_ephemeris.h) for w_i, so that replay and board agree.
// Normals raster (optional, one value per cube pixel): 3 bands (east, north, up components of
// the normal, normalized here) or 2 bands (slope_deg, aspect_deg: what `gdaldem slope` and
// `gdaldem aspect` make of a DEM; aspect = the downslope azimuth, clockwise from north). The
// facet frame of a pixel follows the sensor model: x = east projected on the facet.
// Materials raster (optional): 1 integer band, the material index of each pixel in the table;
// an index outside the table gives the kernel's "unknown material" (a masked pixel).
//
// The firmware writes the settings its geometry depends on into every product header
// (firmware/pipeline/pipeline.cpp, round-trip exact numbers), so that a replay from the
// products alone rebuilds the board's w_i and w_s bit for bit:
//   sensor fov deg = F                                full across-track FOV
//   sensor boresight roll pitch yaw deg = {r, p, y}   sensor -> body misalignment
//   sensor flip across track = 0 | 1
//   terrain slope aspect deg = {s, a}                 the facet (0, 0: flat)
//   ephemeris delta t s = D                           TT - UT1 (< 0: the built-in value)
//   calibration file = {NAME}                         the calibration, beside the header
// (the pixel count is the header's samples; the attitude convention is the nav record's).
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "firmware/geometry/sensor_model.h"
#include "lut/line/facet_frame.h"
#include "host/envi_header.h"

namespace brdf::host {

struct LineNav {
  double t_utc_s = 0;
  double lat_deg = 0, lon_deg = 0, height_m = 0;
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  bool time_locked = true;  // firmware CSV: time_quality == pps_locked
  bool nav_stale = false;   // firmware CSV: nav_quality stale or none
};

// The sensor model a firmware product header declares (see above), or nullopt when the header
// has none of its keys. Throws InputError "HEADER:LINE: ..." for a malformed or partial
// set of keys.
struct HeaderSensorModel {
  fw::SensorModelConfig sensor;  // pixels = the header's samples
  double delta_t_s = -1.0;
};
std::optional<HeaderSensorModel> sensor_model_from_header(const EnviHeader& header);
// The calibration file a product header names (its path resolved beside the header), or "".
std::string calibration_from_header(const EnviHeader& header);

// One LineNav per cube line (see above). Throws InputError.
std::vector<LineNav> read_line_nav(const std::string& path, std::size_t cube_lines,
                                   const EnviHeader& cube_header, const std::string& cube_path);

// An auxiliary raster on the cube's pixel grid (geometry, normals, materials) read through GDAL
// as float64, BIP per line. Checked like the cube: header, size, and samples/lines equal to the
// cube's.
class AuxRaster {
 public:
  AuxRaster(const std::string& path, std::size_t samples, std::size_t lines,
            const std::string& what);
  ~AuxRaster();
  AuxRaster(const AuxRaster&) = delete;
  AuxRaster& operator=(const AuxRaster&) = delete;
  std::size_t bands() const { return header_.bands; }
  const EnviHeader& header() const { return header_; }
  const std::string& path() const { return data_path_; }
  void read_lines(std::size_t first, std::size_t count, std::vector<double>& out);

 private:
  EnviHeader header_;
  std::string data_path_;
  void* dataset_ = nullptr;
};

// The local facet frame of a normal given in ENU (the sensor model's convention): one
// implementation with the site's cells (lut/line/facet_frame.h).
using line::FacetFrame;

// Computes w_i and w_s of every pixel of a line from navigation.
class NavGeometry {
 public:
  NavGeometry(const fw::SensorModelConfig& sensor, double delta_t_s);
  std::size_t pixels() const { return sensor_.pixels(); }
  // wi, ws: 3 * pixels values each. normals_enu: 3 * pixels ENU normals or nullptr (the
  // sensor model's facet, flat by default).
  void line(const LineNav& nav, const double* normals_enu, double* wi, double* ws) const;
  // The flat sensor's w_s of every pixel (3 * pixels) and the sun's direction, both in the ENU
  // frame of the navigation position (the inputs of the site's georeferencing).
  void line_enu(const LineNav& nav, double* ws_enu, double sun_enu[3]) const;
  const fw::SensorModel& sensor() const { return sensor_; }
  const fw::SensorModel& flat_sensor() const { return flat_; }

 private:
  fw::SensorModel sensor_;
  fw::SensorModel flat_;  // the same sensor over flat ground: w_s in ENU
  double delta_t_s_;
};

}  // namespace brdf::host
