// Sun position (NREL SPA, Reda & Andreas NREL/TP-560-34302 rev. 2008): the report's worked
// example, published almanac/textbook values, an independent IAU (ERFA) reference table and
// physical identities. Every tolerance is stated next to its reference.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <limits>
#include <random>
#include <string>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/sun_position.h"

namespace brdf::phys {
namespace {

double sind(double deg) { return std::sin(deg * kDegToRad); }
double cosd(double deg) { return std::cos(deg * kDegToRad); }
double tand(double deg) { return std::tan(deg * kDegToRad); }

// Signed smallest difference of two angles in degrees, in [-180, 180].
double angle_diff_deg(double a, double b) { return std::remainder(a - b, 360.0); }

// Angular separation (deg) of two directions given by zenith/azimuth in degrees, from the
// chord between the unit vectors (accurate for tiny angles, unlike acos of the dot product).
double separation_deg(double z1, double a1, double z2, double a2) {
  const double dx = sind(z1) * cosd(a1) - sind(z2) * cosd(a2);
  const double dy = sind(z1) * sind(a1) - sind(z2) * sind(a2);
  const double dz = cosd(z1) - cosd(z2);
  const double chord = std::sqrt(dx * dx + dy * dy + dz * dz);
  return 2.0 * std::asin(std::fmin(1.0, chord / 2.0)) * kRadToDeg;
}

SunPosition at(const std::string& iso, double lat, double lon, double elev = 0.0) {
  return sun_position(parse_iso8601_utc(iso), lat, lon, elev);
}

// ---------------------------------------------------------------------------------------------
// The report's worked example (section 4 and Table A5.1): 2003-10-17 12:30:30 local time at
// UTC-7, 39.742476 N 105.1786 W, 1830.14 m, 820 mbar, 11 C, delta T = 67 s, delta UT1 = 0,
// surface slope 30 deg and azimuth rotation -10 deg.
class SpaWorkedExample : public ::testing::Test {
 protected:
  static constexpr double kLat = 39.742476, kLon = -105.1786, kElev = 1830.14;
  SunPosition p = sun_position(parse_iso8601_utc("2003-10-17T12:30:30-07:00"), kLat, kLon, kElev,
                               RefractionAtmosphere{820.0, 11.0}, 67.0);
};

TEST_F(SpaWorkedExample, ZenithAndAzimuthMatchTheReportTo1e4Deg) {
  // Table A5.1: topocentric zenith 50.11162 deg (refracted at 820 mbar, 11 C), azimuth
  // 194.34024 deg. Tolerance 1e-4 deg (the printed digits).
  EXPECT_NEAR(p.apparent_zenith_deg, 50.11162, 1e-4);
  EXPECT_NEAR(p.azimuth_deg, 194.34024, 1e-4);
  // Table A5.1: e0 = 39.872046 deg without refraction, so zenith = 50.127954 deg (1e-6).
  EXPECT_NEAR(p.zenith_deg, 90.0 - 39.872046, 1e-6);
}

TEST_F(SpaWorkedExample, IntermediateQuantitiesMatchTableA51) {
  // Table A5.1 to its printed digits (tolerance = half a unit of the last digit, rounded up).
  EXPECT_NEAR(p.julian_day, 2452930.312847, 1e-6);
  EXPECT_NEAR(p.heliocentric_longitude_deg, 24.0182616917, 1e-10);
  EXPECT_NEAR(p.heliocentric_latitude_deg, -0.0001011219, 1e-10);
  EXPECT_NEAR(p.earth_sun_distance_au, 0.9965422974, 1e-10);
  EXPECT_NEAR(p.hour_angle_deg, 11.105900, 1e-5);
  EXPECT_NEAR(p.nutation_longitude_deg, -0.00399840, 1e-8);
  EXPECT_NEAR(p.nutation_obliquity_deg, 0.00166657, 1e-8);
  EXPECT_NEAR(p.true_obliquity_deg, 23.440465, 1e-6);
  EXPECT_NEAR(p.apparent_longitude_deg, 204.0085519281, 1e-10);
  EXPECT_NEAR(p.right_ascension_deg, 202.22741, 1e-5);
  EXPECT_NEAR(p.declination_deg, -9.31434, 1e-5);
  EXPECT_NEAR(p.topocentric_right_ascension_deg, 202.22704, 1e-5);
  EXPECT_NEAR(p.topocentric_declination_deg, -9.316179, 1e-6);
  EXPECT_NEAR(90.0 - p.apparent_zenith_deg, 39.888378, 1e-6);  // e, eq. 43
  EXPECT_EQ(p.delta_t_s, 67.0);
}

TEST_F(SpaWorkedExample, SurfaceIncidenceAngleMatchesTheReport) {
  // eq. 47 on the example's surface (slope omega = 30 deg, azimuth rotation gamma = -10 deg),
  // with the astronomers' azimuth Gamma = azimuth - 180: the report gives I = 25.18700 deg.
  const double gamma_astro = p.azimuth_deg - 180.0, omega = 30.0, rot = -10.0;
  const double z = p.apparent_zenith_deg;
  const double cos_i = cosd(z) * cosd(omega) + sind(omega) * sind(z) * cosd(gamma_astro - rot);
  EXPECT_NEAR(std::acos(cos_i) * kRadToDeg, 25.18700, 1e-4);
}

TEST_F(SpaWorkedExample, UnrefractedZenithIsIndependentOfTheAtmosphere) {
  // Refraction enters only apparent_zenith_deg (eqs. 42-44): the geometric zenith and the
  // azimuth are the same at 820 mbar / 11 C and at 1013.25 hPa / 12 C (exact).
  const SunPosition q =
      sun_position(parse_iso8601_utc("2003-10-17T19:30:30Z"), kLat, kLon, kElev, 67.0);
  EXPECT_EQ(q.zenith_deg, p.zenith_deg);
  EXPECT_EQ(q.azimuth_deg, p.azimuth_deg);
  // eq. 42 scales with P / (273 + T): (1013.25 / 285) / (820 / 284), to 1e-12 relative.
  const double ratio =
      (q.zenith_deg - q.apparent_zenith_deg) / (p.zenith_deg - p.apparent_zenith_deg);
  EXPECT_NEAR(ratio, (1013.25 / 285.0) / (820.0 / 284.0), 1e-12);
}

TEST_F(SpaWorkedExample, RefractionAgreesWithBennettsFormula) {
  // The refraction removed from the example (Table A5.1: e - e0 = 0.016332 deg) checked against
  // Bennett (1982), R = cot(h + 7.31 / (h + 4.4)) arcmin at the apparent altitude h, scaled by
  // the same P/1010 * 283/(273+T). Meeus (Astronomical Algorithms, ch. 16) states the two
  // formulas agree within 4 arcsec: tolerance 4".
  const double h = 90.0 - p.apparent_zenith_deg;
  const double scale = (820.0 / 1010.0) * (283.0 / (273.0 + 11.0));
  const double bennett_deg = scale / tand(h + 7.31 / (h + 4.4)) / 60.0;
  EXPECT_NEAR(p.zenith_deg - p.apparent_zenith_deg, bennett_deg, 4.0 / 3600.0);
  EXPECT_NEAR(p.zenith_deg - p.apparent_zenith_deg, 0.016332, 1e-6);
}

// ---------------------------------------------------------------------------------------------
TEST(SunPositionRefraction, Eq42AgreesWithBennettFromHorizonToZenith) {
  // Meeus ch. 16: Saemundsson's formula (SPA eq. 42) and Bennett's agree within 4 arcsec
  // (standard atmosphere 1010 hPa, 10 C). Checked for true altitudes 0..90 deg in 0.05 deg steps.
  for (double h = 0.0; h <= 90.0; h += 0.05) {
    const double de = spa_refraction_deg(h, 1010.0, 10.0);
    const double ha = h + de;
    const double bennett = 1.0 / tand(ha + 7.31 / (ha + 4.4)) / 60.0;
    ASSERT_NEAR(de, bennett, 4.0 / 3600.0) << "altitude " << h;
  }
  // At the horizon about 29 arcmin for the true altitude (34 arcmin for the apparent one).
  EXPECT_NEAR(spa_refraction_deg(0.0, 1010.0, 10.0) * 60.0, 29.0, 0.2);
  // No atmosphere, no refraction.
  EXPECT_EQ(spa_refraction_deg(10.0, 0.0, 10.0), 0.0);
}

TEST(SunPositionRefraction, AppliedOnlyWhileTheUpperLimbCanBeSeen) {
  // SPA applies eq. 42 for e0 >= -(0.26667 + 0.5667) deg and none below: a sun 1 deg below the
  // horizon has apparent == geometric zenith; at e0 = -0.5 deg refraction lifts it by
  // eq. 42's value there (0.54 deg at 1013.25 hPa, 12 C). Scan one evening at 40 N.
  const double jd0 = julian_day(parse_iso8601_utc("2021-03-20T22:30:00Z"));  // sunset ~23:10Z
  bool saw_refracted_below = false, saw_unrefracted_below = false;
  for (int k = 0; k < 90; ++k) {
    const SunPosition p = sun_position_at_julian_day(jd0 + k / 1440.0, 40.0, -75.0, 0.0, {});
    const double e0 = 90.0 - p.zenith_deg;
    if (e0 < -0.83337) {
      EXPECT_EQ(p.apparent_zenith_deg, p.zenith_deg) << e0;
      saw_unrefracted_below = true;
    } else {
      EXPECT_NEAR(p.zenith_deg - p.apparent_zenith_deg, spa_refraction_deg(e0, 1013.25, 12.0),
                  1e-12);
      if (e0 < 0.0) saw_refracted_below = true;
    }
  }
  EXPECT_TRUE(saw_refracted_below);
  EXPECT_TRUE(saw_unrefracted_below);
}

TEST(SunPositionRefraction, RejectsThePoleOfTheFormulaAndBadAtmospheres) {
  EXPECT_THROW(spa_refraction_deg(-5.11, 1010.0, 10.0), InputError);
  EXPECT_THROW(spa_refraction_deg(std::nan(""), 1010.0, 10.0), InputError);
  EXPECT_THROW(spa_refraction_deg(10.0, -1.0, 10.0), InputError);
  EXPECT_THROW(spa_refraction_deg(10.0, 1010.0, -273.0), InputError);
  const UtcTime t = parse_iso8601_utc("2003-10-17T19:30:30Z");
  try {
    sun_position(t, 40.0, 0.0, 0.0, RefractionAtmosphere{std::nan(""), 12.0});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("pressure_hPa"), std::string::npos) << e.what();
  }
  try {
    sun_position(t, 40.0, 0.0, 0.0, RefractionAtmosphere{1013.25, -300.0});
    FAIL() << "no throw";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("temperature_degC"), std::string::npos) << e.what();
  }
}

