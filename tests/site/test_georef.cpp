// Geodesy (lut/site/geodesy.h) against an independent implementation, and direct
// georeferencing (lut/site/georef.h): a tilted plane (every hit in closed form: the ray is
// aimed at a known surface point), a Gaussian hill (hits by an independent dense march and
// bisection), grazing rays, ridge crossings, rays leaving the grid (off site, never clamped),
// DEM holes, and the material lookup at cell boundaries.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <random>

#include "lut/site/georef.h"
#include "tests/site/site_test_util.h"

namespace brdf::site {
namespace {

constexpr double kLat0 = 47.3, kLon0 = 8.5;

TEST(Geodesy, EcefToGeodeticAgreesWithAFixedPointIteration) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> lat(-85, 85), lon(-180, 180), h(-500, 30000);
  for (int k = 0; k < 2000; ++k) {
    const test::Llh g{lat(rng), lon(rng), h(rng)};
    const Vec3 p = geodetic_to_ecef({g.lat_deg, g.lon_deg, g.h_m});
    const Vec3 q = test::ecef_of(g);
    for (int d = 0; d < 3; ++d) EXPECT_NEAR(p[d], q[d], 1e-8);
    const Geodetic back = ecef_to_geodetic(q);
    const test::Llh ref = test::llh_of(q);
    EXPECT_NEAR(back.lat_deg, ref.lat_deg, 1e-11);  // 1e-11 deg = 1 um
    EXPECT_NEAR(back.lon_deg, ref.lon_deg, 1e-11);
    EXPECT_NEAR(back.height_m, ref.h_m, 1e-6);
  }
}

TEST(Geodesy, TheGridIsTheEllipsoidalOrthographicProjection) {
  const LocalFrame f(kLat0, kLon0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> dd(-0.2, 0.2);  // about +-22 km
  for (int k = 0; k < 500; ++k) {
    const double lat = kLat0 + dd(rng), lon = kLon0 + dd(rng);
    const auto xy = f.grid_of(lat, lon);
    const auto ref = test::ortho(kLat0, kLon0, lat, lon);
    EXPECT_NEAR(xy[0], ref[0], 1e-6);
    EXPECT_NEAR(xy[1], ref[1], 1e-6);
    const auto ll = f.geodetic_of_grid(ref[0], ref[1]);
    EXPECT_NEAR(ll[0], lat, 1e-10);
    EXPECT_NEAR(ll[1], lon, 1e-10);
    // Meridian convergence: the grid direction of a small step north.
    const auto n1 = test::ortho(kLat0, kLon0, lat + 1e-6, lon);
    const double gamma = std::atan2(n1[0] - ref[0], n1[1] - ref[1]);
    EXPECT_NEAR(f.convergence_rad(lat, lon), gamma, 1e-7);
  }
  // Beyond the limb the vertical misses the ellipsoid: NaN, not a wrong point.
  EXPECT_TRUE(std::isnan(f.geodetic_of_grid(7e6, 0)[0]));
}

SiteGrid test_grid() {
  SiteGrid g;
  g.lat0_deg = kLat0;
  g.lon0_deg = kLon0;
  g.x0_m = -300;
  g.y0_m = -260;
  g.cell_m = 2;
  g.nx = 301;
  g.ny = 261;
  g.tile_cells = 64;
  g.sectors = 16;
  return g;
}

struct OpenSite {
  SiteContent content;
  std::string path;
  std::unique_ptr<SiteReader> reader;
  ~OpenSite() { std::remove(path.c_str()); }
};

std::unique_ptr<OpenSite> open_site(const std::string& name,
                                    const std::function<double(double, double)>& h,
                                    const std::function<void(SiteContent&)>& edit = {}) {
  auto s = std::make_unique<OpenSite>();
  s->content = test::analytic_site(test_grid(), h);
  if (edit) edit(s->content);
  s->path = test::temp_path(name);
  site_file_writer(s->content).write(s->path);
  s->reader = SiteReader::open(s->path, 8);
  return s;
}

// The ECEF point of grid (x, y) at height h, by the independent geodesy.
Vec3 point_of_grid(double x, double y, double h) {
  const auto ll = test::ortho_inverse(kLat0, kLon0, x, y);
  return test::ecef_of({ll[0], ll[1], h});
}

Ray ray_between(const Vec3& from, const Vec3& to) {
  return {from, {to[0] - from[0], to[1] - from[1], to[2] - from[2]}};
}

double dist(const Vec3& a, const Vec3& b) {
  return std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
}

double plane(double x, double y) { return 400.0 + 0.2 * x - 0.1 * y; }

TEST(Georef, ATiltedPlaneIsHitExactlyWhereTheRayIsAimed) {
  const auto site = open_site("plane.site", plane);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> ux(-280, 280), uy(-240, 240), off(-3000, 3000);
  for (int k = 0; k < 40; ++k) {
    const double x = ux(rng), y = uy(rng);
    const Vec3 target = point_of_grid(x, y, plane(x, y));
    // Sensors up to 3 km away horizontally at 1.5-3 km above the ellipsoid (60 deg off nadir).
    const Vec3 sensor = point_of_grid(x + off(rng), y + off(rng), 1500 + 1500 * (k % 2));
    const GroundHit hit = intersect(*site->reader, ray_between(sensor, target));
    ASSERT_EQ(hit.status, HitStatus::kHit) << k;
    // The chord bound holds for each of x, y and h; the plane's normal moves by at most
    // (1 + 0.2 + 0.1) times it, plus the f32 heights (3e-5 m), and the hit moves along the ray
    // by that over the sine of the angle between ray and plane (the plane's normal in ECEF from
    // three of its points).
    const Vec3 p0 = point_of_grid(x, y, plane(x, y)), px = point_of_grid(x + 1, y, plane(x + 1, y)),
               py = point_of_grid(x, y + 1, plane(x, y + 1));
    const Vec3 u{px[0] - p0[0], px[1] - p0[1], px[2] - p0[2]},
        v{py[0] - p0[0], py[1] - p0[1], py[2] - p0[2]};
    const Vec3 n{u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]};
    const double range = dist(sensor, target);
    const double sin_angle =
        std::fabs(n[0] * (target[0] - sensor[0]) + n[1] * (target[1] - sensor[1]) +
                  n[2] * (target[2] - sensor[2])) /
        (std::hypot(n[0], n[1], n[2]) * range);
    const double tol = (1.3 * kChordError_m + 3e-5) / sin_angle;
    EXPECT_NEAR(hit.range_m, range, tol) << k << " sin " << sin_angle;
    EXPECT_LT(dist(hit.ecef_m, target), tol) << k;
    EXPECT_NEAR(hit.geodetic.height_m, plane(x, y), tol);
  }
}

TEST(Georef, GrazingRaysOnThePlaneStillHitTheAimedPoint) {
  const auto site = open_site("grazing.site", plane);
  // From 5 m above the plane at one edge to a point 500 m away: 0.6 deg above the surface.
  for (const double lift_m : {5.0, 1.0, 0.3}) {
    const double x0 = -250, y0 = -200, x1 = 250, y1 = 100;
    const Vec3 sensor = point_of_grid(x0, y0, plane(x0, y0) + lift_m);
    const Vec3 target = point_of_grid(x1, y1, plane(x1, y1));
    const GroundHit hit = intersect(*site->reader, ray_between(sensor, target));
    ASSERT_EQ(hit.status, HitStatus::kHit) << lift_m;
    const double grazing = lift_m / dist(sensor, target);  // sine of the angle to the surface
    // Vertical error (0.2 mm chord + 3e-5 m heights) / sin(grazing angle).
    EXPECT_NEAR(hit.range_m, dist(sensor, target), 2.3e-4 / grazing) << lift_m;
  }
}

TEST(Georef, RaysThatLeaveTheGridAreOffSiteNeverClamped) {
  const auto site = open_site("offsite.site", plane);
  const Vec3 sensor = point_of_grid(0, 0, 1500);
  // Aimed at the extended plane 100 m beyond the east edge (x = 300).
  const GroundHit beyond =
      intersect(*site->reader, ray_between(sensor, point_of_grid(400, 0, plane(400, 0))));
  EXPECT_EQ(beyond.status, HitStatus::kOffSite);
  // Upward, and level above the site.
  const Vec3 up = point_of_grid(0, 0, 5000);
  EXPECT_EQ(intersect(*site->reader, ray_between(sensor, up)).status, HitStatus::kOffSite);
  const Vec3 far = point_of_grid(5000, 0, 1500);
  EXPECT_EQ(intersect(*site->reader, ray_between(sensor, far)).status, HitStatus::kOffSite);
  // A sensor outside the grid looking in still hits.
  const Vec3 outside = point_of_grid(-2000, 0, 800);
  EXPECT_EQ(intersect(*site->reader, ray_between(outside, point_of_grid(0, 0, plane(0, 0)))).status,
            HitStatus::kHit);
}

double hill(double x, double y) {
  const double r2 = (x - 20) * (x - 20) + (y + 10) * (y + 10);
  return 400.0 + 60.0 * std::exp(-r2 / (2 * 80.0 * 80.0));
}

// The surface the pack defines: bilinear through the stored f32 cell-centre heights.
double bilinear(const SiteContent& c, double x, double y) {
  const SiteGrid& g = c.grid;
  const double p = (x - g.x0_m) / g.cell_m, q = (y - g.y0_m) / g.cell_m;
  if (p < 0 || q < 0 || p > g.nx - 1 || q > g.ny - 1) return NAN;
  const auto i = std::min(static_cast<std::uint32_t>(p), g.nx - 2);
  const auto j = std::min(static_cast<std::uint32_t>(q), g.ny - 2);
  const double u = p - i, v = q - j;
  auto h = [&](std::uint32_t a, std::uint32_t b) {
    return static_cast<double>(c.height_m[b * g.nx + a]);
  };
  return (1 - u) * (1 - v) * h(i, j) + u * (1 - v) * h(i + 1, j) + (1 - u) * v * h(i, j + 1) +
         u * v * h(i + 1, j + 1);
}

// Independent first hit: dense march (0.1 m near the terrain) then bisection, with the test's
// geodesy. NaN when the ray leaves the grid first.
double reference_range(const SiteContent& c, const Ray& ray) {
  const double n = std::hypot(ray.direction_ecef[0], ray.direction_ecef[1], ray.direction_ecef[2]);
  auto gap = [&](double s) {
    Vec3 p;
    for (int d = 0; d < 3; ++d) p[d] = ray.origin_ecef_m[d] + s * ray.direction_ecef[d] / n;
    const test::Llh g = test::llh_of(p);
    const auto xy = test::ortho(kLat0, kLon0, g.lat_deg, g.lon_deg);
    return g.h_m - bilinear(c, xy[0], xy[1]);
  };
  double s = 0, prev = gap(0);
  for (int guard = 0; guard < 2000000; ++guard) {
    const double step = (std::isnan(prev) || prev > 80) ? 10.0 : 0.1;
    const double next = gap(s + step);
    if (std::isnan(next) && !std::isnan(prev)) return NAN;  // left the grid
    if (next <= 0) {
      double lo = s, hi = s + step;
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (gap(mid) > 0 ? lo : hi) = mid;
      }
      return 0.5 * (lo + hi);
    }
    s += step;
    prev = next;
  }
  return NAN;
}

