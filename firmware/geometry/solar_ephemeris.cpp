#include "firmware/geometry/solar_ephemeris.h"

#include <cmath>
#include <cstddef>
#include <numbers>

namespace brdf::fw {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kArcsec = kDeg / 3600.0;
constexpr double kJ2000 = 2451545.0;
constexpr double kUnixEpochJd = 2440587.5;

double wrap360(double deg) {
  const double r = std::fmod(deg, 360.0);
  return r < 0 ? r + 360.0 : r;
}

}  // namespace

double delta_t_seconds(double y) {
  // Espenak & Meeus, "Five Millennium Canon of Solar Eclipses" (NASA/TP-2006-214141), sec. 2.6.
  if (y >= 1941 && y < 1961) {
    const double t = y - 1950;
    return 29.07 + 0.407 * t - t * t / 233 + t * t * t / 2547;
  }
  if (y >= 1961 && y < 1986) {
    const double t = y - 1975;
    return 45.45 + 1.067 * t - t * t / 260 - t * t * t / 718;
  }
  if (y >= 1986 && y < 2005) {
    const double t = y - 2000;
    return 63.86 +
           t * (0.3345 + t * (-0.060374 + t * (0.0017275 + t * (0.000651814 + t * 0.00002373599))));
  }
  if (y >= 2005 && y < 2050) {
    const double t = y - 2000;
    return 62.92 + 0.32217 * t + 0.005589 * t * t;
  }
  const double u = (y - 1820) / 100;
  if (y >= 2050 && y < 2150) return -20 + 32 * u * u - 0.5628 * (2150 - y);
  return -20 + 32 * u * u;
}

// VSOP87 (Bretagnon & Francou 1988) heliocentric coordinates of the Earth, truncated: the
// terms of Meeus's Appendix III with amplitude >= 100e-8 rad in L0 (33 of 64), the leading
// terms of L1-L4, B0 and R0-R2. Each row is A cos(B + C tau), tau in Julian millennia of TT
// from J2000.0, A in 1e-8 rad (1e-8 AU for R). The sum of the amplitudes left out of L is
// 1.9e-5 rad (0.0011 deg) at most, far less in root-sum-square.
struct Term {
  double a, b, c;
};
constexpr Term kL0[] = {
    {175347046.0, 0.0, 0.0},       {3341656.0, 4.6692568, 6283.07585},
    {34894.0, 4.6261, 12566.1517}, {3497.0, 2.7441, 5753.3849},
    {3418.0, 2.8289, 3.5231},      {3136.0, 3.6277, 77713.7715},
    {2676.0, 4.4181, 7860.4194},   {2343.0, 6.1352, 3930.2097},
    {1324.0, 0.7425, 11506.7698},  {1273.0, 2.0371, 529.691},
    {1199.0, 1.1096, 1577.3435},   {990.0, 5.233, 5884.927},
    {902.0, 2.045, 26.298},        {857.0, 3.508, 398.149},
    {780.0, 1.179, 5223.694},      {753.0, 2.533, 5507.553},
    {505.0, 4.583, 18849.228},     {492.0, 4.205, 775.523},
    {357.0, 2.92, 0.067},          {317.0, 5.849, 11790.629},
    {284.0, 1.899, 796.298},       {271.0, 0.315, 10977.079},
    {243.0, 0.345, 5486.778},      {206.0, 4.806, 2544.314},
    {205.0, 1.869, 5573.143},      {202.0, 2.458, 6069.777},
    {156.0, 0.833, 213.299},       {132.0, 3.411, 2942.463},
    {126.0, 1.083, 20.775},        {115.0, 0.645, 0.98},
    {103.0, 0.636, 4694.003},      {102.0, 0.976, 15720.839},
    {102.0, 4.267, 7.114},
};
constexpr Term kL1[] = {
    {628331966747.0, 0.0, 0.0},   {206059.0, 2.678235, 6283.07585},
    {4303.0, 2.6351, 12566.1517}, {425.0, 1.59, 3.523},
    {119.0, 5.796, 26.298},       {109.0, 2.966, 1577.344},
    {93.0, 2.59, 18849.23},       {72.0, 1.14, 529.69},
    {68.0, 1.87, 398.15},         {67.0, 4.41, 5507.55},
};
constexpr Term kL2[] = {
    {52919.0, 0.0, 0.0}, {8720.0, 1.0721, 6283.0758}, {309.0, 0.867, 12566.152}};