// ---------------------------------------------------------------------------------------------
// Independent reference: ERFA 2.0 (the IAU SOFA algorithms), with UT1 = UTC and the listed
// TT - UT1: Earth from eraEpv00, annual aberration eraAb with the barycentric velocity,
// IAU 2006/2000A bias-precession-nutation eraPnm06a, sidereal time eraGst06a, observer on
// WGS84 (eraGd2gc), geometric (unrefracted) topocentric zenith and azimuth east of north.
// SPA states +-0.0003 deg; tolerance 0.0005 deg in zenith, in on-sky azimuth
// (azimuth difference times sin(zenith)) and in geocentric right ascension and declination.
struct ErfaCase {
  const char* utc;
  double lat_deg, lon_deg, elev_m, delta_t_s;
  double zenith_deg, azimuth_deg, ra_deg, dec_deg;
};

// clang-format off
constexpr ErfaCase kErfaCases[] = {
    {"1950-01-01T00:00:00Z", 0.0, 0.0, 0.0, 29.1, 156.916799, 181.900652, 280.884763, -23.070741},
    {"1955-08-15T13:00:00Z", -22.9068, -43.1729, 10.0, 31.1, 46.907018, 40.525201, 144.294165, 14.203091},
    {"1969-07-20T20:17:40Z", 28.5729, -80.649, 3.0, 39.5, 38.994397, 267.912011, 120.001848, 20.584888},
    {"1978-11-30T22:30:00Z", 64.1466, -21.9426, 30.0, 48.5, 129.465049, 306.914532, 246.624951, -21.700938},
    {"1987-01-27T00:00:00Z", -33.8688, 151.2093, 58.0, 55.3, 32.237905, 69.987214, 308.886630, -18.651599},
    {"1990-05-05T05:05:05Z", 90.0, 0.0, 0.0, 56.9, 73.824773, 77.093841, 41.992659, 16.177546},
    {"2000-01-01T12:00:00Z", 51.4769, -0.0005, 46.0, 63.8, 74.515222, 179.215206, 281.278385, -23.032430},
    {"2003-10-17T19:30:30Z", 39.742476, -105.1786, 1830.14, 67.0, 50.127939, 194.340199, 202.227443, -9.314331},
    {"2008-12-31T23:59:59.5Z", -90.0, 0.0, 2835.0, 65.5, 66.993791, 180.859543, 281.637201, -23.008489},
    {"2012-06-21T04:00:00Z", 78.2232, 15.6267, 10.0, 66.6, 70.037493, 70.679013, 90.210391, 23.436031},
    {"2015-03-20T09:45:00Z", 0.0, 0.0, 0.0, 67.6, 35.646294, 90.367523, 359.505826, -0.214176},
    {"2021-12-21T15:59:00Z", -77.846, 166.676, 24.0, 69.3, 75.124284, 136.149181, 269.999763, -23.437478},
    {"2024-04-08T18:18:00Z", 25.29, -104.138, 1800.0, 69.2, 20.128262, 149.835805, 17.904142, 7.591668},
    {"2035-09-02T01:56:00Z", 39.9042, 116.4074, 44.0, 75.0, 44.355753, 126.526237, 161.030815, 8.019272},
    {"2044-02-29T06:00:00Z", 19.8207, -155.4681, 4205.0, 85.0, 112.712781, 269.789340, 341.809781, -7.706600},
    {"2050-12-31T23:59:59Z", 45.0, 180.0, 200.0, 93.0, 68.021980, 179.194592, 281.417243, -23.015650},
    {"2050-06-21T12:00:00Z", -45.0, -180.0, -400.0, 93.0, 158.427680, 181.195022, 90.366504, 23.430336},
};
// clang-format on

