// On-board geometry: the solar ephemeris against Meeus's worked example and identities, and the
// sensor view model against hand-derived directions. (The ephemeris against NREL SPA over
// 1950-2050 is tests/firmware/host/test_solar_ephemeris_vs_spa.cpp.)
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "firmware/geometry/sensor_model.h"
#include "firmware/geometry/solar_ephemeris.h"

namespace brdf::fw {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(SolarEphemeris, MeeusExample25b) {
  // Meeus, Astronomical Algorithms 2nd ed., example 25.b (VSOP87): 1992 October 13.0 TD,
  // JDE 2448908.5: alpha = 13h13m30.749s = 198.378121 deg, delta = -7 deg 47' 01.74" =
  // -7.783817 deg, R = 0.99760775 AU. Tolerance: the truncation bound of the header, 0.0011 deg.
  const SunEquatorial q = sun_equatorial(2448908.5);
  EXPECT_NEAR(q.right_ascension_deg, 198.378121, 0.0011);
  EXPECT_NEAR(q.declination_deg, -7.783817, 0.0011);
  EXPECT_NEAR(q.earth_sun_distance_au, 0.99760775, 1e-5);
  EXPECT_NEAR(q.true_obliquity_deg, 23.4401443, 1e-4);  // example 22.a: 23 deg 26' 36.85"
}

TEST(SolarEphemeris, DeltaTPolynomialsAtTheirAnchors) {
  // Espenak-Meeus: the polynomials' constant terms at their epochs.
  EXPECT_NEAR(delta_t_seconds(1950.0), 29.07, 1e-9);
  EXPECT_NEAR(delta_t_seconds(1975.0), 45.45, 1e-9);
  EXPECT_NEAR(delta_t_seconds(2000.0), 63.86, 1e-9);
  EXPECT_NEAR(delta_t_seconds(2020.0), 62.92 + 0.32217 * 20 + 0.005589 * 400, 1e-9);
  // Continuity at 2005 within the polynomials' own mismatch (< 0.1 s).
  EXPECT_NEAR(delta_t_seconds(2004.9999), delta_t_seconds(2005.0), 0.1);
}

TEST(SolarEphemeris, DirectionVectorMatchesTheAngles) {
  const SunAngles s = sun_angles(1718998200.0, 34.5, -117.25, 1500.0);
  EXPECT_NEAR(std::hypot(s.east, s.north, s.up), 1.0, 1e-15);
  EXPECT_NEAR(std::acos(s.up) / kDeg, s.zenith_deg, 1e-9);
  EXPECT_NEAR(std::atan2(s.east, s.north) / kDeg + (s.east < 0 ? 360 : 0), s.azimuth_deg, 1e-9);
  // 2024-06-21 19:30 UTC at 117.25 W is 11:41 local mean time, near the solstice: the sun is
  // high in the south-south-east (zenith = latitude - declination ~ 11 deg at noon).
  EXPECT_GT(s.zenith_deg, 10.0);
  EXPECT_LT(s.zenith_deg, 14.0);
  EXPECT_GT(s.azimuth_deg, 120.0);
  EXPECT_LT(s.azimuth_deg, 180.0);
  // Twelve hours later the sun is below the horizon: an ordinary result.
  EXPECT_GT(sun_angles(1718998200.0 + 43200.0, 34.5, -117.25, 1500.0).zenith_deg, 90.0);
}

TEST(SolarEphemeris, TheSubsolarPointHasTheSunAtTheZenith) {
  // Identity: at latitude = declination, at the longitude of local apparent noon, the zenith
  // angle is 0 (up to the sun's parallax, 0.0024 deg). Longitudes scanned every 0.01 deg
  // (0.005 deg of hour angle at most): tolerance 0.01 deg.
  const double t = 1710934200.0;  // 2024-03-20T11:30:00Z
  const double jde = t / 86400.0 + 2440587.5 + delta_t_seconds(2024.2) / 86400.0;
  const double dec = sun_equatorial(jde).declination_deg;
  double best = 90;
  for (double lon = -10; lon <= 10; lon += 0.01)
    best = std::min(best, sun_angles(t, dec, lon, 0.0).zenith_deg);
  EXPECT_LT(best, 0.01);
}

SensorModelConfig model(std::uint32_t pixels) {
  SensorModelConfig c;
  c.pixels = pixels;
  c.fov_deg = 40.0;
  return c;
}

std::vector<double> views(const SensorModel& m, const Attitude& a) {
  std::vector<double> v(3 * m.pixels());
  m.view_vectors(a, v.data());
  return v;
}

TEST(SensorModel, PixelAnglesSpanTheFieldOfView) {
  const SensorModel m(model(384));
  // Pinhole: tan(a_p) = (p + 0.5 - W/2) * 2 tan(FOV/2) / W; the outer edges at +-20 deg.
  const double edge = std::atan((383 + 0.5 - 192) * 2 * std::tan(20 * kDeg) / 384) / kDeg;
  EXPECT_NEAR(m.across_track_deg(383), edge, 1e-12);
  EXPECT_NEAR(m.across_track_deg(0), -edge, 1e-12);
  EXPECT_LT(m.across_track_deg(191), 0.0);
  EXPECT_GT(m.across_track_deg(192), 0.0);
  SensorModelConfig f = model(384);
  f.flip_across_track = true;
  EXPECT_NEAR(SensorModel(f).across_track_deg(0), edge, 1e-12);
}

TEST(SensorModel, LevelFlightNorthLooksStraightDownAtTheCentre) {
  const SensorModel m(model(5));  // odd: pixel 2 is on the optical axis
  const std::vector<double> v = views(m, {0, 0, 0});
  EXPECT_NEAR(v[6], 0.0, 1e-15);
  EXPECT_NEAR(v[7], 0.0, 1e-15);
  EXPECT_NEAR(v[8], 1.0, 1e-15);
  // Heading north, the right wing points east: a right pixel looks east, so w_s leans west.
  EXPECT_LT(v[12], 0.0);
  EXPECT_NEAR(v[13], 0.0, 1e-15);
  EXPECT_NEAR(std::atan2(-v[12], v[14]) / kDeg, m.across_track_deg(4), 1e-12);
}

TEST(SensorModel, RollPitchAndYawTiltTheViewAsTheAerospaceSequenceSays) {
  const SensorModel m(model(5));
  // Right wing down 10 deg: the belly (optical axis) swings to the left (west when heading
  // north), so w_s = (sin 10, 0, cos 10).
  std::vector<double> v = views(m, {10, 0, 0});
  EXPECT_NEAR(v[6], std::sin(10 * kDeg), 1e-15);
  EXPECT_NEAR(v[7], 0.0, 1e-15);
  EXPECT_NEAR(v[8], std::cos(10 * kDeg), 1e-15);
  // Nose up 5 deg: the axis looks ahead (north), w_s = (0, -sin 5, cos 5).
  v = views(m, {0, 5, 0});
  EXPECT_NEAR(v[6], 0.0, 1e-15);
  EXPECT_NEAR(v[7], -std::sin(5 * kDeg), 1e-15);
  EXPECT_NEAR(v[8], std::cos(5 * kDeg), 1e-15);
  // Heading east: the right wing points south, a right pixel's w_s leans north.
  v = views(m, {0, 0, 90});
  EXPECT_NEAR(v[12], 0.0, 1e-15);
  EXPECT_GT(v[13], 0.0);
  // A boresight roll is the same rotation as an attitude roll at zero yaw and pitch.
  SensorModelConfig b = model(5);
  b.boresight_roll_deg = 10;
  const std::vector<double> vb = views(SensorModel(b), {0, 0, 0});
  v = views(m, {10, 0, 0});
  for (std::size_t i = 0; i < v.size(); ++i) EXPECT_NEAR(vb[i], v[i], 1e-15);
}

TEST(SensorModel, ATiltedFacetHasItsNormalAsZ) {
  SensorModelConfig c = model(5);
  c.slope_deg = 30;
  c.aspect_deg = 90;  // facing east
  const SensorModel m(c);
  const Vec3d n = m.normal_enu();
  EXPECT_NEAR(n[0], 0.5, 1e-15);
  EXPECT_NEAR(n[2], std::cos(30 * kDeg), 1e-15);
  const Vec3d z = m.to_surface(n);
  EXPECT_NEAR(z[0], 0.0, 1e-15);
  EXPECT_NEAR(z[1], 0.0, 1e-15);
  EXPECT_NEAR(z[2], 1.0, 1e-15);
  // Orthonormal frame: lengths and angles are kept.
  const Vec3d a = m.to_surface({0.3, -0.4, 0.866});
  EXPECT_NEAR(std::hypot(a[0], a[1], a[2]), std::hypot(0.3, 0.4, 0.866), 1e-15);
  // The nadir view on the east-facing facet comes from 30 deg off its normal.
  const std::vector<double> v = views(m, {0, 0, 0});
  EXPECT_NEAR(std::acos(v[8]) / kDeg, 30.0, 1e-12);
  EXPECT_THROW(SensorModel(SensorModelConfig{0, 40}), std::invalid_argument);
  EXPECT_THROW(SensorModel(SensorModelConfig{8, 180}), std::invalid_argument);
}

}  // namespace
}  // namespace brdf::fw