constexpr Term kL3[] = {{289.0, 5.844, 6283.076}, {35.0, 0.0, 0.0}, {17.0, 5.49, 12566.15}};
constexpr Term kL4[] = {{114.0, 3.142, 0.0}, {8.0, 4.13, 6283.08}};
constexpr Term kB0[] = {{280.0, 3.199, 84334.662}, {102.0, 5.422, 5507.553}, {80.0, 3.88, 5223.69}};
constexpr Term kR0[] = {
    {100013989.0, 0.0, 0.0},        {1670700.0, 3.0984635, 6283.07585},
    {13956.0, 3.05525, 12566.1517}, {3084.0, 5.1985, 77713.7715},
    {1628.0, 1.1739, 5753.3849},    {1576.0, 2.8469, 7860.4194},
};
constexpr Term kR1[] = {{103019.0, 1.10749, 6283.07585}, {1721.0, 1.0644, 12566.1517}};
constexpr Term kR2[] = {{4359.0, 5.7846, 6283.0758}};

template <std::size_t N>
double series(const Term (&terms)[N], double tau) {
  double sum = 0;
  for (const Term& t : terms) sum += t.a * std::cos(t.b + t.c * tau);
  return sum;
}

SunEquatorial sun_equatorial(double jde) {
  const double T = (jde - kJ2000) / 36525.0;  // Julian centuries of TT from J2000.0
  const double tau = T / 10.0;                // Julian millennia

  // Meeus eq. 32.2: L = (L0 + L1 tau + L2 tau^2 + ...) / 1e8 (heliocentric, of date).
  const double L =
      (series(kL0, tau) +
       tau * (series(kL1, tau) +
              tau * (series(kL2, tau) + tau * (series(kL3, tau) + tau * series(kL4, tau))))) /
      1e8;
  const double B = series(kB0, tau) / 1e8;
  const double R = (series(kR0, tau) + tau * (series(kR1, tau) + tau * series(kR2, tau))) / 1e8;
  // Geocentric: the sun is opposite the Earth (ch. 25, "higher accuracy").
  const double sun_longitude = L + std::numbers::pi;
  const double beta = -B;

  // ch. 22: nutation, main terms (0.5" in longitude, 0.1" in obliquity).
  const double omega = (125.04452 - T * (1934.136261 - T * 0.0020708)) * kDeg;
  const double Ls = (280.4665 + 36000.7698 * T) * kDeg;   // mean longitude of the sun
  const double Lm = (218.3165 + 481267.8813 * T) * kDeg;  // mean longitude of the moon
  const double dpsi = (-17.20 * std::sin(omega) - 1.32 * std::sin(2 * Ls) -
                       0.23 * std::sin(2 * Lm) + 0.21 * std::sin(2 * omega)) *
                      kArcsec;
  const double deps = (9.20 * std::cos(omega) + 0.57 * std::cos(2 * Ls) + 0.10 * std::cos(2 * Lm) -
                       0.09 * std::cos(2 * omega)) *
                      kArcsec;
  // eq. 22.2: mean obliquity of the ecliptic; true obliquity = mean + nutation.
  const double eps0 = (23.0 + 26.0 / 60.0 + 21.448 / 3600.0) * kDeg +
                      T * (-46.8150 + T * (-0.00059 + T * 0.001813)) * kArcsec;
  const double eps = eps0 + deps;
  // Apparent longitude: nutation and aberration (eq. 25.10: -20.4898" / R).
  const double lambda = sun_longitude + dpsi - 20.4898 * kArcsec / R;

  // eqs. 13.3-13.4: ecliptic -> equatorial with the true obliquity.
  SunEquatorial q;
  q.right_ascension_deg =
      wrap360(std::atan2(std::sin(lambda) * std::cos(eps) - std::tan(beta) * std::sin(eps),
                         std::cos(lambda)) /
              kDeg);
  q.declination_deg = std::asin(std::sin(beta) * std::cos(eps) +
                                std::cos(beta) * std::sin(eps) * std::sin(lambda)) /
                      kDeg;
  q.apparent_longitude_deg = wrap360(lambda / kDeg);
  q.true_obliquity_deg = eps / kDeg;
  q.nutation_longitude_deg = dpsi / kDeg;
  q.earth_sun_distance_au = R;
  return q;
}