TEST(SunPositionErfaReference, ZenithAzimuthAndEquatorialCoordinatesWithin5e4Deg) {
  double worst_zenith = 0, worst_azimuth = 0;
  for (const ErfaCase& c : kErfaCases) {
    const SunPosition p =
        sun_position(parse_iso8601_utc(c.utc), c.lat_deg, c.lon_deg, c.elev_m, c.delta_t_s);
    worst_zenith = std::max(worst_zenith, std::fabs(p.zenith_deg - c.zenith_deg));
    worst_azimuth = std::max(worst_azimuth, std::fabs(angle_diff_deg(p.azimuth_deg, c.azimuth_deg) *
                                                      sind(c.zenith_deg)));
    EXPECT_NEAR(p.zenith_deg, c.zenith_deg, 5e-4) << c.utc;
    EXPECT_NEAR(angle_diff_deg(p.azimuth_deg, c.azimuth_deg) * sind(c.zenith_deg), 0.0, 5e-4)
        << c.utc;
    EXPECT_NEAR(angle_diff_deg(p.right_ascension_deg, c.ra_deg), 0.0, 5e-4) << c.utc;
    EXPECT_NEAR(p.declination_deg, c.dec_deg, 5e-4) << c.utc;
    EXPECT_LT(separation_deg(p.zenith_deg, p.azimuth_deg, c.zenith_deg, c.azimuth_deg), 5e-4)
        << c.utc;
  }
  std::printf(
      "[ measured ] ERFA, %zu cases 1950-2050: worst zenith %.2g deg, on-sky azimuth %.2g "
      "deg (bound 5e-4)\n",
      std::size(kErfaCases), worst_zenith, worst_azimuth);
}

TEST(SunPositionErfaReference, BuiltInDeltaTChangesTheResultByLessThan0p002Deg) {
  // Without delta_t_s the Espenak-Meeus Delta T is used; its difference from the tabulated one
  // is a few seconds at most, i.e. < 1.2e-5 deg/s * 10 s. Tolerance 0.0005 + 0.0002 deg.
  for (const ErfaCase& c : kErfaCases) {
    const SunPosition p = sun_position(parse_iso8601_utc(c.utc), c.lat_deg, c.lon_deg, c.elev_m);
    EXPECT_NEAR(p.zenith_deg, c.zenith_deg, 7e-4) << c.utc;
    EXPECT_NEAR(angle_diff_deg(p.azimuth_deg, c.azimuth_deg) * sind(c.zenith_deg), 0.0, 7e-4)
        << c.utc;
  }
}

// ---------------------------------------------------------------------------------------------
// Meeus, Astronomical Algorithms (2nd ed.), example 25.b (full VSOP87) and 28.a: 1992 October
// 13.0 TD. Earth L = 19.907372 deg, R = 0.99760775 au; apparent sun alpha = 198.378178 deg,
// delta = -7.783871 deg (these include the FK5 correction of -0.09", 2.5e-5 deg, that SPA
// omits); equation of time +13 min 42.6 s.
TEST(SunPositionMeeus, Example25bAnd28aOctober13th1992) {
  const double delta_t = 59.0;  // Meeus uses TD directly: pick UT = TD - 59 s
  const double jd_ut = 2448908.5 - delta_t / 86400.0;
  const SunPosition p = sun_position_at_julian_day(jd_ut, 0.0, 0.0, 0.0, {}, delta_t);
  EXPECT_NEAR(p.heliocentric_longitude_deg, 19.907372, 2e-6);  // truncated tables: 2e-6 deg
  EXPECT_NEAR(p.earth_sun_distance_au, 0.99760775, 2e-8);
  EXPECT_NEAR(p.right_ascension_deg, 198.378178, 5e-5);  // FK5 2.5e-5 + truncation
  EXPECT_NEAR(p.declination_deg, -7.783871, 2e-5);
  EXPECT_NEAR(p.equation_of_time_min, 13.0 + 42.6 / 60.0, 0.1 / 60.0);  // printed to 0.1 s
}

// Meeus ch. 25 low-accuracy solar coordinates (stated accuracy 0.01 deg) and Smart's equation
// of time (Meeus eq. 28.3), written out independently here.
struct LowAccuracySun {
  double ra_deg, dec_deg, eot_min;
};

LowAccuracySun meeus_low_accuracy_sun(double jde) {
  const double T = (jde - 2451545.0) / 36525.0;
  const double L0 = 280.46646 + T * (36000.76983 + T * 0.0003032);      // eq. 25.2
  const double M = 357.52911 + T * (35999.05029 - T * 0.0001537);       // eq. 25.3
  const double e = 0.016708634 - T * (0.000042037 + T * 0.0000001267);  // eq. 25.4
  const double C = (1.914602 - T * (0.004817 + T * 0.000014)) * sind(M) +
                   (0.019993 - T * 0.000101) * sind(2 * M) + 0.000289 * sind(3 * M);
  const double omega = 125.04 - 1934.136 * T;
  const double lambda = L0 + C - 0.00569 - 0.00478 * sind(omega);
  const double eps0 = 23.0 + 26.0 / 60.0 + 21.448 / 3600.0 -
                      (46.8150 * T + 0.00059 * T * T - 0.001813 * T * T * T) / 3600.0;  // eq. 22.2
  const double eps = eps0 + 0.00256 * cosd(omega);                                      // eq. 25.8
  LowAccuracySun out{};
  out.ra_deg = std::atan2(cosd(eps) * sind(lambda), cosd(lambda)) * kRadToDeg;  // eq. 25.6
  out.dec_deg = std::asin(sind(eps) * sind(lambda)) * kRadToDeg;                // eq. 25.7
  const double y = tand(eps0 / 2.0) * tand(eps0 / 2.0);
  const double E = y * sind(2 * L0) - 2 * e * sind(M) + 4 * e * y * sind(M) * cosd(2 * L0) -
                   0.5 * y * y * sind(4 * L0) - 1.25 * e * e * sind(2 * M);  // eq. 28.3 (rad)
  out.eot_min = E * kRadToDeg * 4.0;
  return out;
}

TEST(SunPositionMeeus, LowAccuracyHelperReproducesExample25a) {
  // Meeus example 25.a (1992 Oct 13.0 TD): alpha = 198.38083, delta = -7.78507 deg; the helper
  // below is checked against its own published example first (1e-4 deg).
  const LowAccuracySun s = meeus_low_accuracy_sun(2448908.5);
  EXPECT_NEAR(s.ra_deg + 360.0, 198.38083, 1e-4);
  EXPECT_NEAR(s.dec_deg, -7.78507, 1e-4);
}

