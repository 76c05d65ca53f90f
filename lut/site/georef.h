#pragma once
// Direct georeferencing on a site pack (standard library only): a look ray meets the terrain.
//
// The surface. In grid space G = (x, y, h) (the site grid of lut/site/geodesy.h and the
// ellipsoidal height) the terrain is, exactly, the bilinear surface through the cell-centre
// heights: over the patch between centres (i, j) and (i+1, j+1), h(u, v) = bilinear in the
// cell fractions u, v. Earth curvature is not approximated away: the ray is a straight line in
// ECEF, mapped into G point by point (ecef_to_geodetic, then the grid), so the curvature drop
// (about d^2 / 2R) and the tilt of the verticals are exact where the ray is sampled. Between
// samples, 100 m apart along the ray near the terrain, the ray's image in G is taken as the
// chord; the chord departs from the true curve by at most L^2 / (8 R_min) = 0.20 mm for
// L = 100 m (h along the ray is convex in the distance, with second derivative at most
// 1/R_min). That is the only approximation, stated by kChordError_m and tested.
//
// The march. Above the site's height range the ray jumps to where it can first reach the
// site's maximum height (the geodetic height is the signed distance to the ellipsoid, convex
// along a line, so it stays above its tangent), then moves in 1600 m steps (a step is skipped
// when its lower end, less the chord bound 0.05 m, is above the site's maximum height); inside
// the range it is cut into 100 m chords, each walked tile by tile (a tile is skipped when the
// chord over it stays above the tile's maximum height), then patch by patch (a 2-D DDA,
// Amanatides & Woo 1987). In each patch the height of the ray above the bilinear surface is a
// quadratic in the ray parameter; its first root in the patch is the hit (a tangent touch
// counts, so a ray grazing a ridge stops there; a ray crossing a ridge inside one patch gets
// the root before the ridge, not the one after). A ray that leaves the grid, or goes up above
// the site, is off site: never clamped to the edge. A patch with a corner without height
// (a DEM hole) that the ray reaches below the tile's maximum height ends the ray as no data.
#include <array>
#include <cstdint>

#include "lut/site/geodesy.h"
#include "lut/site/site_pack.h"

namespace brdf::site {

inline constexpr double kFineStep_m = 100.0;
inline constexpr double kCoarseStep_m = 1600.0;
// The chord bound L^2 / (8 R_min) at each step length.
inline constexpr double kChordError_m = kFineStep_m * kFineStep_m / (8.0 * kMinCurvatureRadius_m);
inline constexpr double kCoarseChordError_m =
    kCoarseStep_m * kCoarseStep_m / (8.0 * kMinCurvatureRadius_m);

enum class HitStatus : std::uint8_t {
  kHit = 0,
  kOffSite = 1,  // the ray leaves the grid or the site's height range without meeting terrain
  kNoData = 2,   // the ray reaches a hole of the DEM: its ground point is unknown
};
const char* hit_status_name(HitStatus s);

struct Ray {
  Vec3 origin_ecef_m{};
  Vec3 direction_ecef{};  // need not be unit
};

struct GroundHit {
  HitStatus status = HitStatus::kOffSite;
  double range_m = 0;       // along the ray from its origin
  double x_m = 0, y_m = 0;  // site grid
  Geodetic geodetic;        // WGS-84 (height = the bilinear surface's, ellipsoidal)
  Vec3 ecef_m{};
  Vec3 enu_m{};                          // in the site's ENU frame (tangent point lat0, lon0, 0)
  std::uint32_t cell_i = 0, cell_j = 0;  // the cell whose square holds the point
  CellAttributes cell;                   // its normal (local ENU), material, sky view, horizon
};

// Intersects one ray with the site's terrain.
GroundHit intersect(const SiteReader& site, const Ray& ray);

// What every ray of a push-broom line shares (line coherence: the rays of a line start at the
// sensor): the origin mapped once into grid space, the ellipsoid normal there and the farthest
// distance at which a ray from it can meet the site. intersect(site, ray, origin) with
// origin = ray_origin(site, ray.origin_ecef_m) gives intersect(site, ray) bit for bit
// (tests/site/test_georef.cpp), with two of a ray's geodetic conversions and the site bound
// computed once per line instead of once per ray.
struct RayOrigin {
  Vec3 ecef_m{};
  double p = 0, q = 0, h_m = 0;  // grid space: cell units from cell (0, 0)'s centre, metres
  Vec3 up{};                     // the ellipsoid normal at the origin's foot (ECEF)
  double s_max_m = 0;            // beyond this distance no ray from the origin meets the site
};
RayOrigin ray_origin(const SiteReader& site, const Vec3& origin_ecef_m);
GroundHit intersect(const SiteReader& site, const Ray& ray, const RayOrigin& origin);

// The ray from a point in the site's ENU frame along an ENU direction.
Ray ray_from_enu(const SiteReader& site, const Vec3& origin_enu_m, const Vec3& direction_enu);

// Sector of an azimuth (deg, clockwise from true north): sector k is centred on k 360/S.
std::uint32_t azimuth_sector(double azimuth_deg, std::uint32_t sectors);

// True when the sun, at this azimuth and elevation (deg, in the cell's local ENU frame), is
// below the cell's stored terrain horizon in its azimuth sector, or below 0 deg.
bool terrain_shadowed(const CellAttributes& cell, double sun_azimuth_deg, double sun_elevation_deg);

}  // namespace brdf::site