SunAngles sun_angles(double t_utc_s, double latitude_deg, double longitude_deg, double height_m,
                     double delta_t_s) {
  const double jd = t_utc_s / 86400.0 + kUnixEpochJd;
  if (delta_t_s < 0) delta_t_s = delta_t_seconds(2000.0 + (jd - kJ2000) / 365.25);
  const SunEquatorial q = sun_equatorial(jd + delta_t_s / 86400.0);
  const double alpha = q.right_ascension_deg * kDeg;
  const double delta = q.declination_deg * kDeg;
  const double dpsi = q.nutation_longitude_deg * kDeg;
  const double eps = q.true_obliquity_deg * kDeg;
  const double R = q.earth_sun_distance_au;

  // eq. 12.4: mean sidereal time at Greenwich (UT), plus the equation of the equinoxes.
  const double Tu = (jd - kJ2000) / 36525.0;
  const double theta0 =
      280.46061837 + 360.98564736629 * (jd - kJ2000) + Tu * Tu * (0.000387933 - Tu / 38710000.0);
  const double theta = theta0 * kDeg + dpsi * std::cos(eps);
  // Local hour angle (longitude east positive).
  const double H = theta + longitude_deg * kDeg - alpha;

  // ch. 11: observer's geocentric coordinates (IAU 1976 ellipsoid, b/a = 0.99664719).
  const double phi = latitude_deg * kDeg;
  const double ba = 0.99664719;
  const double u = std::atan(ba * std::tan(phi));
  const double rho_sin = ba * std::sin(u) + height_m / 6378140.0 * std::sin(phi);
  const double rho_cos = std::cos(u) + height_m / 6378140.0 * std::cos(phi);
  // ch. 40: topocentric parallax, equatorial horizontal parallax of the sun 8.794" / R.
  const double sin_pi = std::sin(8.794 * kArcsec / R);
  const double dalpha =
      std::atan2(-rho_cos * sin_pi * std::sin(H), std::cos(delta) - rho_cos * sin_pi * std::cos(H));
  const double delta_t = std::atan2((std::sin(delta) - rho_sin * sin_pi) * std::cos(dalpha),
                                    std::cos(delta) - rho_cos * sin_pi * std::cos(H));
  const double Ht = H - dalpha;

  // ch. 13: horizontal coordinates, azimuth from north eastward.
  const double sin_el =
      std::sin(phi) * std::sin(delta_t) + std::cos(phi) * std::cos(delta_t) * std::cos(Ht);
  const double up = sin_el;
  const double east = -std::cos(delta_t) * std::sin(Ht);
  const double north =
      std::sin(delta_t) * std::cos(phi) - std::cos(delta_t) * std::sin(phi) * std::cos(Ht);
  SunAngles s;
  const double horiz = std::hypot(east, north);
  s.zenith_deg = std::atan2(horiz, up) / kDeg;
  s.azimuth_deg = wrap360(std::atan2(east, north) / kDeg);
  s.earth_sun_distance_au = R;
  const double n = std::hypot(horiz, up);
  s.east = east / n;
  s.north = north / n;
  s.up = up / n;
  return s;
}

}  // namespace brdf::fw