TEST(SunPositionMeeus, AgreesWithLowAccuracyAlgorithmOver1950To2050) {
  // Meeus ch. 25: 0.01 deg accuracy; eq. 28.3: equation of time to about 0.1 min.
  std::mt19937_64 rng(20240611);
  const double jd_lo = julian_day(parse_iso8601_utc("1950-01-01T00:00:00Z"));
  const double jd_hi = julian_day(parse_iso8601_utc("2051-01-01T00:00:00Z"));
  std::uniform_real_distribution<double> jd(jd_lo, jd_hi);
  for (int k = 0; k < 400; ++k) {
    const SunPosition p = sun_position_at_julian_day(jd(rng), 0.0, 0.0, 0.0, {});
    const LowAccuracySun s = meeus_low_accuracy_sun(p.julian_ephemeris_day);
    ASSERT_NEAR(angle_diff_deg(p.right_ascension_deg, s.ra_deg), 0.0, 0.01) << p.julian_day;
    ASSERT_NEAR(p.declination_deg, s.dec_deg, 0.01) << p.julian_day;
    ASSERT_NEAR(p.equation_of_time_min, s.eot_min, 0.1) << p.julian_day;
  }
}

TEST(SunPositionMeeus, EquationOfTimeExtremesOfTheYear) {
  // Almanac extremes of the equation of time: about +16.4 min near November 3 and -14.2 min
  // near February 11 (+-0.1 min, +-3 days).
  const double jd0 = julian_day(parse_iso8601_utc("2021-01-01T12:00:00Z"));
  double eot_max = -1e9, eot_min = 1e9, jd_max = 0, jd_min = 0;
  for (int d = 0; d < 365; ++d) {
    const SunPosition p = sun_position_at_julian_day(jd0 + d, 0.0, 0.0, 0.0, {});
    if (p.equation_of_time_min > eot_max) {
      eot_max = p.equation_of_time_min;
      jd_max = jd0 + d;
    }
    if (p.equation_of_time_min < eot_min) {
      eot_min = p.equation_of_time_min;
      jd_min = jd0 + d;
    }
  }
  EXPECT_NEAR(eot_max, 16.4, 0.1);
  EXPECT_NEAR(eot_min, -14.2, 0.1);
  EXPECT_NEAR(jd_max, julian_day(parse_iso8601_utc("2021-11-03T12:00:00Z")), 3.0);
  EXPECT_NEAR(jd_min, julian_day(parse_iso8601_utc("2021-02-11T12:00:00Z")), 3.0);
}

// ---------------------------------------------------------------------------------------------
// Equinox and solstice instants (UTC, to the minute; US Naval Observatory "Earth's Seasons").
// By definition the apparent geocentric longitude is then 0/90/180/270 deg: the sun moves
// 0.00068 deg per minute, so half a minute of rounding allows 0.0004 deg; tolerance 0.001 deg.
struct Season {
  const char* utc;
  double lambda_deg;
};
constexpr Season kSeasons[] = {
    {"1990-03-20T21:19:00Z", 0.0},   {"1990-06-21T15:33:00Z", 90.0},
    {"1990-09-23T06:56:00Z", 180.0}, {"1990-12-22T03:07:00Z", 270.0},
    {"2000-03-20T07:35:00Z", 0.0},   {"2000-06-21T01:48:00Z", 90.0},
    {"2000-09-22T17:27:00Z", 180.0}, {"2000-12-21T13:37:00Z", 270.0},
    {"2010-03-20T17:32:00Z", 0.0},   {"2010-06-21T11:28:00Z", 90.0},
    {"2010-09-23T03:09:00Z", 180.0}, {"2010-12-21T23:38:00Z", 270.0},
    {"2020-03-20T03:50:00Z", 0.0},   {"2020-06-20T21:44:00Z", 90.0},
    {"2020-09-22T13:31:00Z", 180.0}, {"2020-12-21T10:02:00Z", 270.0},
};

