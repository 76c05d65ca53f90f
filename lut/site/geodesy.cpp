#include "lut/site/geodesy.h"

#include <cmath>
#include <limits>
#include <numbers>

namespace brdf::site {

namespace {

constexpr double kDegToRad = std::numbers::pi / 180.0;

double dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }

// The ellipsoid's quadratic form q(v) = (vx^2 + vy^2)/a^2 + vz^2/b^2 and its bilinear form.
double ellipsoid_form(const Vec3& u, const Vec3& v) {
  return (u[0] * v[0] + u[1] * v[1]) / (kWgs84A_m * kWgs84A_m) +
         u[2] * v[2] / (kWgs84B_m * kWgs84B_m);
}

}  // namespace

Vec3 geodetic_to_ecef(const Geodetic& g) {
  const double lat = g.lat_deg * kDegToRad, lon = g.lon_deg * kDegToRad;
  const double s = std::sin(lat), c = std::cos(lat);
  // Prime-vertical radius of curvature N(lat).
  const double n_m = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * s * s);
  return {(n_m + g.height_m) * c * std::cos(lon), (n_m + g.height_m) * c * std::sin(lon),
          (n_m * (1.0 - kWgs84E2) + g.height_m) * s};
}

Geodetic ecef_to_geodetic(const Vec3& p) {
  const double rho = std::hypot(p[0], p[1]);
  const double lon = std::atan2(p[1], p[0]);
  const double ep2 = kWgs84E2 / (1.0 - kWgs84E2);  // second eccentricity squared
  // Bowring: iterate on the parametric (reduced) latitude beta.
  double beta = std::atan2(p[2], (1.0 - kWgs84F) * rho);
  double lat = 0;
  for (int pass = 0; pass < 3; ++pass) {
    const double sb = std::sin(beta), cb = std::cos(beta);
    lat = std::atan2(p[2] + ep2 * kWgs84B_m * sb * sb * sb,
                     rho - kWgs84E2 * kWgs84A_m * cb * cb * cb);
    beta = std::atan2((1.0 - kWgs84F) * std::sin(lat), std::cos(lat));
  }
  const double s = std::sin(lat), c = std::cos(lat);
  const double n_m = kWgs84A_m / std::sqrt(1.0 - kWgs84E2 * s * s);
  // h = rho cos(lat) + (z + e^2 N sin(lat)) sin(lat) - N: exact for any latitude.
  const double h = rho * c + (p[2] + kWgs84E2 * n_m * s) * s - n_m;
  return {lat / kDegToRad, lon / kDegToRad, h};
}

std::array<Vec3, 3> enu_basis(double lat_deg, double lon_deg) {
  const double lat = lat_deg * kDegToRad, lon = lon_deg * kDegToRad;
  const double sp = std::sin(lat), cp = std::cos(lat), sl = std::sin(lon), cl = std::cos(lon);
  return {Vec3{-sl, cl, 0.0}, Vec3{-sp * cl, -sp * sl, cp}, Vec3{cp * cl, cp * sl, sp}};
}

LocalFrame::LocalFrame(double lat0_deg, double lon0_deg)
    : lat0_deg_(lat0_deg),
      lon0_deg_(lon0_deg),
      origin_(geodetic_to_ecef({lat0_deg, lon0_deg, 0.0})) {
  const auto b = enu_basis(lat0_deg, lon0_deg);
  east_ = b[0];
  north_ = b[1];
  up_ = b[2];
}

Vec3 LocalFrame::ecef_dir_to_enu(const Vec3& d) const {
  return {dot(east_, d), dot(north_, d), dot(up_, d)};
}

Vec3 LocalFrame::enu_dir_to_ecef(const Vec3& d) const {
  Vec3 out{};
  for (int k = 0; k < 3; ++k) out[k] = east_[k] * d[0] + north_[k] * d[1] + up_[k] * d[2];
  return out;
}

Vec3 LocalFrame::ecef_to_enu(const Vec3& p) const {
  return ecef_dir_to_enu({p[0] - origin_[0], p[1] - origin_[1], p[2] - origin_[2]});
}

Vec3 LocalFrame::enu_to_ecef(const Vec3& enu) const {
  const Vec3 d = enu_dir_to_ecef(enu);
  return {origin_[0] + d[0], origin_[1] + d[1], origin_[2] + d[2]};
}

std::array<double, 2> LocalFrame::grid_of(double lat_deg, double lon_deg) const {
  const Vec3 enu = ecef_to_enu(geodetic_to_ecef({lat_deg, lon_deg, 0.0}));
  return {enu[0], enu[1]};
}

std::array<double, 2> LocalFrame::geodetic_of_grid(double x_m, double y_m) const {
  // The point A = origin + x east + y north, and the line A + u up: q(A + u up) = 1 is
  // q(up) u^2 + 2 q(A, up) u + (q(A) - 1) = 0; the root near u = 0 (about -d^2 / 2R) is taken
  // in the form that does not cancel: u = -c / (b + sqrt(b^2 - a c)).
  const Vec3 a_ecef = enu_to_ecef({x_m, y_m, 0.0});
  const double qa = ellipsoid_form(up_, up_);
  const double qb = ellipsoid_form(a_ecef, up_);
  const double qc = ellipsoid_form(a_ecef, a_ecef) - 1.0;
  const double disc = qb * qb - qa * qc;
  if (!(disc >= 0.0)) {
    const double nan = std::numeric_limits<double>::quiet_NaN();
    return {nan, nan};
  }
  const double u = -qc / (qb + std::sqrt(disc));
  const Vec3 p{a_ecef[0] + u * up_[0], a_ecef[1] + u * up_[1], a_ecef[2] + u * up_[2]};
  const Geodetic g = ecef_to_geodetic(p);
  return {g.lat_deg, g.lon_deg};
}

double LocalFrame::convergence_rad(double lat_deg, double lon_deg) const {
  // The orthographic projection maps a direction at the point to its component in the
  // tangent plane, so true north's image is (north . east0, north . north0).
  const Vec3 north = enu_basis(lat_deg, lon_deg)[1];
  return std::atan2(dot(north, east_), dot(north, north_));
}

}  // namespace brdf::site