TEST(Georef, AGaussianHillIsHitWhereAnIndependentBisectionFindsIt) {
  const auto site = open_site("hill.site", hill);
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> ux(-250, 250), uy(-220, 220), off(-1500, 1500);
  int hits = 0;
  for (int k = 0; k < 24; ++k) {
    const double x = ux(rng), y = uy(rng);
    const Vec3 sensor = point_of_grid(x + off(rng), y + off(rng), 900 + 40 * k);
    const Ray ray = ray_between(sensor, point_of_grid(x, y, hill(x, y)));
    const double want = reference_range(site->content, ray);
    const GroundHit hit = intersect(*site->reader, ray);
    if (std::isnan(want)) {
      EXPECT_EQ(hit.status, HitStatus::kOffSite) << k;
      continue;
    }
    ASSERT_EQ(hit.status, HitStatus::kHit) << k;
    EXPECT_NEAR(hit.range_m, want, 2e-3) << k;
    ++hits;
  }
  EXPECT_GE(hits, 20);
}

TEST(Georef, ARayCrossingTheRidgeStopsAtItsFirstHit) {
  const auto site = open_site("ridge.site", hill);
  const double top = hill(20, -10);
  // Rays descending eastward at a slope of 0.6 through (20, -10, top + dz): 0.3 m below the top
  // (a hit on the western flank just before it) and 1 m above it (over the top, then a hit on
  // the eastern flank about 1.7 m beyond it).
  for (const double dz : {-0.3, 1.0}) {
    const Vec3 sensor = point_of_grid(-280, -10, top + dz + 0.6 * 300);
    const Vec3 aim = point_of_grid(280, -10, top + dz - 0.6 * 260);
    const Ray ray = ray_between(sensor, aim);
    const double want = reference_range(site->content, ray);
    const GroundHit hit = intersect(*site->reader, ray);
    ASSERT_EQ(hit.status, HitStatus::kHit) << dz;
    EXPECT_NEAR(hit.range_m, want, 5e-3) << dz;
    if (dz < 0)
      EXPECT_LT(hit.x_m, 20.0);  // on the western flank, before the top
    else
      EXPECT_GT(hit.x_m, 20.0);  // over the top, on the eastern flank
  }
}

