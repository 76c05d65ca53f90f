// Navigation files and the per-pixel geometry from them (host/flight_inputs.h). References:
// the firmware's record and CSV formats (firmware/drivers/nav_source.h, envi_sink.h) and its
// sensor model (firmware/geometry/sensor_model.h), which the replay must reproduce exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "firmware/geometry/sensor_model.h"
#include "firmware/geometry/solar_ephemeris.h"
#include "host/envi_header.h"
#include "host/flight_inputs.h"
#include "lut/physics/errors.h"
#include "tests/host/host_test_util.h"

namespace brdf::host {
namespace {

using testing::temp_dir;
using testing::write_file;

EnviHeader cube_header(std::size_t lines, const std::string& times = "") {
  std::string t = "ENVI\nsamples = 4\nlines = " + std::to_string(lines) +
                  "\nbands = 1\ndata type = 4\ninterleave = bil\nwavelength = {10}\n";
  if (!times.empty()) t += "line time utc = {" + times + "}\n";
  return parse_envi_header(t, "cube.hdr");
}

std::string error_of(const std::string& path, std::size_t lines, const EnviHeader& h) {
  try {
    read_line_nav(path, lines, h, "cube.bil");
  } catch (const phys::InputError& e) { return e.what(); }
  return "";
}

TEST(FlightInputs, ReadsTheFirmwareLinesCsvSkippingMarkers) {
  const std::string d = temp_dir();
  write_file(
      d + "/lines.csv",
      "kind,sequence,last,reasons,t_utc_s,time_quality,drift_ppm,since_pps_s,trigger,nav_quality,"
      "lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg,sun_zenith_deg,sun_azimuth_deg,"
      "masked_pixels,lut_generation\n"
      "line,0,,,100.000000,pps_locked,0.000,0.100,1,interpolated,35.00000000,-117.00000000,1500."
      "000,0.5000,-1.2000,90.0000,20.00000,180.00000,0,1\n"
      "gap,1,2,1,100.010000,,,,,,,,,,,,,,,\n"
      "line,3,,,100.030000,holdover,0.000,1.600,1,stale,35.00000100,-117.00000000,1500.000,0.6000,-"
      "1.2000,90.0000,20.00000,180.00000,0,1\n");
  const auto nav = read_line_nav(d + "/lines.csv", 2, cube_header(2), "cube.bil");
  ASSERT_EQ(nav.size(), 2u);
  EXPECT_DOUBLE_EQ(nav[1].t_utc_s, 100.03);
  EXPECT_DOUBLE_EQ(nav[1].roll_deg, 0.6);
  EXPECT_TRUE(nav[0].time_locked);
  EXPECT_FALSE(nav[0].nav_stale);
  EXPECT_FALSE(nav[1].time_locked);
  EXPECT_TRUE(nav[1].nav_stale);
  EXPECT_EQ(
      error_of(d + "/lines.csv", 3, cube_header(3)),
      d + "/lines.csv: 2 line rows for the 3 lines of cube.bil (lines 2..2 have no navigation)");
}

TEST(FlightInputs, InterpolatesRecordsAtTheLineTimes) {
  const std::string d = temp_dir();
  write_file(d + "/nav.csv",
             "# t_utc_s,lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg\n"
             "t_utc_s,lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg\n"
             "10.0,35.0,179.9,1000,0,0,359\n"
             "11.0,35.2,-179.9,1100,2,-1,1\n");
  const auto nav = read_line_nav(d + "/nav.csv", 2, cube_header(2, "10.25, 10.5"), "cube.bil");
  ASSERT_EQ(nav.size(), 2u);
  EXPECT_NEAR(nav[0].lat_deg, 35.05, 1e-12);
  EXPECT_NEAR(nav[0].roll_deg, 0.5, 1e-12);
  EXPECT_NEAR(nav[1].height_m, 1050, 1e-9);
  // Longitude and yaw along the shorter arc across +-180 and 0/360.
  EXPECT_NEAR(nav[1].lon_deg, -180.0, 1e-9);
  EXPECT_NEAR(std::fmod(nav[1].yaw_deg + 360.0, 360.0), 0.0, 1e-9);
  EXPECT_EQ(
      error_of(d + "/nav.csv", 2, cube_header(2, "10.5, 11.5")),
      d + "/nav.csv: no navigation for line 1 of cube.bil at 11.500000 s, outside the records "
          "(10.000000 .. 11.000000 s)");
  // One record per line is needed without line times.
  EXPECT_EQ(
      error_of(d + "/nav.csv", 3, cube_header(3)),
      d + "/nav.csv: 2 navigation records for the 3 lines of cube.bil (one record per line is "
          "needed when the cube header has no 'line time utc'; lines 2..2 have none)");
  write_file(d + "/bad.csv", "10.0,35.0,179.9,1000,0,0,359\n11.0,95.0,0,0,0,0,0\n");
  const std::string e = error_of(d + "/bad.csv", 2, cube_header(2));
  EXPECT_EQ(e.rfind(d + "/bad.csv:2: ", 0), 0u) << e;
}

TEST(FlightInputs, GeometryIsTheFirmwaresOnFlatGroundAndRotatesWithTheFacet) {
  fw::SensorModelConfig c;
  c.pixels = 5;
  c.fov_deg = 30;
  const NavGeometry g(c, -1.0);
  LineNav n{1718999400.0, 35.0, -117.0, 1500.0, 1.0, -0.5, 90.0, true, false};
  std::vector<double> wi(15), ws(15), ref_ws(15);
  g.line(n, nullptr, wi.data(), ws.data());
  // The same computation as firmware/pipeline/pipeline.cpp: bit for bit.
  const fw::SensorModel sm(c);
  sm.view_vectors({1.0, -0.5, 90.0}, ref_ws.data());
  const fw::SunAngles sun = fw::sun_angles(n.t_utc_s, 35.0, -117.0, 1500.0, -1.0);
  const fw::Vec3d s = sm.to_surface({sun.east, sun.north, sun.up});
  for (int k = 0; k < 15; ++k)
    EXPECT_EQ(ws[static_cast<std::size_t>(k)], ref_ws[static_cast<std::size_t>(k)]);
  EXPECT_EQ(wi[12], s[0]);
  EXPECT_EQ(wi[14], s[2]);
  // A facet tilted 20 deg facing south (aspect 180): the sun (to the south, high) is closer to
  // its normal, so w_i.z grows; frames stay orthonormal (dot products to 1e-15).
  std::vector<double> normals;
  for (int p = 0; p < 5; ++p) {
    const double sl = 20 * M_PI / 180, a = M_PI;
    normals.insert(normals.end(),
                   {std::sin(sl) * std::sin(a), std::sin(sl) * std::cos(a), std::cos(sl)});
  }
  std::vector<double> wi2(15), ws2(15);
  g.line(n, normals.data(), wi2.data(), ws2.data());
  EXPECT_GT(wi2[2], wi[2]);
  for (int p = 0; p < 5; ++p) {
    const double* v = &ws2[3 * static_cast<std::size_t>(p)];
    EXPECT_NEAR(v[0] * v[0] + v[1] * v[1] + v[2] * v[2], 1.0, 1e-15);
  }
}

}  // namespace
}  // namespace brdf::host

