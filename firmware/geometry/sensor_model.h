#pragma once
// The push-broom sensor's view geometry, per pixel and line.
//
// Frames (all right-handed):
//   sensor  x along track (forward), y across track (towards the right wing), z down the
//           optical axis; pixel p of W looks at across-track angle a_p with
//           tan(a_p) = (p + 0.5 - W/2) * 2 tan(FOV/2) / W   (a pinhole whose outer pixel edges
//           span the full FOV; p = 0 is the left-wing edge unless flip_across_track);
//   body    x forward, y right wing, z down; sensor -> body by the boresight misalignment
//           R_bs = Rz(yaw_b) Ry(pitch_b) Rx(roll_b);
//   NED     local north-east-down; body -> NED by the attitude R_nb = Rz(yaw) Ry(pitch) Rx(roll)
//           (aerospace z-y-x sequence, nav_source.h);
//   ENU     local east-north-up, z = the vertical of the aircraft's nadir point;
//   surface the local surface frame of the LUT (z = the facet normal): for flat terrain it is
//           ENU; a facet of slope s (deg from horizontal) facing downslope azimuth A (deg from
//           north, clockwise) has normal (sin s sin A, sin s cos A, cos s) in ENU, and the
//           surface x axis is east projected on the facet.
// w_s (towards the sensor) = -(look direction); w_i (towards the sun) from the ephemeris.
// Earth curvature between nadir and the imaged pixel is neglected: the local vertical turns by
// (ground distance) / R_earth, 1.6e-4 rad for a 1 km off-nadir distance.
#include <array>
#include <cstdint>
#include <vector>

namespace brdf::fw {

using Vec3d = std::array<double, 3>;

struct SensorModelConfig {
  std::uint32_t pixels = 384;
  double fov_deg = 40.0;  // full across-track field of view, (0, 170)
  double boresight_roll_deg = 0, boresight_pitch_deg = 0, boresight_yaw_deg = 0;
  bool flip_across_track = false;
  double slope_deg = 0;  // terrain facet: 0 = flat
  double aspect_deg = 0;
};

struct Attitude {
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
};

class SensorModel {
 public:
  explicit SensorModel(const SensorModelConfig& config);

  std::uint32_t pixels() const { return static_cast<std::uint32_t>(look_sensor_.size()); }
  // Across-track angle of pixel p (deg), positive towards the right wing.
  double across_track_deg(std::uint32_t p) const;
  // Unit vectors towards the sensor for every pixel, in the surface frame, for one attitude:
  // ws[3 p + k]. No allocation: `ws` holds 3 * pixels() values.
  void view_vectors(const Attitude& attitude, double* ws) const;
  // ENU -> surface frame.
  Vec3d to_surface(const Vec3d& enu) const;
  // The facet normal in ENU.
  const Vec3d& normal_enu() const { return surface_z_; }

 private:
  std::vector<Vec3d> look_sensor_;   // unit look directions in the sensor frame
  std::array<double, 9> boresight_;  // R_bs, row-major
  Vec3d surface_x_{}, surface_y_{}, surface_z_{};
};

// Rz(yaw) Ry(pitch) Rx(roll), row-major, angles in degrees.
std::array<double, 9> rotation_zyx_deg(double yaw_deg, double pitch_deg, double roll_deg);

}  // namespace brdf::fw