// A saddle patch: corners 0 at (i, j) and (i+1, j+1), 10 m at the other two, so along the
// diagonal the surface is 20 t (1 - t), a 5 m ridge inside the one patch. A level ray from the
// corner at 3 m meets it at t = (1 - sqrt(1 - 12/20)) / 2 (closed form) before the ridge, not
// at the root beyond it.
TEST(Georef, ARidgeInsideOnePatchStopsTheRayBeforeIt) {
  const SiteGrid g = test_grid();
  const std::uint32_t i = 150, j = 130;  // cell (150, 130) is at x = 0, y = 0
  const auto site = open_site("saddle.site", [&](double x, double y) {
    const long a = std::lround((x - g.x0_m) / g.cell_m), b = std::lround((y - g.y0_m) / g.cell_m);
    return (a + b) % 2 == 0 ? 400.0 : 410.0;
  });
  const double x = g.x0_m + i * g.cell_m, y = g.y0_m + j * g.cell_m;
  const Vec3 from = point_of_grid(x, y, 403.0);
  const Vec3 to = point_of_grid(x + 2.0, y + 2.0, 403.0);
  const GroundHit hit = intersect(*site->reader, ray_between(from, to));
  ASSERT_EQ(hit.status, HitStatus::kHit);
  const double t = (1 - std::sqrt(1 - 12.0 / 20.0)) / 2;
  EXPECT_NEAR(hit.range_m, t * dist(from, to), 1e-3);
  EXPECT_NEAR(hit.range_m, reference_range(site->content, ray_between(from, to)), 1e-3);
}

