#include "firmware/geometry/sensor_model.h"

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <string>

namespace brdf::fw {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

std::array<double, 9> multiply(const std::array<double, 9>& a, const std::array<double, 9>& b) {
  std::array<double, 9> c{};
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      c[3 * i + j] = a[3 * i] * b[j] + a[3 * i + 1] * b[3 + j] + a[3 * i + 2] * b[6 + j];
  return c;
}

Vec3d normalized(const Vec3d& v) {
  const double n = std::hypot(v[0], v[1], v[2]);
  return {v[0] / n, v[1] / n, v[2] / n};
}

}  // namespace

std::array<double, 9> rotation_zyx_deg(double yaw_deg, double pitch_deg, double roll_deg) {
  const double cy = std::cos(yaw_deg * kDeg), sy = std::sin(yaw_deg * kDeg);
  const double cp = std::cos(pitch_deg * kDeg), sp = std::sin(pitch_deg * kDeg);
  const double cr = std::cos(roll_deg * kDeg), sr = std::sin(roll_deg * kDeg);
  // Rz(yaw) Ry(pitch) Rx(roll)
  return {cy * cp,
          cy * sp * sr - sy * cr,
          cy * sp * cr + sy * sr,
          sy * cp,
          sy * sp * sr + cy * cr,
          sy * sp * cr - cy * sr,
          -sp,
          cp * sr,
          cp * cr};
}

SensorModel::SensorModel(const SensorModelConfig& c) {
  if (c.pixels == 0 || !(c.fov_deg > 0 && c.fov_deg < 170))
    throw std::invalid_argument("sensor model: pixels must be > 0 and fov_deg in (0, 170), got " +
                                std::to_string(c.pixels) + " and " + std::to_string(c.fov_deg));
  if (!(c.slope_deg >= 0 && c.slope_deg < 90))
    throw std::invalid_argument("sensor model: slope_deg must be in [0, 90), got " +
                                std::to_string(c.slope_deg));
  const double half = std::tan(0.5 * c.fov_deg * kDeg);
  const double w = static_cast<double>(c.pixels);
  look_sensor_.resize(c.pixels);
  for (std::uint32_t p = 0; p < c.pixels; ++p) {
    const double q = c.flip_across_track ? w - 1.0 - p : static_cast<double>(p);
    const double t = (q + 0.5 - 0.5 * w) * 2.0 * half / w;
    look_sensor_[p] = normalized({0.0, t, 1.0});
  }
  boresight_ = rotation_zyx_deg(c.boresight_yaw_deg, c.boresight_pitch_deg, c.boresight_roll_deg);
  const double s = c.slope_deg * kDeg, a = c.aspect_deg * kDeg;
  surface_z_ = {std::sin(s) * std::sin(a), std::sin(s) * std::cos(a), std::cos(s)};
  // x: east projected on the facet (east never lies along a normal with slope < 90 deg unless
  // the facet is vertical, which is excluded above; guard the near-degenerate case anyway).
  Vec3d x = {1.0 - surface_z_[0] * surface_z_[0], -surface_z_[0] * surface_z_[1],
             -surface_z_[0] * surface_z_[2]};
  if (std::hypot(x[0], x[1], x[2]) < 1e-9) x = {0.0, 1.0, 0.0};
  surface_x_ = normalized(x);
  surface_y_ = {surface_z_[1] * surface_x_[2] - surface_z_[2] * surface_x_[1],
                surface_z_[2] * surface_x_[0] - surface_z_[0] * surface_x_[2],
                surface_z_[0] * surface_x_[1] - surface_z_[1] * surface_x_[0]};
}

double SensorModel::across_track_deg(std::uint32_t p) const {
  const Vec3d& d = look_sensor_.at(p);
  return std::atan2(d[1], d[2]) / kDeg;
}

Vec3d SensorModel::to_surface(const Vec3d& e) const {
  return {surface_x_[0] * e[0] + surface_x_[1] * e[1] + surface_x_[2] * e[2],
          surface_y_[0] * e[0] + surface_y_[1] * e[1] + surface_y_[2] * e[2],
          surface_z_[0] * e[0] + surface_z_[1] * e[1] + surface_z_[2] * e[2]};
}

void SensorModel::view_vectors(const Attitude& att, double* ws) const {
  const std::array<double, 9> r_nb = rotation_zyx_deg(att.yaw_deg, att.pitch_deg, att.roll_deg);
  const std::array<double, 9> r = multiply(r_nb, boresight_);  // sensor -> NED
  // NED -> surface, folded into one matrix: ENU = (N_y, N_x, -N_z) in NED components; the rows
  // of M map a NED vector straight to surface coordinates.
  double m[9];
  const Vec3d* axes[3] = {&surface_x_, &surface_y_, &surface_z_};
  for (int i = 0; i < 3; ++i) {
    const Vec3d& a = *axes[i];
    m[3 * i + 0] = a[1];   // north component of the NED vector goes to ENU y
    m[3 * i + 1] = a[0];   // east -> ENU x
    m[3 * i + 2] = -a[2];  // down -> -up
  }
  double t[9];  // sensor -> surface
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      t[3 * i + j] = m[3 * i] * r[j] + m[3 * i + 1] * r[3 + j] + m[3 * i + 2] * r[6 + j];
  const std::size_t n = look_sensor_.size();
  for (std::size_t p = 0; p < n; ++p) {
    const Vec3d& d = look_sensor_[p];
    // towards the sensor = -(look direction)
    ws[3 * p + 0] = -(t[0] * d[0] + t[1] * d[1] + t[2] * d[2]);
    ws[3 * p + 1] = -(t[3] * d[0] + t[4] * d[1] + t[5] * d[2]);
    ws[3 * p + 2] = -(t[6] * d[0] + t[7] * d[1] + t[8] * d[2]);
  }
}

}  // namespace brdf::fw
