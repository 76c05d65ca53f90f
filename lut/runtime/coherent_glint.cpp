#include "lut/runtime/coherent_glint.h"

#include <algorithm>
#include <cmath>

namespace brdf::rt {

namespace {
constexpr double kPi = 3.14159265358979323846;
}  // namespace

double mirror_angle_rad(double cos_theta_i, double sin_theta_i, double cos_theta_s, double v_x,
                        double v_y) {
  // m = (-sin theta_i, 0, cos theta_i): w_s - m and w_s + m.
  const double dx = v_x + sin_theta_i, dz = cos_theta_s - cos_theta_i;
  const double sx = v_x - sin_theta_i, sz = cos_theta_s + cos_theta_i;
  const double diff = std::sqrt(dx * dx + v_y * v_y + dz * dz);
  const double sum = std::sqrt(sx * sx + v_y * v_y + sz * sz);
  return 2.0 * std::atan2(diff, sum);
}

double disc_overlap_area(double r1, double r2, double d) {
  if (!(r1 > 0) || !(r2 > 0) || !(d >= 0)) return 0.0;  // also NaN
  if (d >= r1 + r2) return 0.0;
  const double r_small = std::min(r1, r2);
  if (d <= std::abs(r1 - r2)) return kPi * r_small * r_small;
  // Here d > 0 (d > |r1 - r2| >= 0) and both factors below are positive.
  const double c1 = std::clamp((d * d + r1 * r1 - r2 * r2) / (2.0 * d * r1), -1.0, 1.0);
  const double c2 = std::clamp((d * d + r2 * r2 - r1 * r1) / (2.0 * d * r2), -1.0, 1.0);
  const double k = (-d + r1 + r2) * (d + r1 - r2) * (d - r1 + r2) * (d + r1 + r2);
  const double lens =
      r1 * r1 * std::acos(c1) + r2 * r2 * std::acos(c2) - 0.5 * std::sqrt(std::max(k, 0.0));
  return std::clamp(lens, 0.0, kPi * r_small * r_small);
}

double coherent_glint_fraction(double mirror_angle, double pixel_radius_rad,
                               double image_radius_rad) {
  if (!(pixel_radius_rad > 0)) return 0.0;
  const double a = disc_overlap_area(pixel_radius_rad, image_radius_rad, mirror_angle);
  return std::min(a / (kPi * pixel_radius_rad * pixel_radius_rad), 1.0);
}

}  // namespace brdf::rt