TEST(SunPositionSeasons, DeclinationAtEquinoxesAndSolstices) {
  for (const Season& s : kSeasons) {
    const SunPosition p = at(s.utc, 0.0, 0.0);
    EXPECT_NEAR(angle_diff_deg(p.apparent_longitude_deg, s.lambda_deg), 0.0, 1e-3) << s.utc;
    // Mean obliquity from IAU 2006 (Capitaine et al. 2003, 84381.406" - 46.836769" T), an
    // independent formula; nutation in obliquity is at most 9.2" = 0.0026 deg. Declination at
    // the solstice is +-epsilon: tolerance 0.003 deg; and +-23.44 within 0.01 deg.
    const double T = (p.julian_ephemeris_day - 2451545.0) / 36525.0;
    const double eps_iau2006 = (84381.406 - 46.836769 * T) / 3600.0;
    if (s.lambda_deg == 0.0 || s.lambda_deg == 180.0) {
      EXPECT_NEAR(p.declination_deg, 0.0, 1e-3) << s.utc;  // 0.4 deg/day * 0.5 min
    } else {
      const double sign = s.lambda_deg == 90.0 ? 1.0 : -1.0;
      EXPECT_NEAR(p.declination_deg, sign * eps_iau2006, 3e-3) << s.utc;
      EXPECT_NEAR(p.declination_deg, sign * 23.44, 0.01) << s.utc;
      // eq. 31 at lambda = 90 / 270 deg: delta = +-epsilon + beta (beta = -B, up to 1"),
      // to second order in the 0.0004 deg of lambda rounding: 1e-6 deg.
      EXPECT_NEAR(p.declination_deg, sign * p.true_obliquity_deg - p.heliocentric_latitude_deg,
                  1e-6)
          << s.utc;
      // A solstice is the extreme of the declination: a day before and after it is smaller.
      const double jd = p.julian_day;
      for (double dd : {-1.0, 1.0}) {
        const SunPosition q = sun_position_at_julian_day(jd + dd, 0.0, 0.0, 0.0, {});
        EXPECT_LT(sign * q.declination_deg, sign * p.declination_deg) << s.utc << dd;
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------
// Identities of the sky.
TEST(SunPositionIdentities, SunAtTheZenithOfTheSubsolarPoint) {
  // The subsolar point is at geodetic latitude = declination (the vertical is parallel to the
  // direction of declination phi) and where local apparent solar time is noon:
  // longitude = -15 * (UT - 12 h + EoT). This ties the equation of time (eqs. A1-A2) to the
  // sidereal-time hour angle (eqs. 28-32). Parallax at the zenith is 0; tolerance 0.002 deg
  // (a 0.01 s EoT error is 0.00004 deg).
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> jd(julian_day(parse_iso8601_utc("1950-01-01T00:00:00Z")),
                                            julian_day(parse_iso8601_utc("2050-12-31T00:00:00Z")));
  for (int k = 0; k < 200; ++k) {
    const double J = jd(rng);
    const SunPosition g = sun_position_at_julian_day(J, 0.0, 0.0, 0.0, {});
    const double ut_h = (J + 0.5 - std::floor(J + 0.5)) * 24.0;
    const double lon = std::remainder(-15.0 * (ut_h - 12.0 + g.equation_of_time_min / 60.0), 360.0);
    const SunPosition p = sun_position_at_julian_day(J, g.declination_deg, lon, 0.0, {});
    ASSERT_LT(p.zenith_deg, 2e-3) << J;
  }
}

TEST(SunPositionIdentities, SolarNoonAzimuthIs180AtNorthernMidLatitudes) {
  // Local apparent noon from the equation of time: UT = 12 h - lon/15 - EoT. North of the
  // subsolar latitude the sun then stands due south (azimuth 180) at zenith phi - delta'.
  // EoT agrees with the sidereal-time hour angle to 0.002 deg (subsolar-point test above);
  // at the meridian dA/dH = cos(delta) / sin(z), which sets the azimuth tolerance. The
  // zenith is second order in the hour angle: 1e-4 deg.
  const char* days[] = {"2001-01-15", "2005-04-01", "2013-06-21", "2027-08-30", "2040-11-05"};
  for (const char* day : days) {
    for (double lat : {30.0, 39.742476, 47.5, 60.0}) {
      for (double lon : {-105.1786, 2.35, 139.7}) {
        double jd_noon =
            julian_day(parse_iso8601_utc(std::string(day) + "T12:00:00Z")) - lon / 360.0;
        for (int it = 0; it < 2; ++it) {  // EoT at noon, not at 12 UT
          const SunPosition g = sun_position_at_julian_day(jd_noon, lat, lon, 0.0, {});
          jd_noon = julian_day(parse_iso8601_utc(std::string(day) + "T12:00:00Z")) - lon / 360.0 -
                    g.equation_of_time_min / 1440.0;
        }
        const SunPosition p = sun_position_at_julian_day(jd_noon, lat, lon, 0.0, {});
        const double az_tol = 2e-3 * cosd(p.declination_deg) / sind(p.zenith_deg);
        EXPECT_NEAR(p.azimuth_deg, 180.0, az_tol) << day << " lat " << lat << " lon " << lon;
        EXPECT_NEAR(p.zenith_deg, lat - p.topocentric_declination_deg, 1e-4) << day << lat;
      }
    }
  }
}

// Time (Julian day) in [lo, hi] where the geometric zenith crosses 90 deg, by bisection.
double horizon_crossing(double lo, double hi, double lat, double lon) {
  const bool rising = sun_position_at_julian_day(lo, lat, lon, 0.0, {}).zenith_deg > 90.0;
  for (int it = 0; it < 60; ++it) {
    const double mid = 0.5 * (lo + hi);
    const bool below = sun_position_at_julian_day(mid, lat, lon, 0.0, {}).zenith_deg > 90.0;
    ((below == rising) ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(SunPositionIdentities, SunriseAndSunsetAzimuthsAreSymmetricAtTheSolstice) {
  // With the declination stationary (June solstice 2020), rise and set are mirror images about
  // the meridian: A_rise + A_set = 360 deg. On the geometric horizon cos(A) = sin(delta)/cos(phi)
  // (spherical triangle pole-zenith-sun). Tolerances 0.01 deg (parallax 0.0024 deg).
  const double lon = 0.0;
  for (double lat : {0.0, 20.0, 40.0, 55.0, -35.0}) {
    const double jd_noon = julian_day(parse_iso8601_utc("2020-06-20T12:00:00Z"));
    const double t_rise = horizon_crossing(jd_noon - 0.5, jd_noon, lat, lon);
    const double t_set = horizon_crossing(jd_noon, jd_noon + 0.5, lat, lon);
    const SunPosition r = sun_position_at_julian_day(t_rise, lat, lon, 0.0, {});
    const SunPosition s = sun_position_at_julian_day(t_set, lat, lon, 0.0, {});
    EXPECT_NEAR(r.azimuth_deg + s.azimuth_deg, 360.0, 0.01) << lat;
    const double a_expected = std::acos(sind(r.declination_deg) / cosd(lat)) * kRadToDeg;
    EXPECT_NEAR(r.azimuth_deg, a_expected, 0.01) << lat;
    EXPECT_NEAR(s.azimuth_deg, 360.0 - a_expected, 0.01) << lat;
    // And they straddle local noon symmetrically (0.5 min).
    EXPECT_NEAR(
        0.5 * (t_rise + t_set) - jd_noon,
        -sun_position_at_julian_day(jd_noon, lat, lon, 0.0, {}).equation_of_time_min / 1440.0,
        0.5 / 1440.0)
        << lat;
  }
}

TEST(SunPositionIdentities, ZenithIsContinuousAndBounded) {
  // Over one day in 5 min steps the sun moves at most 15 deg/h * 5 min = 1.25 deg on the sky.
  const double jd0 = julian_day(parse_iso8601_utc("2037-09-09T00:00:00Z"));
  SunPosition prev = sun_position_at_julian_day(jd0, -12.0, 45.0, 100.0, {});
  for (int k = 1; k <= 288; ++k) {
    const SunPosition p = sun_position_at_julian_day(jd0 + k / 288.0, -12.0, 45.0, 100.0, {});
    ASSERT_GE(p.zenith_deg, 0.0);
    ASSERT_LE(p.zenith_deg, 180.0);
    ASSERT_GE(p.azimuth_deg, 0.0);
    ASSERT_LT(p.azimuth_deg, 360.0);
    ASSERT_LT(separation_deg(p.zenith_deg, p.azimuth_deg, prev.zenith_deg, prev.azimuth_deg), 1.26);
    prev = p;
  }
}

// ---------------------------------------------------------------------------------------------
// Hard cases.
TEST(SunPositionHardCases, PolarNightAndMidnightSun) {
  // 80 N at the December solstice: the sun never rises; its smallest zenith, at local noon, is
  // phi - delta = 103.44 deg. 80 S on the same day has the midnight sun: its largest zenith,
  // at local midnight, is 180 - |phi| - |delta| = 76.56 deg. Sampled every 5 min (0.002 deg
  // from the true extreme) with parallax <= 0.0025 deg: tolerance 0.01 deg.
  const double jd0 = julian_day(parse_iso8601_utc("2020-12-21T00:00:00Z"));
  double zmin_n = 1e9, zmax_s = -1e9;
  for (int k = 0; k < 288; ++k) {
    const SunPosition n = sun_position_at_julian_day(jd0 + k / 288.0, 80.0, 10.0, 0.0, {});
    const SunPosition s = sun_position_at_julian_day(jd0 + k / 288.0, -80.0, 10.0, 0.0, {});
    EXPECT_GT(n.zenith_deg, 90.0);
    EXPECT_EQ(n.apparent_zenith_deg, n.zenith_deg);  // far below the horizon: no refraction
    EXPECT_LT(s.zenith_deg, 90.0);
    zmin_n = std::fmin(zmin_n, n.zenith_deg);
    zmax_s = std::fmax(zmax_s, s.zenith_deg);
  }
  const double dec = at("2020-12-21T12:00:00Z", 0.0, 0.0).declination_deg;
  EXPECT_NEAR(zmin_n, 80.0 - dec, 0.01);
  EXPECT_NEAR(zmax_s, 180.0 - 80.0 + dec, 0.01);
}

TEST(SunPositionHardCases, BelowTheHorizonIsAnOrdinaryResult) {
  // Local midnight at 40 N near the March equinox: zenith ~ 90 + 50 = 140 deg, sun due north.
  const SunPosition p = at("2021-03-20T05:00:00Z", 40.0, -75.0);
  EXPECT_GT(p.zenith_deg, 135.0);
  EXPECT_LT(p.zenith_deg, 145.0);
  EXPECT_NEAR(angle_diff_deg(p.azimuth_deg, 0.0), 0.0, 5.0);
  EXPECT_EQ(p.apparent_zenith_deg, p.zenith_deg);
}

TEST(SunPositionHardCases, PolesGiveConstantZenithAndTheAtan2Azimuth) {
  // At a pole the zenith is 90 -+ delta all day (the hour angle drops out of eq. 41) plus the
  // parallax rho * xi * sin(z), rho = b/a = 0.99664719 the polar radius in equatorial radii and
  // xi = 8.794"/R; and eq. 45's atan2 form still defines the azimuth relative to the given
  // longitude's meridian: at 90 N, Gamma = H' (tan(delta') cos(phi) vanishes), so
  // azimuth = H' + 180; at 90 S, azimuth = 360 - H'. June solstice, declination stationary:
  // zenith constant to 0.001 deg over the day.
  const double jd0 = julian_day(parse_iso8601_utc("2020-06-20T21:44:00Z"));
  for (double lat : {90.0, -90.0}) {
    const SunPosition p0 = sun_position_at_julian_day(jd0, lat, 0.0, 0.0, {});
    const double z0 = p0.zenith_deg;
    const double z_geo = lat > 0 ? 90.0 - p0.declination_deg : 90.0 + p0.declination_deg;
    const double xi_deg = 8.794 / 3600.0 / p0.earth_sun_distance_au;
    EXPECT_NEAR(z0, z_geo + 0.99664719 * xi_deg * sind(z_geo), 1e-6);
    for (int k = 0; k < 24; ++k) {
      const SunPosition p = sun_position_at_julian_day(jd0 + (k - 12) / 48.0, lat, 30.0, 0.0, {});
      EXPECT_NEAR(p.zenith_deg, z0, 1e-3) << lat << " " << k;
      ASSERT_TRUE(std::isfinite(p.azimuth_deg));
      const double expected =
          lat > 0 ? p.topocentric_hour_angle_deg + 180.0 : 360.0 - p.topocentric_hour_angle_deg;
      EXPECT_NEAR(angle_diff_deg(p.azimuth_deg, expected), 0.0, 1e-9) << lat << " " << k;
    }
  }
}

TEST(SunPositionHardCases, FirstAndLastInstantsOfTheAccuracySpan) {
  // 1950-01-01T00:00:00Z and 2050-12-31T23:59:59Z are in the ERFA table above with a given
  // Delta T; here with the built-in one. Espenak-Meeus give 29.07 s at 1950.0 (observed 29.15)
  // and 93 s at 2050.0, rising by < 2.1 s/yr. Declination (ERFA) within 0.001 deg.
  const SunPosition a = at("1950-01-01T00:00:00Z", 0.0, 0.0);
  const SunPosition b = at("2050-12-31T23:59:59Z", 45.0, 180.0, 200.0);
  EXPECT_NEAR(a.delta_t_s, 29.1, 0.1);
  EXPECT_GT(b.delta_t_s, 93.0);
  EXPECT_LT(b.delta_t_s, 93.0 + 2.1);
  EXPECT_NEAR(a.declination_deg, -23.070741, 1e-3);
  EXPECT_NEAR(b.declination_deg, -23.015650, 1e-3);
}

TEST(SunPositionHardCases, OutOfRangeObserverIsRejectedNamingTheField) {
  const UtcTime t = parse_iso8601_utc("2003-10-17T19:30:30Z");
  auto expect_field = [&](double lat, double lon, double elev, const char* field) {
    try {
      sun_position(t, lat, lon, elev);
      ADD_FAILURE() << "no throw for " << field;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  expect_field(90.000001, 0.0, 0.0, "latitude_deg");
  expect_field(-91.0, 0.0, 0.0, "latitude_deg");
  expect_field(std::nan(""), 0.0, 0.0, "latitude_deg");
  expect_field(0.0, 180.5, 0.0, "longitude_deg");
  expect_field(0.0, -181.0, 0.0, "longitude_deg");
  expect_field(0.0, std::nan(""), 0.0, "longitude_deg");
  expect_field(0.0, 0.0, std::nan(""), "elevation_m");
  expect_field(0.0, 0.0, std::numeric_limits<double>::infinity(), "elevation_m");
  // The limits themselves are valid.
  EXPECT_NO_THROW(sun_position(t, 90.0, 180.0, 0.0));
  EXPECT_NO_THROW(sun_position(t, -90.0, -180.0, -400.0));
  // delta T and the time span of SPA.
  EXPECT_THROW(sun_position(t, 0.0, 0.0, 0.0, std::nan("")), InputError);
  EXPECT_THROW(sun_position(t, 0.0, 0.0, 0.0, 2e5), InputError);
  UtcTime early = t;
  early.year = -2001;
  EXPECT_THROW(sun_position(early, 0.0, 0.0, 0.0), InputError);
  UtcTime late = t;
  late.year = 6001;
  EXPECT_THROW(sun_position(late, 0.0, 0.0, 0.0), InputError);
  EXPECT_THROW(sun_position_at_julian_day(1e9, 0.0, 0.0, 0.0, {}), InputError);
}

// ---------------------------------------------------------------------------------------------
// Error bounds stated in the header.
TEST(SunPositionErrorBounds, UtcForUt1AndDeltaTSensitivity) {
  // |UT1 - UTC| < 0.9 s turns the sky by at most 0.9 s * 15.04"/s = 0.00376 deg, and a Delta T
  // error of 100 s moves the sun along the ecliptic by at most 100 s * 1.14e-5 deg/s
  // = 0.00114 deg (the sidereal time uses UT and does not move).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> jd(julian_day(parse_iso8601_utc("1950-01-01T00:00:00Z")),
                                            julian_day(parse_iso8601_utc("2050-12-31T00:00:00Z")));
  std::uniform_real_distribution<double> lat(-89.0, 89.0), lon(-180.0, 180.0);
  for (int k = 0; k < 200; ++k) {
    const double J = jd(rng), la = lat(rng), lo = lon(rng);
    const SunPosition p = sun_position_at_julian_day(J, la, lo, 0.0, {}, 60.0);
    const SunPosition q = sun_position_at_julian_day(J + 0.9 / 86400.0, la, lo, 0.0, {}, 60.0);
    const SunPosition r = sun_position_at_julian_day(J, la, lo, 0.0, {}, 160.0);
    ASSERT_LT(separation_deg(p.zenith_deg, p.azimuth_deg, q.zenith_deg, q.azimuth_deg), 0.0038);
    ASSERT_LT(separation_deg(p.zenith_deg, p.azimuth_deg, r.zenith_deg, r.azimuth_deg), 0.0012);
  }
}

// ---------------------------------------------------------------------------------------------
// Delta T (Espenak-Meeus) against the observed values (IERS / USNO historical Delta T, s).
TEST(SunPositionDeltaT, MatchesObservedValues) {
  struct Obs {
    double year, delta_t_s, tol_s;
  };
  // Tolerance 0.1 s through 2005 (the fit span), then the drift of the 2006 extrapolation.
  const Obs obs[] = {{1950.0, 29.15, 0.1}, {1960.0, 33.15, 0.1}, {1970.0, 40.18, 0.1},
                     {1980.0, 50.54, 0.1}, {1990.0, 56.86, 0.1}, {2000.0, 63.83, 0.1},
                     {2005.0, 64.69, 0.1}, {2010.0, 66.07, 1.0}, {2015.0, 67.64, 1.5},
                     {2020.0, 69.36, 2.5}};
  for (const Obs& o : obs)
    EXPECT_NEAR(delta_t_espenak_meeus_s(o.year), o.delta_t_s, o.tol_s) << o.year;
}

TEST(SunPositionDeltaT, ExpressionsMeetAtTheirBoundaries) {
  // Espenak-Meeus spans meet within a fraction of a second (largest at 1600: 0.25 s).
  for (double y : {-500.0, 500.0, 1600.0, 1700.0, 1800.0, 1860.0, 1900.0, 1920.0, 1941.0, 1961.0,
                   1986.0, 2005.0, 2050.0, 2150.0}) {
    const double below = delta_t_espenak_meeus_s(std::nextafter(y, -1e9));
    EXPECT_NEAR(delta_t_espenak_meeus_s(y), below, 0.3) << y;
  }
  // Long-term parabola: -20 + 32 u^2 s, u = (y - 1820)/100 (exact outside -500..2150).
  EXPECT_DOUBLE_EQ(delta_t_espenak_meeus_s(-1000.0), -20.0 + 32.0 * 28.2 * 28.2);
  EXPECT_DOUBLE_EQ(delta_t_espenak_meeus_s(3000.0), -20.0 + 32.0 * 11.8 * 11.8);
  EXPECT_THROW(delta_t_espenak_meeus_s(std::nan("")), InputError);
}

// ---------------------------------------------------------------------------------------------
// Julian day (eq. 4).
TEST(SunPositionJulianDay, MeeusChapter7Table) {
  // Meeus, Astronomical Algorithms, ch. 7 (Gregorian dates), exact in the tabulated digits.
  struct Row {
    const char* utc;
    double jd;
  };
  const Row rows[] = {
      {"2000-01-01T12:00:00Z", 2451545.0}, {"1999-01-01T00:00:00Z", 2451179.5},
      {"1987-01-27T00:00:00Z", 2446822.5}, {"1987-06-19T12:00:00Z", 2446966.0},
      {"1988-01-27T00:00:00Z", 2447187.5}, {"1988-06-19T12:00:00Z", 2447332.0},
      {"1900-01-01T00:00:00Z", 2415020.5}, {"1600-01-01T00:00:00Z", 2305447.5},
      {"1600-12-31T00:00:00Z", 2305812.5}, {"1957-10-04T19:26:24Z", 2436116.31},
  };
  for (const Row& r : rows) EXPECT_NEAR(julian_day(parse_iso8601_utc(r.utc)), r.jd, 1e-8) << r.utc;
}

// Days since 1970-01-01 on the proleptic Gregorian calendar by plain counting of leap years.
std::int64_t days_since_1970(int y, int m, int d) {
  auto leap = [](std::int64_t yy) { return (yy % 4 == 0 && yy % 100 != 0) || yy % 400 == 0; };
  static constexpr int kCum[] = {0, 31, 59, 90, 120, 151, 181, 212, 243, 273, 304, 334};
  std::int64_t days = 0;
  if (y >= 1970) {
    for (std::int64_t yy = 1970; yy < y; ++yy) days += leap(yy) ? 366 : 365;
  } else {
    for (std::int64_t yy = y; yy < 1970; ++yy) days -= leap(yy) ? 366 : 365;
  }
  return days + kCum[m - 1] + (m > 2 && leap(y) ? 1 : 0) + d - 1;
}

TEST(SunPositionJulianDay, ProlepticGregorianFromMinus2000To6000) {
  // eq. 4 (Gregorian branch with floor) equals 2440587.5 + days since 1970-01-01 counted
  // year by year, for random dates over SPA's span (exact: both are integers + 0.5).
  std::mt19937_64 rng(1234);
  std::uniform_int_distribution<int> year(-2000, 6000), month(1, 12), day(1, 28);
  for (int k = 0; k < 300; ++k) {
    UtcTime t;
    t.year = year(rng);
    t.month = month(rng);
    t.day = day(rng);
    ASSERT_EQ(julian_day(t),
              2440587.5 + static_cast<double>(days_since_1970(t.year, t.month, t.day)))
        << t.year << "-" << t.month << "-" << t.day;
  }
}

TEST(SunPositionJulianDay, RoundTripThroughCalendarFields) {
  // utc_time_from_julian_day inverts julian_day to the resolution of a double JD (~40 us).
  std::mt19937_64 rng(99);
  std::uniform_real_distribution<double> jd(julian_day(parse_iso8601_utc("1950-01-01T00:00:00Z")),
                                            julian_day(parse_iso8601_utc("2051-01-01T00:00:00Z")));
  for (int k = 0; k < 1000; ++k) {
    const double J = jd(rng);
    const UtcTime t = utc_time_from_julian_day(J);
    ASSERT_NO_THROW(validate_utc_time(t));
    ASSERT_NEAR((julian_day(t) - J) * 86400.0, 0.0, 1e-4) << J;
  }
  // One ulp before a midnight is still a valid time of the same day (second < 60), and rounds
  // to that midnight when formatted to milliseconds.
  const double midnight = julian_day(parse_iso8601_utc("2024-03-01T00:00:00Z"));
  const UtcTime before = utc_time_from_julian_day(std::nextafter(midnight, 0.0));
  EXPECT_NO_THROW(validate_utc_time(before));
  EXPECT_EQ(before.day, 29);
  EXPECT_EQ(format_iso8601_utc(before, 3), "2024-03-01T00:00:00.000Z");
  EXPECT_EQ(format_iso8601_utc(utc_time_from_julian_day(midnight)), "2024-03-01T00:00:00Z");
}

// ---------------------------------------------------------------------------------------------
// ISO 8601 parsing and formatting.
TEST(SunPositionIso8601, AcceptsUtcAndNumericOffsets) {
  const UtcTime a = parse_iso8601_utc("2003-10-17T19:30:30Z");
  EXPECT_EQ(a.year, 2003);
  EXPECT_EQ(a.month, 10);
  EXPECT_EQ(a.day, 17);
  EXPECT_EQ(a.hour, 19);
  EXPECT_EQ(a.minute, 30);
  EXPECT_EQ(a.second, 30.0);
  const double jd = julian_day(a);
  EXPECT_EQ(julian_day(parse_iso8601_utc("2003-10-17T19:30:30+00:00")), jd);
  EXPECT_EQ(julian_day(parse_iso8601_utc("2003-10-17T19:30:30-00:00")), jd);
  EXPECT_EQ(julian_day(parse_iso8601_utc("2003-10-17T12:30:30-07:00")), jd);
  EXPECT_EQ(julian_day(parse_iso8601_utc("2003-10-18T01:00:30+05:30")), jd);
  // Fractional seconds, '.' or ',' as the decimal mark.
  EXPECT_EQ(parse_iso8601_utc("2003-10-17T19:30:30.25Z").second, 30.25);
  EXPECT_EQ(parse_iso8601_utc("2003-10-17T19:30:30,5Z").second, 30.5);
  EXPECT_NEAR(parse_iso8601_utc("2003-10-17T19:30:30.123456789Z").second, 30.123456789, 1e-12);
  // Offsets carry across day, month, year and the leap day.
  EXPECT_EQ(format_iso8601_utc(parse_iso8601_utc("2004-01-01T00:30:00+01:00")),
            "2003-12-31T23:30:00Z");
  EXPECT_EQ(format_iso8601_utc(parse_iso8601_utc("2000-02-28T23:00:00-02:00")),
            "2000-02-29T01:00:00Z");
  EXPECT_EQ(format_iso8601_utc(parse_iso8601_utc("2100-02-28T23:00:00-02:00")),
            "2100-03-01T01:00:00Z");  // 2100 is not a leap year
}

TEST(SunPositionIso8601, LeapSecondIsOneSecondAfter235959) {
  // UTC inserts leap seconds as 23:59:60 (e.g. 2016-12-31). The sun needs UT1, so the count
  // simply continues: 23:59:60 is the instant of the next 00:00:00 to < 1e-4 s.
  const UtcTime t = parse_iso8601_utc("2016-12-31T23:59:60Z");
  EXPECT_EQ(t.second, 60.0);
  EXPECT_NEAR((julian_day(t) - julian_day(parse_iso8601_utc("2017-01-01T00:00:00Z"))) * 86400.0,
              0.0, 1e-4);
  EXPECT_EQ(format_iso8601_utc(parse_iso8601_utc("2016-12-31T23:59:60.5Z"), 1),
            "2016-12-31T23:59:60.5Z");
  EXPECT_NO_THROW(parse_iso8601_utc("2017-01-01T00:59:60+01:00"));  // = 23:59:60Z
  EXPECT_NO_THROW(sun_position(t, 0.0, 0.0, 0.0));
}

TEST(SunPositionIso8601, RejectsEverythingElseQuotingTheText) {
  const char* bad[] = {
      "",
      "2003-10-17",
      "2003-10-17 19:30:30Z",       // space instead of T
      "2003-10-17t19:30:30z",       // lower case
      "2003-10-17T19:30:30",        // no zone
      "2003-10-17T19:30Z",          // no seconds
      "2003-10-17T19:30:30.Z",      // empty fraction
      "2003-10-17T19:30:30ZZ",      // trailing text
      "2003-10-17T19:30:30Z ",      // trailing space
      " 2003-10-17T19:30:30Z",      // leading space
      "2003-10-17T19:30:30+0700",   // basic-format offset
      "2003-10-17T19:30:30+07",     // offset without minutes
      "2003-10-17T19:30:30+24:00",  // offset hours out of range
      "2003-10-17T19:30:30+07:60",  // offset minutes out of range
      "03-10-17T19:30:30Z",         // two-digit year
      "+2003-10-17T19:30:30Z",      // expanded year
      "2003-13-01T00:00:00Z",       // month 13
      "2003-00-01T00:00:00Z",       // month 0
      "2003-02-29T00:00:00Z",       // not a leap year
      "1900-02-29T00:00:00Z",       // not a leap year (century)
      "2003-04-31T00:00:00Z",       // April has 30 days
      "2003-10-00T00:00:00Z",       // day 0
      "2003-10-17T24:00:00Z",       // hour 24
      "2003-10-17T19:60:00Z",       // minute 60
      "2003-10-17T19:30:60Z",       // second 60 away from 23:59
      "2003-10-17T23:59:61Z",       // second 61
      "2003-10-17T19:30:3aZ",       // not a digit
      "2003/10/17T19:30:30Z",       // wrong separators
      "2003-10-17T19-30-30Z",
  };
  for (const char* text : bad) {
    try {
      parse_iso8601_utc(text);
      ADD_FAILURE() << "accepted '" << text << "'";
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find("'" + std::string(text) + "'"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_NO_THROW(parse_iso8601_utc("2004-02-29T00:00:00Z"));
  EXPECT_NO_THROW(parse_iso8601_utc("2000-02-29T00:00:00Z"));
}

TEST(SunPositionIso8601, FormatRoundTripsAndRounds) {
  for (const char* s : {"2003-10-17T19:30:30Z", "1950-01-01T00:00:00Z", "2050-12-31T23:59:59Z",
                        "0000-01-01T00:00:00Z", "9999-12-31T23:59:59Z"}) {
    EXPECT_EQ(format_iso8601_utc(parse_iso8601_utc(s)), s);
  }
  EXPECT_EQ(format_iso8601_utc(parse_iso8601_utc("2003-10-17T19:30:30.125Z"), 3),
            "2003-10-17T19:30:30.125Z");
  // Rounding carries through minute, hour, day, month and year.
  EXPECT_EQ(format_iso8601_utc(parse_iso8601_utc("2050-12-31T23:59:59.9996Z"), 3),
            "2051-01-01T00:00:00.000Z");
  EXPECT_EQ(format_iso8601_utc(parse_iso8601_utc("2003-10-17T19:30:30.4Z"), 0),
            "2003-10-17T19:30:30Z");
  // A parsed offset comes back as Z.
  EXPECT_EQ(format_iso8601_utc(parse_iso8601_utc("2003-10-17T12:30:30-07:00")),
            "2003-10-17T19:30:30Z");
  // Invalid fields and unrepresentable years are rejected.
  UtcTime t;
  t.month = 2;
  t.day = 30;
  EXPECT_THROW(format_iso8601_utc(t), InputError);
  t = UtcTime{};
  t.year = -1;
  EXPECT_THROW(format_iso8601_utc(t), InputError);
  t = UtcTime{};
  EXPECT_THROW(format_iso8601_utc(t, 10), InputError);
  t.second = std::nan("");
  EXPECT_THROW(format_iso8601_utc(t), InputError);
}

}  // namespace
}  // namespace brdf::phys