TEST(Georef, TheLinesSharedOriginGivesEveryRaysHitBitForBit) {
  // intersect(site, ray, ray_origin(...)) against intersect(site, ray) itself, over the hill,
  // a hole and rays leaving the grid from one sensor position: the same doubles, exactly (the
  // origin's conversions are the same computations, done once).
  const auto site = open_site("hill_origin.site", hill, [](SiteContent& c) {
    for (std::uint32_t j = 20; j < 40; ++j)
      for (std::uint32_t i = 30; i < 50; ++i) c.height_m[j * c.grid.nx + i] = NAN;
  });
  const Vec3 sensor = point_of_grid(40, -30, 1300);
  const RayOrigin origin = ray_origin(*site->reader, sensor);
  int statuses[3] = {0, 0, 0};
  for (int k = 0; k < 200; ++k) {
    const double x = -420 + 4.3 * k, y = -300 + 3.1 * k;
    const Ray ray = ray_between(sensor, point_of_grid(x, y, hill(x, y)));
    const GroundHit a = intersect(*site->reader, ray), b = intersect(*site->reader, ray, origin);
    ASSERT_EQ(a.status, b.status) << k;
    ++statuses[static_cast<int>(a.status)];
    EXPECT_EQ(std::memcmp(&a.range_m, &b.range_m, sizeof(double)), 0) << k;
    EXPECT_EQ(std::memcmp(&a.geodetic, &b.geodetic, sizeof a.geodetic), 0) << k;
    EXPECT_EQ(a.cell_i, b.cell_i);
    EXPECT_EQ(a.cell_j, b.cell_j);
  }
  EXPECT_GT(statuses[0], 50);  // hits
  EXPECT_GT(statuses[1], 10);  // off site
}

