// The on-board ephemeris (firmware/geometry/solar_ephemeris.h) against the NREL SPA of the
// physics library (lut/physics/sun_position.h, +-0.0003 deg): over 1950-2050 at sampled times
// and places with the sun above the horizon, zenith and azimuth agree within 0.02 deg (azimuth
// where zenith >= 2 deg; at the zenith itself the azimuth is undefined and the direction of the
// sun is compared instead), and the stated bound of solar_ephemeris.h holds: 0.001 deg of arc
// and 0.001 deg in zenith. Fixed seed.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>

#include "firmware/geometry/solar_ephemeris.h"
#include "lut/physics/sun_position.h"

namespace {

constexpr double kDeg = 3.14159265358979323846 / 180.0;

double unix_seconds(double julian_day_ut) { return (julian_day_ut - 2440587.5) * 86400.0; }

TEST(SolarEphemerisVsSpa, WithinTwoHundredthsOfADegree1950To2050) {
  std::mt19937_64 rng(20240621);
  const double jd_1950 = 2433282.5;  // 1950-01-01T00:00Z
  const double jd_2051 = 2470172.5;  // 2051-01-01T00:00Z
  std::uniform_real_distribution<double> jd(jd_1950, jd_2051), lat(-89.0, 89.0), lon(-180.0, 180.0),
      height(0.0, 5000.0);
  const brdf::phys::RefractionAtmosphere atmosphere{};
  int compared = 0, azimuth_compared = 0;
  double worst_zenith = 0, worst_azimuth = 0, worst_arc = 0;
  for (int i = 0; i < 20000; ++i) {
    const double j = jd(rng), la = lat(rng), lo = lon(rng), h = height(rng);
    const auto spa = brdf::phys::sun_position_at_julian_day(j, la, lo, h, atmosphere);
    if (spa.zenith_deg >= 90.0) continue;  // sun below the horizon
    const auto fw = brdf::fw::sun_angles(unix_seconds(j), la, lo, h);
    ++compared;
    const double dz = std::abs(fw.zenith_deg - spa.zenith_deg);
    worst_zenith = std::max(worst_zenith, dz);
    EXPECT_LE(dz, 0.02) << "jd " << j << " lat " << la << " lon " << lo;
    // Angle between the two sun directions.
    const double z = spa.zenith_deg * kDeg, a = spa.azimuth_deg * kDeg;
    const double e = std::sin(z) * std::sin(a), n = std::sin(z) * std::cos(a), u = std::cos(z);
    const double c = std::clamp(e * fw.east + n * fw.north + u * fw.up, -1.0, 1.0);
    const double arc = std::atan2(std::hypot(e * fw.north - n * fw.east, n * fw.up - u * fw.north,
                                             u * fw.east - e * fw.up),
                                  c) /
                       kDeg;
    worst_arc = std::max(worst_arc, arc);
    EXPECT_LE(arc, 0.02) << "jd " << j << " lat " << la << " lon " << lo;
    if (spa.zenith_deg >= 2.0) {
      ++azimuth_compared;
      const double da = std::abs(std::remainder(fw.azimuth_deg - spa.azimuth_deg, 360.0));
      worst_azimuth = std::max(worst_azimuth, da);
      EXPECT_LE(da, 0.02) << "jd " << j << " lat " << la << " lon " << lo;
    }
  }
  EXPECT_GT(compared, 8000);
  EXPECT_GT(azimuth_compared, 9000);
  // The measured worst cases behind the error bound stated in solar_ephemeris.h.
  RecordProperty("worst_zenith_deg", std::to_string(worst_zenith));
  RecordProperty("worst_azimuth_deg", std::to_string(worst_azimuth));
  RecordProperty("worst_arc_deg", std::to_string(worst_arc));
  std::printf("compared %d (azimuth %d): worst zenith %.5f deg, azimuth %.5f deg, arc %.5f deg\n",
              compared, azimuth_compared, worst_zenith, worst_azimuth, worst_arc);
  EXPECT_LE(worst_zenith, 0.001);
  EXPECT_LE(worst_arc, 0.001);
}

}  // namespace
