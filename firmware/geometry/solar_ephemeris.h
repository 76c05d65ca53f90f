#pragma once
// On-board sun position: a compact solar ephemeris (no tables, no physics library).
//
// Algorithm: J. Meeus, "Astronomical Algorithms", 2nd ed. (Willmann-Bell 1998):
//   ch. 32 and Appendix III: the Earth's heliocentric longitude, latitude and radius from VSOP87
//   (Bretagnon & Francou 1988), truncated to the terms of amplitude >= 1e-6 rad in L0 and the
//   leading terms of L1-L4, B0, R0-R2 (56 terms); ch. 25 ("higher accuracy") the geocentric sun
//   with the aberration 20.4898" / R; ch. 22 nutation, its four main terms (17.20" sin Omega ...
//   in longitude, 9.20" cos Omega ... in obliquity), and the mean obliquity eq. 22.2; ch. 12
//   sidereal time (eq. 12.4) with the equation of the equinoxes; ch. 11 the observer's
//   geocentric position (rho sin phi', rho cos phi', IAU 1976 ellipsoid) and ch. 40 the
//   topocentric parallax (Delta alpha, delta') for the sun's horizontal parallax 8.794" / R;
//   ch. 13 the horizontal coordinates.
//   TT - UT1 (Delta T) from the Espenak-Meeus polynomials for 1941-2150 (outside: their long-term
//   parabola); UTC stands in for UT1 (|UT1 - UTC| < 0.9 s, 0.004 deg of hour angle at most).
//
// Conventions: time is POSIX seconds (UTC, no leap seconds); latitude geodetic, north positive;
// longitude east positive; height above the ellipsoid in metres. zenith_deg is the topocentric
// zenith angle WITHOUT refraction (geometric), azimuth_deg is measured eastward from north in
// [0, 360). The sun below the horizon is an ordinary result (zenith_deg > 90).
//
// Error bound: against the NREL SPA (lut/physics/sun_position.h, +-0.0003 deg) over 1950-2050
// with the sun above the horizon, the direction of the sun is within 0.001 deg of arc (measured
// worst case 0.0005 deg over 10^4 sampled times and places), so the zenith angle is within
// 0.001 deg and the azimuth within 0.001 deg / sin(zenith). The terms left out are VSOP87's
// smaller terms (sum of their amplitudes 0.0011 deg, root-sum-square 0.0002 deg) and nutation
// terms below 0.2" (0.00005 deg). The firmware's budget, 0.02 deg in zenith and in azimuth
// (azimuth for zenith >= 2 deg, where 0.001 / sin(zenith) < 0.03 and the measured 0.0005 /
// sin(2 deg) = 0.014 < 0.02), is enforced by tests/firmware/host/test_solar_ephemeris_vs_spa.cpp.
#include <cstdint>

namespace brdf::fw {

struct SunAngles {
  double zenith_deg = 0;
  double azimuth_deg = 0;  // eastward from north, [0, 360)
  double earth_sun_distance_au = 1;
  // Unit vector towards the sun in local east-north-up coordinates.
  double east = 0, north = 0, up = 1;
};

// Geocentric apparent equatorial coordinates of the sun at a Julian Ephemeris Day (TT).
struct SunEquatorial {
  double right_ascension_deg = 0;  // [0, 360)
  double declination_deg = 0;
  double apparent_longitude_deg = 0;  // [0, 360)
  double true_obliquity_deg = 0;
  double nutation_longitude_deg = 0;  // Delta psi
  double earth_sun_distance_au = 1;
};
SunEquatorial sun_equatorial(double julian_ephemeris_day);

// Delta T = TT - UT1 in seconds (Espenak-Meeus 2006 polynomials).
double delta_t_seconds(double decimal_year);

// Sun position at POSIX time t_utc_s for an observer at (lat, lon, height). delta_t_s < 0 (the
// default) means "use delta_t_seconds()".
SunAngles sun_angles(double t_utc_s, double latitude_deg, double longitude_deg, double height_m,
                     double delta_t_s = -1.0);

}  // namespace brdf::fw
