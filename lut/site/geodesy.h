#pragma once
// WGS-84 geodesy for the site pack, analytic (no PROJ): geodetic <-> ECEF, the local
// east-north-up (ENU) frame of a tangent point, and the site grid's map projection.
//
// Conventions: latitude/longitude in degrees at the interfaces (radians inside, named _rad),
// heights above the WGS-84 ellipsoid in metres, ECEF in metres (X to lon 0 on the equator,
// Z to the north pole). ENU: x east, y north (true north), z up along the ellipsoid normal of
// the tangent point.
//
// The site grid (docs/site.md): the coordinates (x, y) of a geodetic point (lat, lon) are the
// east and north components, in the ENU frame of the tangent point (lat0, lon0, 0), of the
// point (lat, lon, 0) on the ellipsoid. That is the ellipsoidal orthographic projection (PROJ's
// `+proj=ortho +ellps=WGS84`, which the host uses to warp rasters onto the grid), so the host
// and the board agree without the board needing PROJ. Its inverse is a quadratic (the vertical
// line through (x, y) meets the ellipsoid), solved in closed form here.
#include <array>

namespace brdf::site {

using Vec3 = std::array<double, 3>;

// WGS-84 (NIMA TR8350.2).
inline constexpr double kWgs84A_m = 6378137.0;
inline constexpr double kWgs84F = 1.0 / 298.257223563;
inline constexpr double kWgs84B_m = kWgs84A_m * (1.0 - kWgs84F);
inline constexpr double kWgs84E2 = kWgs84F * (2.0 - kWgs84F);
// The smallest radius of curvature of the ellipsoid (the meridian's at the equator, b^2/a):
// the bounds of the curvature approximations use it.
inline constexpr double kMinCurvatureRadius_m = kWgs84B_m * kWgs84B_m / kWgs84A_m;

struct Geodetic {
  double lat_deg = 0, lon_deg = 0, height_m = 0;
};

Vec3 geodetic_to_ecef(const Geodetic& g);
// Bowring's iteration on the parametric latitude (3 passes: below 1e-9 m for heights within
// +-1000 km of the ellipsoid); the height formula is the one that stays exact near the poles.
Geodetic ecef_to_geodetic(const Vec3& ecef_m);

// The ENU frame of a tangent point on the ellipsoid.
class LocalFrame {
 public:
  LocalFrame(double lat0_deg, double lon0_deg);
  double lat0_deg() const { return lat0_deg_; }
  double lon0_deg() const { return lon0_deg_; }
  const Vec3& origin_ecef() const { return origin_; }
  Vec3 ecef_to_enu(const Vec3& ecef_m) const;
  Vec3 enu_to_ecef(const Vec3& enu_m) const;
  // Rotations of directions (no translation).
  Vec3 ecef_dir_to_enu(const Vec3& d) const;
  Vec3 enu_dir_to_ecef(const Vec3& d) const;

  // The site grid (see above): (x, y) of a geodetic point, and back.
  std::array<double, 2> grid_of(double lat_deg, double lon_deg) const;
  // The latitude and longitude of the grid point (x, y) (height 0); {NaN, NaN} when the
  // vertical through it misses the ellipsoid (|x, y| beyond the Earth's limb).
  std::array<double, 2> geodetic_of_grid(double x_m, double y_m) const;
  // True north at (lat, lon) as a horizontal direction of the grid: the angle from the grid's
  // +y axis to true north, clockwise positive (the meridian convergence), in radians.
  double convergence_rad(double lat_deg, double lon_deg) const;

 private:
  double lat0_deg_, lon0_deg_;
  Vec3 origin_;
  Vec3 east_, north_, up_;  // unit vectors in ECEF
};

// The ENU basis of (lat, lon) as ECEF unit vectors: {east, north, up}.
std::array<Vec3, 3> enu_basis(double lat_deg, double lon_deg);

}  // namespace brdf::site