namespace brdf::host {
namespace {

TEST(FlightInputs, TheSensorModelOfAFirmwareHeaderIsReadExactlyAndAPartialOneRefused) {
  const std::string base =
      "ENVI\nsamples = 7\nlines = 1\nbands = 1\ndata type = 4\ninterleave = bil\n";
  EXPECT_FALSE(sensor_model_from_header(parse_envi_header(base, "p.hdr")).has_value());
  const std::string full =
      base +
      "sensor fov deg = 36.700000000000003\n"
      "sensor boresight roll pitch yaw deg = {0.31, -0.17000000000000001, 0.53}\n"
      "sensor flip across track = 1\n"
      "terrain slope aspect deg = {12.5, 270}\n"
      "ephemeris delta t s = 69.200000000000003\n"
      "calibration file = {sim_calibration.cal}\n";
  const auto m = sensor_model_from_header(parse_envi_header(full, "/data/p.hdr"));
  ASSERT_TRUE(m.has_value());
  EXPECT_EQ(m->sensor.pixels, 7u);
  EXPECT_EQ(m->sensor.fov_deg, 36.7);
  EXPECT_EQ(m->sensor.boresight_pitch_deg, -0.17);
  EXPECT_TRUE(m->sensor.flip_across_track);
  EXPECT_EQ(m->sensor.slope_deg, 12.5);
  EXPECT_EQ(m->sensor.aspect_deg, 270.0);
  EXPECT_EQ(m->delta_t_s, 69.2);
  EXPECT_EQ(calibration_from_header(parse_envi_header(full, "/data/p.hdr")),
            "/data/sim_calibration.cal");
  EXPECT_EQ(calibration_from_header(parse_envi_header(base, "/data/p.hdr")), "");

  auto error_of_header = [](const std::string& text) {
    try {
      sensor_model_from_header(parse_envi_header(text, "p.hdr"));
    } catch (const phys::InputError& e) { return std::string(e.what()); }
    return std::string();
  };
  EXPECT_EQ(error_of_header(base + "sensor fov deg = 40\n"),
            "p.hdr: 'sensor boresight roll pitch yaw deg' is missing (the header has other sensor "
            "model keys)");
  std::string two = full;
  two.replace(two.find("{12.5, 270}"), 11, "{12.5}");
  EXPECT_EQ(error_of_header(two), "p.hdr:10: 'terrain slope aspect deg' has 1 values, 2 expected");
  std::string flip = full;
  flip.replace(flip.find("track = 1"), 9, "track = 2");
  EXPECT_EQ(error_of_header(flip), "p.hdr:9: 'sensor flip across track' is 0 or 1, not 2.000000");
}

}  // namespace
}  // namespace brdf::host