TEST(Georef, AHoleInTheDemEndsTheRayAsNoData) {
  const auto site = open_site("hole.site", plane, [](SiteContent& c) {
    for (std::uint32_t j = 120; j < 140; ++j)
      for (std::uint32_t i = 140; i < 160; ++i) c.height_m[j * c.grid.nx + i] = NAN;
  });
  const double x = -300 + 150 * 2.0, y = -260 + 130 * 2.0;
  const Vec3 sensor = point_of_grid(x + 100, y - 50, 1500);
  const GroundHit hit =
      intersect(*site->reader, ray_between(sensor, point_of_grid(x, y, plane(x, y))));
  EXPECT_EQ(hit.status, HitStatus::kNoData);
  // Elsewhere the plane is still hit.
  const GroundHit ok =
      intersect(*site->reader, ray_between(sensor, point_of_grid(-100, -100, plane(-100, -100))));
  EXPECT_EQ(ok.status, HitStatus::kHit);
}

TEST(Georef, TheMaterialIsTheNearestCellCentresOnEitherSideOfABoundary) {
  const auto site = open_site("classes.site", [](double, double) { return 400.0; });
  const SiteGrid g = test_grid();
  for (const std::uint32_t i : {10u, 63u, 64u, 200u}) {
    const std::uint32_t j = 77;
    const double boundary = g.x0_m + (i + 0.5) * g.cell_m, y = g.y0_m + j * g.cell_m + 0.3;
    for (const double eps : {-2e-3, 2e-3}) {
      const double x = boundary + eps;
      const Vec3 sensor = point_of_grid(x, y, 1500);
      const GroundHit hit = intersect(*site->reader, ray_between(sensor, point_of_grid(x, y, 400)));
      ASSERT_EQ(hit.status, HitStatus::kHit);
      const std::uint32_t want_i = eps < 0 ? i : i + 1;
      EXPECT_EQ(hit.cell_i, want_i);
      EXPECT_EQ(hit.cell_j, j);
      EXPECT_EQ(hit.cell.material, (want_i + j) % 3);
    }
  }
}

TEST(Georef, TheSunIsShadowedBelowTheHorizonOfItsAzimuthSector) {
  EXPECT_EQ(azimuth_sector(0, 16), 0u);
  EXPECT_EQ(azimuth_sector(11.24, 16), 0u);
  EXPECT_EQ(azimuth_sector(11.26, 16), 1u);
  EXPECT_EQ(azimuth_sector(-11.24, 16), 0u);
  EXPECT_EQ(azimuth_sector(-11.26, 16), 15u);
  EXPECT_EQ(azimuth_sector(359.9, 16), 0u);
  CellAttributes c;
  c.sectors = 16;
  c.horizon[4] = encode_horizon(20.0);  // east
  EXPECT_TRUE(terrain_shadowed(c, 90, 19.5));
  EXPECT_FALSE(terrain_shadowed(c, 90, 20.5));
  EXPECT_FALSE(terrain_shadowed(c, 270, 1));
  EXPECT_TRUE(terrain_shadowed(c, 270, -0.1));  // night
  EXPECT_TRUE(terrain_shadowed(c, 270, NAN));
}

}  // namespace
}  // namespace brdf::site
