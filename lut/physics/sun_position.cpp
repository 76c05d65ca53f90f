// NREL Solar Position Algorithm (Reda & Andreas, NREL/TP-560-34302, rev. 2008). Section and
// equation numbers are the report's; the periodic terms are its Tables A4.2 and A4.3.
#include "lut/physics/sun_position.h"

#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <span>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"

namespace brdf::phys {
namespace {

// ---------------------------------------------------------------------------------------------
// Table A4.2: Earth periodic terms {A, B, C}, term = A cos(B + C * JME), A in 1e-8 rad (L, B)
// or 1e-8 au (R), B in rad, C in rad per Julian millennium.
struct PeriodicTerm {
  double a, b, c;
};

// One row per table line, in the report's order, so the tables can be read against it.
// clang-format off

constexpr PeriodicTerm kL0[] = {
    {175347046.0, 0.0, 0.0},
    {3341656.0, 4.6692568, 6283.07585},
    {34894.0, 4.6261, 12566.1517},
    {3497.0, 2.7441, 5753.3849},
    {3418.0, 2.8289, 3.5231},
    {3136.0, 3.6277, 77713.7715},
    {2676.0, 4.4181, 7860.4194},
    {2343.0, 6.1352, 3930.2097},
    {1324.0, 0.7425, 11506.7698},
    {1273.0, 2.0371, 529.691},
    {1199.0, 1.1096, 1577.3435},
    {990.0, 5.233, 5884.927},
    {902.0, 2.045, 26.298},
    {857.0, 3.508, 398.149},
    {780.0, 1.179, 5223.694},
    {753.0, 2.533, 5507.553},
    {505.0, 4.583, 18849.228},
    {492.0, 4.205, 775.523},
    {357.0, 2.92, 0.067},
    {317.0, 5.849, 11790.629},
    {284.0, 1.899, 796.298},
    {271.0, 0.315, 10977.079},
    {243.0, 0.345, 5486.778},
    {206.0, 4.806, 2544.314},
    {205.0, 1.869, 5573.143},
    {202.0, 2.458, 6069.777},
    {156.0, 0.833, 213.299},
    {132.0, 3.411, 2942.463},
    {126.0, 1.083, 20.775},
    {115.0, 0.645, 0.98},
    {103.0, 0.636, 4694.003},
    {102.0, 0.976, 15720.839},
    {102.0, 4.267, 7.114},
    {99.0, 6.21, 2146.17},
    {98.0, 0.68, 155.42},
    {86.0, 5.98, 161000.69},
    {85.0, 1.3, 6275.96},
    {85.0, 3.67, 71430.7},
    {80.0, 1.81, 17260.15},
    {79.0, 3.04, 12036.46},
    {75.0, 1.76, 5088.63},
    {74.0, 3.5, 3154.69},
    {74.0, 4.68, 801.82},
    {70.0, 0.83, 9437.76},
    {62.0, 3.98, 8827.39},
    {61.0, 1.82, 7084.9},
    {57.0, 2.78, 6286.6},
    {56.0, 4.39, 14143.5},
    {56.0, 3.47, 6279.55},
    {52.0, 0.19, 12139.55},
    {52.0, 1.33, 1748.02},
    {51.0, 0.28, 5856.48},
    {49.0, 0.49, 1194.45},
    {41.0, 5.37, 8429.24},
    {41.0, 2.4, 19651.05},
    {39.0, 6.17, 10447.39},
    {37.0, 6.04, 10213.29},
    {37.0, 2.57, 1059.38},
    {36.0, 1.71, 2352.87},
    {36.0, 1.78, 6812.77},
    {33.0, 0.59, 17789.85},
    {30.0, 0.44, 83996.85},
    {30.0, 2.74, 1349.87},
    {25.0, 3.16, 4690.48},
};

constexpr PeriodicTerm kL1[] = {
    {628331966747.0, 0.0, 0.0},
    {206059.0, 2.678235, 6283.07585},
    {4303.0, 2.6351, 12566.1517},
    {425.0, 1.59, 3.523},
    {119.0, 5.796, 26.298},
    {109.0, 2.966, 1577.344},
    {93.0, 2.59, 18849.23},
    {72.0, 1.14, 529.69},
    {68.0, 1.87, 398.15},
    {67.0, 4.41, 5507.55},
    {59.0, 2.89, 5223.69},
    {56.0, 2.17, 155.42},
    {45.0, 0.4, 796.3},
    {36.0, 0.47, 775.52},
    {29.0, 2.65, 7.11},
    {21.0, 5.34, 0.98},
    {19.0, 1.85, 5486.78},
    {19.0, 4.97, 213.3},
    {17.0, 2.99, 6275.96},
    {16.0, 0.03, 2544.31},
    {16.0, 1.43, 2146.17},
    {15.0, 1.21, 10977.08},
    {12.0, 2.83, 1748.02},
    {12.0, 3.26, 5088.63},
    {12.0, 5.27, 1194.45},
    {12.0, 2.08, 4694.0},
    {11.0, 0.77, 553.57},
    {10.0, 1.3, 6286.6},
    {10.0, 4.24, 1349.87},
    {9.0, 2.7, 242.73},
    {9.0, 5.64, 951.72},
    {8.0, 5.3, 2352.87},
    {6.0, 2.65, 9437.76},
    {6.0, 4.67, 4690.48},
};

constexpr PeriodicTerm kL2[] = {
    {52919.0, 0.0, 0.0},
    {8720.0, 1.0721, 6283.0758},
    {309.0, 0.867, 12566.152},
    {27.0, 0.05, 3.52},
    {16.0, 5.19, 26.3},
    {16.0, 3.68, 155.42},
    {10.0, 0.76, 18849.23},
    {9.0, 2.06, 77713.77},
    {7.0, 0.83, 775.52},
    {5.0, 4.66, 1577.34},
    {4.0, 1.03, 7.11},
    {4.0, 3.44, 5573.14},
    {3.0, 5.14, 796.3},
    {3.0, 6.05, 5507.55},
    {3.0, 1.19, 242.73},
    {3.0, 6.12, 529.69},
    {3.0, 0.31, 398.15},
    {3.0, 2.28, 553.57},
    {2.0, 4.38, 5223.69},
    {2.0, 3.75, 0.98},
};

constexpr PeriodicTerm kL3[] = {
    {289.0, 5.844, 6283.076},
    {35.0, 0.0, 0.0},
    {17.0, 5.49, 12566.15},
    {3.0, 5.2, 155.42},
    {1.0, 4.72, 3.52},
    {1.0, 5.3, 18849.23},
    {1.0, 5.97, 242.73},
};

constexpr PeriodicTerm kL4[] = {
    {114.0, 3.142, 0.0},
    {8.0, 4.13, 6283.08},
    {1.0, 3.84, 12566.15},
};

constexpr PeriodicTerm kL5[] = {
    {1.0, 3.14, 0.0},
};

constexpr PeriodicTerm kB0[] = {
    {280.0, 3.199, 84334.662},
    {102.0, 5.422, 5507.553},
    {80.0, 3.88, 5223.69},
    {44.0, 3.7, 2352.87},
    {32.0, 4.0, 1577.34},
};

constexpr PeriodicTerm kB1[] = {
    {9.0, 3.9, 5507.55},
    {6.0, 1.73, 5223.69},
};

constexpr PeriodicTerm kR0[] = {
    {100013989.0, 0.0, 0.0},
    {1670700.0, 3.0984635, 6283.07585},
    {13956.0, 3.05525, 12566.1517},
    {3084.0, 5.1985, 77713.7715},
    {1628.0, 1.1739, 5753.3849},
    {1576.0, 2.8469, 7860.4194},
    {925.0, 5.453, 11506.77},
    {542.0, 4.564, 3930.21},
    {472.0, 3.661, 5884.927},
    {346.0, 0.964, 5507.553},
    {329.0, 5.9, 5223.694},
    {307.0, 0.299, 5573.143},
    {243.0, 4.273, 11790.629},
    {212.0, 5.847, 1577.344},
    {186.0, 5.022, 10977.079},
    {175.0, 3.012, 18849.228},
    {110.0, 5.055, 5486.778},
    {98.0, 0.89, 6069.78},
    {86.0, 5.69, 15720.84},
    {86.0, 1.27, 161000.69},
    {65.0, 0.27, 17260.15},
    {63.0, 0.92, 529.69},
    {57.0, 2.01, 83996.85},
    {56.0, 5.24, 71430.7},
    {49.0, 3.25, 2544.31},
    {47.0, 2.58, 775.52},
    {45.0, 5.54, 9437.76},
    {43.0, 6.01, 6275.96},
    {39.0, 5.36, 4694.0},
    {38.0, 2.39, 8827.39},
    {37.0, 0.83, 19651.05},
    {37.0, 4.9, 12139.55},
    {36.0, 1.67, 12036.46},
    {35.0, 1.84, 2942.46},
    {33.0, 0.24, 7084.9},
    {32.0, 0.18, 5088.63},
    {32.0, 1.78, 398.15},
    {28.0, 1.21, 6286.6},
    {28.0, 1.9, 6279.55},
    {26.0, 4.59, 10447.39},
};

constexpr PeriodicTerm kR1[] = {
    {103019.0, 1.10749, 6283.07585},
    {1721.0, 1.0644, 12566.1517},
    {702.0, 3.142, 0.0},
    {32.0, 1.02, 18849.23},
    {31.0, 2.84, 5507.55},
    {25.0, 1.32, 5223.69},
    {18.0, 1.42, 1577.34},
    {10.0, 5.91, 10977.08},
    {9.0, 1.42, 6275.96},
    {9.0, 0.27, 5486.78},
};

constexpr PeriodicTerm kR2[] = {
    {4359.0, 5.7846, 6283.0758},
    {124.0, 5.579, 12566.152},
    {12.0, 3.14, 0.0},
    {9.0, 3.63, 77713.77},
    {6.0, 1.87, 5573.14},
    {3.0, 5.47, 18849.23},
};

constexpr PeriodicTerm kR3[] = {
    {145.0, 4.273, 6283.076},
    {7.0, 3.92, 12566.15},
};

constexpr PeriodicTerm kR4[] = {
    {4.0, 2.56, 6283.08},
};

// ---------------------------------------------------------------------------------------------
// Table A4.3: periodic terms for the nutation in longitude and obliquity. Multipliers of
// X0..X4 (mean elongation of the moon from the sun D, mean anomaly of the sun M, of the moon
// M', moon's argument of latitude F, longitude of the moon's ascending node Omega), then
// a, b (psi, in 0.0001 arcsec and per Julian century) and c, d (epsilon, same units).
struct NutationTerm {
  std::array<int, 5> y;
  double a, b, c, d;
};

constexpr NutationTerm kNutation[] = {
    {{0, 0, 0, 0, 1}, -171996.0, -174.2, 92025.0, 8.9},
    {{-2, 0, 0, 2, 2}, -13187.0, -1.6, 5736.0, -3.1},
    {{0, 0, 0, 2, 2}, -2274.0, -0.2, 977.0, -0.5},
    {{0, 0, 0, 0, 2}, 2062.0, 0.2, -895.0, 0.5},
    {{0, 1, 0, 0, 0}, 1426.0, -3.4, 54.0, -0.1},
    {{0, 0, 1, 0, 0}, 712.0, 0.1, -7.0, 0.0},
    {{-2, 1, 0, 2, 2}, -517.0, 1.2, 224.0, -0.6},
    {{0, 0, 0, 2, 1}, -386.0, -0.4, 200.0, 0.0},
    {{0, 0, 1, 2, 2}, -301.0, 0.0, 129.0, -0.1},
    {{-2, -1, 0, 2, 2}, 217.0, -0.5, -95.0, 0.3},
    {{-2, 0, 1, 0, 0}, -158.0, 0.0, 0.0, 0.0},
    {{-2, 0, 0, 2, 1}, 129.0, 0.1, -70.0, 0.0},
    {{0, 0, -1, 2, 2}, 123.0, 0.0, -53.0, 0.0},
    {{2, 0, 0, 0, 0}, 63.0, 0.0, 0.0, 0.0},
    {{0, 0, 1, 0, 1}, 63.0, 0.1, -33.0, 0.0},
    {{2, 0, -1, 2, 2}, -59.0, 0.0, 26.0, 0.0},
    {{0, 0, -1, 0, 1}, -58.0, -0.1, 32.0, 0.0},
    {{0, 0, 1, 2, 1}, -51.0, 0.0, 27.0, 0.0},
    {{-2, 0, 2, 0, 0}, 48.0, 0.0, 0.0, 0.0},
    {{0, 0, -2, 2, 1}, 46.0, 0.0, -24.0, 0.0},
    {{2, 0, 0, 2, 2}, -38.0, 0.0, 16.0, 0.0},
    {{0, 0, 2, 2, 2}, -31.0, 0.0, 13.0, 0.0},
    {{0, 0, 2, 0, 0}, 29.0, 0.0, 0.0, 0.0},
    {{-2, 0, 1, 2, 2}, 29.0, 0.0, -12.0, 0.0},
    {{0, 0, 0, 2, 0}, 26.0, 0.0, 0.0, 0.0},
    {{-2, 0, 0, 2, 0}, -22.0, 0.0, 0.0, 0.0},
    {{0, 0, -1, 2, 1}, 21.0, 0.0, -10.0, 0.0},
    {{0, 2, 0, 0, 0}, 17.0, -0.1, 0.0, 0.0},
    {{2, 0, -1, 0, 1}, 16.0, 0.0, -8.0, 0.0},
    {{-2, 2, 0, 2, 2}, -16.0, 0.1, 7.0, 0.0},
    {{0, 1, 0, 0, 1}, -15.0, 0.0, 9.0, 0.0},
    {{-2, 0, 1, 0, 1}, -13.0, 0.0, 7.0, 0.0},
    {{0, -1, 0, 0, 1}, -12.0, 0.0, 6.0, 0.0},
    {{0, 0, 2, -2, 0}, 11.0, 0.0, 0.0, 0.0},
    {{2, 0, -1, 2, 1}, -10.0, 0.0, 5.0, 0.0},
    {{2, 0, 1, 2, 2}, -8.0, 0.0, 3.0, 0.0},
    {{0, 1, 0, 2, 2}, 7.0, 0.0, -3.0, 0.0},
    {{-2, 1, 1, 0, 0}, -7.0, 0.0, 0.0, 0.0},
    {{0, -1, 0, 2, 2}, -7.0, 0.0, 3.0, 0.0},
    {{2, 0, 0, 2, 1}, -7.0, 0.0, 3.0, 0.0},
    {{2, 0, 1, 0, 0}, 6.0, 0.0, 0.0, 0.0},
    {{-2, 0, 2, 2, 2}, 6.0, 0.0, -3.0, 0.0},
    {{-2, 0, 1, 2, 1}, 6.0, 0.0, -3.0, 0.0},
    {{2, 0, -2, 0, 1}, -6.0, 0.0, 3.0, 0.0},
    {{2, 0, 0, 0, 1}, -6.0, 0.0, 3.0, 0.0},
    {{0, -1, 1, 0, 0}, 5.0, 0.0, 0.0, 0.0},
    {{-2, -1, 0, 2, 1}, -5.0, 0.0, 3.0, 0.0},
    {{-2, 0, 0, 0, 1}, -5.0, 0.0, 3.0, 0.0},
    {{0, 0, 2, 2, 1}, -5.0, 0.0, 3.0, 0.0},
    {{-2, 0, 2, 0, 1}, 4.0, 0.0, 0.0, 0.0},
    {{-2, 1, 0, 2, 1}, 4.0, 0.0, 0.0, 0.0},
    {{0, 0, 1, -2, 0}, 4.0, 0.0, 0.0, 0.0},
    {{-1, 0, 1, 0, 0}, -4.0, 0.0, 0.0, 0.0},
    {{-2, 1, 0, 0, 0}, -4.0, 0.0, 0.0, 0.0},
    {{1, 0, 0, 0, 0}, -4.0, 0.0, 0.0, 0.0},
    {{0, 0, 1, 2, 0}, 3.0, 0.0, 0.0, 0.0},
    {{0, 0, -2, 2, 2}, -3.0, 0.0, 0.0, 0.0},
    {{-1, -1, 1, 0, 0}, -3.0, 0.0, 0.0, 0.0},
    {{0, 1, 1, 0, 0}, -3.0, 0.0, 0.0, 0.0},
    {{0, -1, 1, 2, 2}, -3.0, 0.0, 0.0, 0.0},
    {{2, -1, -1, 2, 2}, -3.0, 0.0, 0.0, 0.0},
    {{0, 0, 3, 2, 2}, -3.0, 0.0, 0.0, 0.0},
    {{2, -1, 0, 2, 2}, -3.0, 0.0, 0.0, 0.0},
};

// clang-format on

static_assert(std::size(kL0) == 64 && std::size(kL1) == 34 && std::size(kL2) == 20 &&
                  std::size(kL3) == 7 && std::size(kL4) == 3 && std::size(kL5) == 1,
              "Table A4.2 L term counts");
static_assert(std::size(kB0) == 5 && std::size(kB1) == 2, "Table A4.2 B term counts");
static_assert(std::size(kR0) == 40 && std::size(kR1) == 10 && std::size(kR2) == 6 &&
                  std::size(kR3) == 2 && std::size(kR4) == 1,
              "Table A4.2 R term counts");
static_assert(std::size(kNutation) == 63, "Table A4.3 has 63 rows");

// SPA's range of validity (section 1) in calendar years.
constexpr int kMinYear = -2000;
constexpr int kMaxYear = 6000;

// Ellipsoid of SPA section 3.12: equatorial radius and polar/equatorial axis ratio.
constexpr double kEquatorialRadius_m = 6378140.0;
constexpr double kAxisRatio = 0.99664719;

// Refraction is applied while the upper limb is above the refracted horizon: e0 >= -(solar
// radius + refraction at the horizon) = -(0.26667 + 0.5667) deg (SPA section 3.14 and its
// reference implementation's defaults).
constexpr double kSunRadius_deg = 0.26667;
constexpr double kHorizonRefraction_deg = 0.5667;

// ---------------------------------------------------------------------------------------------
// Angle helpers.
double deg2rad(double deg) { return deg * kDegToRad; }
double rad2deg(double rad) { return rad * kRadToDeg; }

// Maps an angle in degrees to [0, 360). fmod keeps the result exact for any finite input;
// a tiny negative value would round to 360 after the shift, so that case is mapped to 0.
double limit_degrees(double deg) {
  double r = std::fmod(deg, 360.0);
  if (r < 0.0) r += 360.0;
  if (r >= 360.0) r = 0.0;
  return r;
}

// asin with the argument clamped to [-1, 1]: products of unit-vector components can exceed
// 1 by rounding (sun at the zenith); anything further off is a programming error.
double clamped_asin(double x) { return std::asin(std::fmax(-1.0, std::fmin(1.0, x))); }

// eq. 9-10: sum of A cos(B + C * JME) over one row of Table A4.2.
double periodic_sum(std::span<const PeriodicTerm> terms, double jme) {
  double sum = 0.0;
  for (const PeriodicTerm& t : terms) sum += t.a * std::cos(t.b + t.c * jme);
  return sum;
}

// eq. 11: (X0 + X1 t + X2 t^2 + ...) / 1e8 by Horner's rule, t = JME.
double periodic_series(std::span<const std::span<const PeriodicTerm>> rows, double jme) {
  double value = 0.0;
  for (std::size_t i = rows.size(); i-- > 0;) value = value * jme + periodic_sum(rows[i], jme);
  return value / 1e8;
}

// ---------------------------------------------------------------------------------------------
// Calendar arithmetic (proleptic Gregorian), H. Hinnant's days_from_civil / civil_from_days.
std::int64_t days_from_civil(std::int64_t y, int m, int d) {
  y -= m <= 2 ? 1 : 0;
  const std::int64_t era = (y >= 0 ? y : y - 399) / 400;
  const std::int64_t yoe = y - era * 400;
  const std::int64_t mp = (m + 9) % 12;
  const std::int64_t doy = (153 * mp + 2) / 5 + d - 1;
  const std::int64_t doe = yoe * 365 + yoe / 4 - yoe / 100 + doy;
  return era * 146097 + doe - 719468;
}

struct CivilDate {
  std::int64_t year;
  int month, day;
};

CivilDate civil_from_days(std::int64_t z) {
  z += 719468;
  const std::int64_t era = (z >= 0 ? z : z - 146096) / 146097;
  const std::int64_t doe = z - era * 146097;
  const std::int64_t yoe = (doe - doe / 1460 + doe / 36524 - doe / 146096) / 365;
  const std::int64_t doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
  const std::int64_t mp = (5 * doy + 2) / 153;
  const int d = static_cast<int>(doy - (153 * mp + 2) / 5 + 1);
  const int m = static_cast<int>(mp < 10 ? mp + 3 : mp - 9);
  return {yoe + era * 400 + (m <= 2 ? 1 : 0), m, d};
}

bool is_leap_year(std::int64_t y) { return (y % 4 == 0 && y % 100 != 0) || y % 400 == 0; }

int days_in_month(std::int64_t y, int m) {
  static constexpr int kDays[] = {31, 28, 31, 30, 31, 30, 31, 31, 30, 31, 30, 31};
  return m == 2 && is_leap_year(y) ? 29 : kDays[m - 1];
}

// Julian day of 1970-01-01T00:00Z.
constexpr double kUnixEpochJulianDay = 2440587.5;

// ---------------------------------------------------------------------------------------------
// ISO 8601 parsing.
[[noreturn]] void throw_bad_iso(std::string_view text, const std::string& reason) {
  throw InputError("invalid ISO 8601 UTC time '" + std::string(text) + "': " + reason +
                   " (expected YYYY-MM-DDThh:mm:ss[.fff](Z|+hh:mm|-hh:mm))");
}

bool is_digit(char c) { return c >= '0' && c <= '9'; }

// Reads exactly n digits at pos (advancing it), or fails naming the field.
int read_digits(std::string_view text, std::size_t& pos, int n, const char* field) {
  int value = 0;
  for (int k = 0; k < n; ++k, ++pos) {
    if (pos >= text.size() || !is_digit(text[pos]))
      throw_bad_iso(text, std::string("expected ") + std::to_string(n) + " digits for " + field);
    value = value * 10 + (text[pos] - '0');
  }
  return value;
}

void expect_char(std::string_view text, std::size_t& pos, char c, const char* where) {
  if (pos >= text.size() || text[pos] != c)
    throw_bad_iso(text, std::string("expected '") + c + "' " + where);
  ++pos;
}

// ---------------------------------------------------------------------------------------------
// Input guards.
void require_finite(double value, const char* field) {
  if (!std::isfinite(value))
    throw InputError(std::string(field) + " must be finite, got " + std::to_string(value));
}

void validate_observer(double latitude_deg, double longitude_deg, double elevation_m) {
  if (!(latitude_deg >= -90.0 && latitude_deg <= 90.0))
    throw InputError("latitude_deg must be in [-90, 90], got " + std::to_string(latitude_deg));
  if (!(longitude_deg >= -180.0 && longitude_deg <= 180.0))
    throw InputError("longitude_deg must be in [-180, 180], got " + std::to_string(longitude_deg));
  require_finite(elevation_m, "elevation_m");
}

void validate_atmosphere(const RefractionAtmosphere& atm) {
  if (!(atm.pressure_hPa >= 0.0 && atm.pressure_hPa <= 5000.0))
    throw InputError("pressure_hPa must be in [0, 5000], got " + std::to_string(atm.pressure_hPa));
  // The 283 / (273 + T) factor of eq. 42 has its pole at T = -273 deg C.
  if (!(atm.temperature_degC > -273.0 && atm.temperature_degC <= 6000.0))
    throw InputError("temperature_degC must be in (-273, 6000], got " +
                     std::to_string(atm.temperature_degC));
}

// |TT - UT1| stays below 1e5 s over SPA's years -2000..6000: the long-term parabola gives
// 4.7e4 s at -2000 and 5.6e4 s at 6000. (The report's reference code stops at 8000 s, which
// would reject the real Delta T of every year before about 240.)
constexpr double kMaxAbsDeltaT_s = 1.0e5;

void validate_delta_t(double delta_t_s) {
  if (!(std::fabs(delta_t_s) <= kMaxAbsDeltaT_s))
    throw InputError("delta_t_s must be finite with |delta_t_s| <= 1e5 s, got " +
                     std::to_string(delta_t_s));
}

// Julian days of kMinYear-01-01T00:00 and (kMaxYear + 1)-01-01T00:00 (Gregorian).
double julian_day_of_year_start(int year) {
  return static_cast<double>(days_from_civil(year, 1, 1)) + kUnixEpochJulianDay;
}

// Espenak-Meeus decimal year of a Julian day: y = year + (month - 0.5) / 12.
double espenak_decimal_year(double julian_day_ut) {
  const UtcTime t = utc_time_from_julian_day(julian_day_ut);
  return t.year + (t.month - 0.5) / 12.0;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
void validate_utc_time(const UtcTime& t) {
  // Calendar arithmetic below is exact (int64 days, double Julian days to ~40 us) for any year
  // of this span; SPA itself is only valid for -2000..6000, checked where it is used.
  if (t.year < -999999 || t.year > 999999)
    throw InputError("year must be in -999999..999999, got " + std::to_string(t.year));
  if (t.month < 1 || t.month > 12)
    throw InputError("month must be in 1..12, got " + std::to_string(t.month));
  const int dim = days_in_month(t.year, t.month);
  if (t.day < 1 || t.day > dim)
    throw InputError("day must be in 1.." + std::to_string(dim) + " for " + std::to_string(t.year) +
                     "-" + std::to_string(t.month) + ", got " + std::to_string(t.day));
  if (t.hour < 0 || t.hour > 23)
    throw InputError("hour must be in 0..23, got " + std::to_string(t.hour));
  if (t.minute < 0 || t.minute > 59)
    throw InputError("minute must be in 0..59, got " + std::to_string(t.minute));
  // A leap second (60 <= second < 61) exists only as the last second of a UTC day.
  const bool leap_slot = t.hour == 23 && t.minute == 59;
  if (!(t.second >= 0.0 && t.second < (leap_slot ? 61.0 : 60.0)))
    throw InputError("second must be in [0, 60) (or [60, 61) at 23:59, a leap second), got " +
                     std::to_string(t.second));
}

UtcTime parse_iso8601_utc(std::string_view text) {
  std::size_t pos = 0;
  UtcTime local;
  local.year = read_digits(text, pos, 4, "the year");
  expect_char(text, pos, '-', "after the year");
  local.month = read_digits(text, pos, 2, "the month");
  expect_char(text, pos, '-', "after the month");
  local.day = read_digits(text, pos, 2, "the day");
  expect_char(text, pos, 'T', "between date and time");
  local.hour = read_digits(text, pos, 2, "the hour");
  expect_char(text, pos, ':', "after the hour");
  local.minute = read_digits(text, pos, 2, "the minute");
  expect_char(text, pos, ':', "after the minute");
  const std::size_t sec_begin = pos;
  read_digits(text, pos, 2, "the second");
  std::string seconds_text(text.substr(sec_begin, 2));
  if (pos < text.size() && (text[pos] == '.' || text[pos] == ',')) {
    ++pos;
    const std::size_t frac_begin = pos;
    while (pos < text.size() && is_digit(text[pos])) ++pos;
    if (pos == frac_begin) throw_bad_iso(text, "expected digits after the decimal mark");
    seconds_text += '.';
    seconds_text += text.substr(frac_begin, pos - frac_begin);
  }
  double second = 0.0;
  const auto conv =
      std::from_chars(seconds_text.data(), seconds_text.data() + seconds_text.size(), second);
  if (conv.ec != std::errc() || conv.ptr != seconds_text.data() + seconds_text.size())
    throw_bad_iso(text, "unreadable seconds");
  local.second = second;

  int offset_minutes = 0;
  if (pos < text.size() && text[pos] == 'Z') {
    ++pos;
  } else if (pos < text.size() && (text[pos] == '+' || text[pos] == '-')) {
    const int sign = text[pos] == '-' ? -1 : 1;
    ++pos;
    const int oh = read_digits(text, pos, 2, "the offset hours");
    expect_char(text, pos, ':', "in the offset");
    const int om = read_digits(text, pos, 2, "the offset minutes");
    if (oh > 23 || om > 59) throw_bad_iso(text, "offset must be within -23:59..+23:59");
    offset_minutes = sign * (oh * 60 + om);
  } else {
    throw_bad_iso(text, "expected 'Z' or a numeric offset after the seconds");
  }
  if (pos != text.size()) throw_bad_iso(text, "unexpected trailing characters");

  // Calendar checks on the local fields, before the offset moves them.
  if (local.month < 1 || local.month > 12) throw_bad_iso(text, "month out of 01..12");
  if (local.day < 1 || local.day > days_in_month(local.year, local.month))
    throw_bad_iso(text, "day out of range for the month");
  if (local.hour > 23) throw_bad_iso(text, "hour out of 00..23");
  if (local.minute > 59) throw_bad_iso(text, "minute out of 00..59");
  if (!(local.second < 61.0)) throw_bad_iso(text, "second out of 00..60");

  // Remove the offset: whole minutes, so the seconds field is untouched.
  std::int64_t minutes = days_from_civil(local.year, local.month, local.day) * 1440 +
                         local.hour * 60 + local.minute - offset_minutes;
  const std::int64_t days = (minutes >= 0 ? minutes : minutes - 1439) / 1440;
  minutes -= days * 1440;
  const CivilDate date = civil_from_days(days);
  UtcTime utc;
  utc.year = static_cast<int>(date.year);
  utc.month = date.month;
  utc.day = date.day;
  utc.hour = static_cast<int>(minutes / 60);
  utc.minute = static_cast<int>(minutes % 60);
  utc.second = local.second;
  if (utc.second >= 60.0 && !(utc.hour == 23 && utc.minute == 59))
    throw_bad_iso(text, "second 60 (a leap second) is only valid at 23:59:60 UTC");
  return utc;
}

std::string format_iso8601_utc(const UtcTime& time, int fraction_digits) {
  validate_utc_time(time);
  if (fraction_digits < 0 || fraction_digits > 9)
    throw InputError("fraction_digits must be in 0..9, got " + std::to_string(fraction_digits));
  std::int64_t scale = 1;
  for (int k = 0; k < fraction_digits; ++k) scale *= 10;
  // Integer count of 10^-digits seconds since the start of the minute, rounded to nearest.
  std::int64_t ticks = std::llround(time.second * static_cast<double>(scale));
  std::int64_t days = days_from_civil(time.year, time.month, time.day);
  std::int64_t minute_of_day = time.hour * 60 + time.minute;
  const bool leap = time.second >= 60.0;
  if (leap) {
    // 23:59:60.x stays in its leap second; rounding never spills past 60.99...
    ticks = std::min(ticks, 61 * scale - 1);
  } else if (ticks >= 60 * scale) {
    ticks -= 60 * scale;
    if (++minute_of_day == 1440) {
      minute_of_day = 0;
      ++days;
    }
  }
  const CivilDate date = civil_from_days(days);
  if (date.year < 0 || date.year > 9999)
    throw InputError("format_iso8601_utc: year " + std::to_string(date.year) +
                     " is outside 0000..9999");
  char buf[64];
  const int whole = static_cast<int>(ticks / scale);
  int n = std::snprintf(
      buf, sizeof buf, "%04d-%02d-%02dT%02d:%02d:%02d", static_cast<int>(date.year), date.month,
      date.day, static_cast<int>(minute_of_day / 60), static_cast<int>(minute_of_day % 60), whole);
  std::string out(buf, static_cast<std::size_t>(n));
  if (fraction_digits > 0) {
    n = std::snprintf(buf, sizeof buf, ".%0*lld", fraction_digits,
                      static_cast<long long>(ticks % scale));
    out.append(buf, static_cast<std::size_t>(n));
  }
  out += 'Z';
  return out;
}

double julian_day(const UtcTime& time) {
  validate_utc_time(time);
  int y = time.year;
  int m = time.month;
  // eq. 4: January and February count as months 13 and 14 of the previous year.
  if (m <= 2) {
    y -= 1;
    m += 12;
  }
  const double day_fraction =
      time.day + (time.hour + (time.minute + time.second / 60.0) / 60.0) / 24.0;
  // eq. 4, Gregorian correction B = 2 - A + INT(A/4), A = INT(Y/100), applied to every date
  // (proleptic Gregorian, as ISO 8601). floor() is the report's INT for positive arguments
  // and, unlike truncation, stays right for the negative years down to -2000.
  const double a = std::floor(y / 100.0);
  const double b = 2.0 - a + std::floor(a / 4.0);
  return std::floor(365.25 * (y + 4716)) + std::floor(30.6001 * (m + 1)) + day_fraction + b -
         1524.5;
}

UtcTime utc_time_from_julian_day(double julian_day_ut) {
  require_finite(julian_day_ut, "julian_day_ut");
  const double days_since_epoch = julian_day_ut - kUnixEpochJulianDay;
  const double day_floor = std::floor(days_since_epoch);
  double seconds_of_day = (days_since_epoch - day_floor) * 86400.0;
  std::int64_t day = static_cast<std::int64_t>(day_floor);
  // Rounding of the fraction can give exactly 86400 s: that instant is the next midnight.
  if (seconds_of_day >= 86400.0) {
    seconds_of_day = 0.0;
    ++day;
  }
  const CivilDate date = civil_from_days(day);
  UtcTime t;
  t.year = static_cast<int>(date.year);
  t.month = date.month;
  t.day = date.day;
  t.hour = static_cast<int>(seconds_of_day / 3600.0);
  seconds_of_day -= 3600.0 * t.hour;
  t.minute = std::min(59, static_cast<int>(seconds_of_day / 60.0));
  t.second = std::min(std::nextafter(60.0, 0.0), seconds_of_day - 60.0 * t.minute);
  if (t.second < 0.0) t.second = 0.0;
  return t;
}

double delta_t_espenak_meeus_s(double y) {
  require_finite(y, "decimal_year");
  // Espenak & Meeus (2006), "Polynomial expressions for Delta T" (the Five Millennium Canon
  // of Solar Eclipses), one expression per span. Adjacent spans meet within 0.3 s.
  if (y < -500.0 || y >= 2150.0) {
    const double u = (y - 1820.0) / 100.0;
    return -20.0 + 32.0 * u * u;
  }
  if (y < 500.0) {
    const double u = y / 100.0;
    return 10583.6 +
           u * (-1014.41 +
                u * (33.78311 +
                     u * (-5.952053 + u * (-0.1798452 + u * (0.022174192 + u * 0.0090316521)))));
  }
  if (y < 1600.0) {
    const double u = (y - 1000.0) / 100.0;
    return 1574.2 +
           u * (-556.01 +
                u * (71.23472 +
                     u * (0.319781 + u * (-0.8503463 + u * (-0.005050998 + u * 0.0083572073)))));
  }
  if (y < 1700.0) {
    const double t = y - 1600.0;
    return 120.0 + t * (-0.9808 + t * (-0.01532 + t / 7129.0));
  }
  if (y < 1800.0) {
    const double t = y - 1700.0;
    return 8.83 + t * (0.1603 + t * (-0.0059285 + t * (0.00013336 - t / 1174000.0)));
  }
  if (y < 1860.0) {
    const double t = y - 1800.0;
    return 13.72 +
           t * (-0.332447 +
                t * (0.0068612 +
                     t * (0.0041116 +
                          t * (-0.00037436 +
                               t * (0.0000121272 + t * (-0.0000001699 + t * 0.000000000875))))));
  }
  if (y < 1900.0) {
    const double t = y - 1860.0;
    return 7.62 +
           t * (0.5737 + t * (-0.251754 + t * (0.01680668 + t * (-0.0004473624 + t / 233174.0))));
  }
  if (y < 1920.0) {
    const double t = y - 1900.0;
    return -2.79 + t * (1.494119 + t * (-0.0598939 + t * (0.0061966 - t * 0.000197)));
  }
  if (y < 1941.0) {
    const double t = y - 1920.0;
    return 21.20 + t * (0.84493 + t * (-0.076100 + t * 0.0020936));
  }
  if (y < 1961.0) {
    const double t = y - 1950.0;
    return 29.07 + t * (0.407 + t * (-1.0 / 233.0 + t / 2547.0));
  }
  if (y < 1986.0) {
    const double t = y - 1975.0;
    return 45.45 + t * (1.067 + t * (-1.0 / 260.0 - t / 718.0));
  }
  if (y < 2005.0) {
    const double t = y - 2000.0;
    return 63.86 +
           t * (0.3345 + t * (-0.060374 + t * (0.0017275 + t * (0.000651814 + t * 0.00002373599))));
  }
  if (y < 2050.0) {
    const double t = y - 2000.0;
    return 62.92 + t * (0.32217 + t * 0.005589);
  }
  const double u = (y - 1820.0) / 100.0;
  return -20.0 + 32.0 * u * u - 0.5628 * (2150.0 - y);
}

double spa_refraction_deg(double elevation_deg, double pressure_hPa, double temperature_degC) {
  // Guard: the formula has a pole at e0 = -5.11 deg and is meaningless below the horizon dip
  // anyway; SPA itself never calls it below -0.83337 deg.
  if (!(elevation_deg > -5.11))
    throw InputError("spa_refraction_deg: elevation_deg must be > -5.11, got " +
                     std::to_string(elevation_deg));
  validate_atmosphere({pressure_hPa, temperature_degC});
  // eq. 42
  return (pressure_hPa / 1010.0) * (283.0 / (273.0 + temperature_degC)) * 1.02 /
         (60.0 * std::tan(deg2rad(elevation_deg + 10.3 / (elevation_deg + 5.11))));
}

SunPosition sun_position(const UtcTime& time, double latitude_deg, double longitude_deg,
                         double elevation_m, std::optional<double> delta_t_s) {
  return sun_position(time, latitude_deg, longitude_deg, elevation_m, RefractionAtmosphere{},
                      delta_t_s);
}

SunPosition sun_position(const UtcTime& time, double latitude_deg, double longitude_deg,
                         double elevation_m, const RefractionAtmosphere& atmosphere,
                         std::optional<double> delta_t_s) {
  validate_utc_time(time);
  if (time.year < kMinYear || time.year > kMaxYear)
    throw InputError("time: year must be in " + std::to_string(kMinYear) + ".." +
                     std::to_string(kMaxYear) + " (SPA's validity), got " +
                     std::to_string(time.year));
  return sun_position_at_julian_day(julian_day(time), latitude_deg, longitude_deg, elevation_m,
                                    atmosphere, delta_t_s);
}

// SPA's steps (Reda & Andreas 2004, sections 3.2-3.15 and A.1), each filling its part of the
// result from the parts before it. Angles in degrees unless a name says _rad.
namespace {

// 3.2, eqs. 9-12 with Table A4.2: Earth heliocentric longitude, latitude, radius vector.
void spa_heliocentric(double jme, SunPosition& out) {
  const std::span<const PeriodicTerm> l_rows[] = {kL0, kL1, kL2, kL3, kL4, kL5};
  const std::span<const PeriodicTerm> b_rows[] = {kB0, kB1};
  const std::span<const PeriodicTerm> r_rows[] = {kR0, kR1, kR2, kR3, kR4};
  out.heliocentric_longitude_deg = limit_degrees(rad2deg(periodic_series(l_rows, jme)));
  out.heliocentric_latitude_deg = rad2deg(periodic_series(b_rows, jme));
  out.earth_sun_distance_au = periodic_series(r_rows, jme);
}

// 3.4, eqs. 15-23: nutation in longitude and obliquity (deg), JCE in Julian centuries.
void spa_nutation(double jce, SunPosition& out) {
  // eqs. 15-19: fundamental arguments (deg).
  const double x[5] = {
      // eq. 15: mean elongation of the moon from the sun
      297.85036 + jce * (445267.111480 + jce * (-0.0019142 + jce / 189474.0)),
      // eq. 16: mean anomaly of the sun (Earth)
      357.52772 + jce * (35999.050340 + jce * (-0.0001603 - jce / 300000.0)),
      // eq. 17: mean anomaly of the moon
      134.96298 + jce * (477198.867398 + jce * (0.0086972 + jce / 56250.0)),
      // eq. 18: moon's argument of latitude
      93.27191 + jce * (483202.017538 + jce * (-0.0036825 + jce / 327270.0)),
      // eq. 19: longitude of the ascending node of the moon's mean orbit
      125.04452 + jce * (-1934.136261 + jce * (0.0020708 + jce / 450000.0)),
  };
  double sum_psi = 0.0, sum_eps = 0.0;
  for (const NutationTerm& t : kNutation) {
    double arg_deg = 0.0;
    for (int j = 0; j < 5; ++j) arg_deg += x[j] * t.y[j];
    const double arg = deg2rad(arg_deg);
    // eq. 20
    sum_psi += (t.a + t.b * jce) * std::sin(arg);
    // eq. 21
    sum_eps += (t.c + t.d * jce) * std::cos(arg);
  }
  // eqs. 22-23: table units are 0.0001 arcsec; 36000000 = 3600 * 10000.
  out.nutation_longitude_deg = sum_psi / 36000000.0;
  out.nutation_obliquity_deg = sum_eps / 36000000.0;
}

// 3.5, eqs. 24-25: the true obliquity of the ecliptic (deg). Mean obliquity in arcsec with
// U = JME / 10 (Laskar 1986, valid for |U| < 1, i.e. 10000 years around J2000.0).
double spa_true_obliquity_deg(double jme, double nutation_obliquity_deg) {
  const double u = jme / 10.0;
  const double eps0_arcsec =
      84381.448 +
      u * (-4680.93 +
           u * (-1.55 +
                u * (1999.25 +
                     u * (-51.38 +
                          u * (-249.67 +
                               u * (-39.05 + u * (7.12 + u * (27.87 + u * (5.79 + u * 2.45)))))))));
  return eps0_arcsec / 3600.0 + nutation_obliquity_deg;
}

// 3.3 and 3.6-3.10, eqs. 13-14 and 26-31: the sun's apparent longitude, the apparent sidereal
// time at Greenwich, and the geocentric right ascension and declination; returns the
// declination in radians (the topocentric step's input, unrounded by a degree conversion).
double spa_geocentric(double julian_day_ut, double jc, SunPosition& out) {
  // eqs. 13-14: geocentric longitude and latitude of the sun.
  const double theta_deg = limit_degrees(out.heliocentric_longitude_deg + 180.0);
  const double beta_deg = -out.heliocentric_latitude_deg;
  const double dpsi_deg = out.nutation_longitude_deg;
  // eq. 26: aberration correction (deg), 20.4898 arcsec at 1 au.
  const double dtau_deg = -20.4898 / (3600.0 * out.earth_sun_distance_au);
  // eq. 27: apparent sun longitude
  const double lambda_deg = limit_degrees(theta_deg + dpsi_deg + dtau_deg);
  out.apparent_longitude_deg = lambda_deg;
  // eq. 28: mean sidereal time at Greenwich (deg), from JD and JC (UT).
  const double nu0_deg =
      limit_degrees(280.46061837 + 360.98564736629 * (julian_day_ut - 2451545.0) +
                    jc * jc * (0.000387933 - jc / 38710000.0));
  // eq. 29: apparent sidereal time (equation of the equinoxes)
  const double eps = deg2rad(out.true_obliquity_deg);
  out.apparent_sidereal_time_deg = limit_degrees(nu0_deg + dpsi_deg * std::cos(eps));
  const double lambda = deg2rad(lambda_deg);
  const double beta = deg2rad(beta_deg);
  // eq. 30
  out.right_ascension_deg = limit_degrees(rad2deg(std::atan2(
      std::sin(lambda) * std::cos(eps) - std::tan(beta) * std::sin(eps), std::cos(lambda))));
  // eq. 31
  const double delta_rad = clamped_asin(std::sin(beta) * std::cos(eps) +
                                        std::cos(beta) * std::sin(eps) * std::sin(lambda));
  out.declination_deg = rad2deg(delta_rad);
  return delta_rad;
}

// 3.11-3.15, eqs. 32-46: hour angle, parallax, topocentric coordinates, zenith (with
// refraction while the sun's upper limb can be above the refracted horizon) and azimuth.
void spa_topocentric(double latitude_deg, double longitude_deg, double elevation_m,
                     const RefractionAtmosphere& atmosphere, double delta, SunPosition& out) {
  const double alpha_deg = out.right_ascension_deg;
  // eq. 32: observer local hour angle (longitude east positive).
  const double H_deg = limit_degrees(out.apparent_sidereal_time_deg + longitude_deg - alpha_deg);
  out.hour_angle_deg = H_deg;
  const double H = deg2rad(H_deg);
  // eq. 33: equatorial horizontal parallax of the sun, 8.794 arcsec at 1 au.
  const double xi = deg2rad(8.794 / (3600.0 * out.earth_sun_distance_au));
  const double phi = deg2rad(latitude_deg);
  // eq. 34: u = atan(0.99664719 tan(phi)), written as atan2 so that the poles (tan = inf)
  // give u = +-90 deg instead of depending on tan(pi/2) rounding.
  const double u_rad = std::atan2(kAxisRatio * std::sin(phi), std::cos(phi));
  // eq. 35
  const double x_rho = std::cos(u_rad) + elevation_m / kEquatorialRadius_m * std::cos(phi);
  // eq. 36
  const double y_rho =
      kAxisRatio * std::sin(u_rad) + elevation_m / kEquatorialRadius_m * std::sin(phi);
  const double denom = std::cos(delta) - x_rho * std::sin(xi) * std::cos(H);
  // eq. 37: parallax in right ascension
  const double dalpha = std::atan2(-x_rho * std::sin(xi) * std::sin(H), denom);
  // eq. 39: topocentric declination
  const double delta_p =
      std::atan2((std::sin(delta) - y_rho * std::sin(xi)) * std::cos(dalpha), denom);
  // eq. 38: topocentric right ascension
  out.topocentric_right_ascension_deg = limit_degrees(alpha_deg + rad2deg(dalpha));
  out.topocentric_declination_deg = rad2deg(delta_p);
  // eq. 40: topocentric local hour angle
  const double Hp = H - dalpha;
  out.topocentric_hour_angle_deg = limit_degrees(rad2deg(Hp));
  // eq. 41: topocentric elevation angle without refraction
  const double e0_deg = rad2deg(clamped_asin(std::sin(phi) * std::sin(delta_p) +
                                             std::cos(phi) * std::cos(delta_p) * std::cos(Hp)));
  // eq. 42, applied only while the sun's upper limb can be above the refracted horizon.
  const double de_deg =
      e0_deg >= -(kSunRadius_deg + kHorizonRefraction_deg)
          ? spa_refraction_deg(e0_deg, atmosphere.pressure_hPa, atmosphere.temperature_degC)
          : 0.0;
  // eqs. 43-44: zenith = 90 - elevation
  out.zenith_deg = 90.0 - e0_deg;
  out.apparent_zenith_deg = 90.0 - (e0_deg + de_deg);
  // eq. 45: astronomers' azimuth (westward from south), atan2 form defined at the poles.
  // tan(delta') is bounded: the sun's |delta'| never exceeds 23.5 deg plus parallax.
  const double gamma =
      std::atan2(std::sin(Hp), std::cos(Hp) * std::sin(phi) - std::tan(delta_p) * std::cos(phi));
  // eq. 46: azimuth eastward from north
  out.azimuth_deg = limit_degrees(rad2deg(gamma) + 180.0);
}

// Appendix A.1, eqs. A1-A2: the equation of time (min), wrapped into (-20, 20].
double spa_equation_of_time_min(double jme, const SunPosition& out) {
  // eq. A1: sun's mean longitude (deg), JME in Julian millennia.
  const double M_deg = limit_degrees(
      280.4664567 + jme * (360007.6982779 +
                           jme * (0.03032028 + jme * (1.0 / 49931.0 +
                                                      jme * (-1.0 / 15300.0 - jme / 2000000.0)))));
  // eq. A2: 4 min per degree.
  const double eps = deg2rad(out.true_obliquity_deg);
  double eot_min = 4.0 * (M_deg - 0.0057183 - out.right_ascension_deg +
                          out.nutation_longitude_deg * std::cos(eps));
  if (eot_min < -20.0) eot_min += 1440.0;
  if (eot_min > 20.0) eot_min -= 1440.0;
  return eot_min;
}

}  // namespace

SunPosition sun_position_at_julian_day(double julian_day_ut, double latitude_deg,
                                       double longitude_deg, double elevation_m,
                                       const RefractionAtmosphere& atmosphere,
                                       std::optional<double> delta_t_s) {
  if (!(julian_day_ut >= julian_day_of_year_start(kMinYear) &&
        julian_day_ut < julian_day_of_year_start(kMaxYear + 1)))
    throw InputError("time: Julian day " + std::to_string(julian_day_ut) +
                     " is outside SPA's validity (years " + std::to_string(kMinYear) + ".." +
                     std::to_string(kMaxYear) + ")");
  validate_observer(latitude_deg, longitude_deg, elevation_m);
  validate_atmosphere(atmosphere);
  const double dt_s = delta_t_s.has_value()
                          ? *delta_t_s
                          : delta_t_espenak_meeus_s(espenak_decimal_year(julian_day_ut));
  validate_delta_t(dt_s);

  SunPosition out;
  out.julian_day = julian_day_ut;
  out.delta_t_s = dt_s;
  // eq. 5
  const double jde = julian_day_ut + dt_s / 86400.0;
  out.julian_ephemeris_day = jde;
  // eqs. 6-8: Julian century (UT), ephemeris century and millennium (TT) from J2000.0.
  const double jc = (julian_day_ut - 2451545.0) / 36525.0;
  const double jce = (jde - 2451545.0) / 36525.0;
  const double jme = jce / 10.0;

  spa_heliocentric(jme, out);
  spa_nutation(jce, out);
  out.true_obliquity_deg = spa_true_obliquity_deg(jme, out.nutation_obliquity_deg);
  const double declination_rad = spa_geocentric(julian_day_ut, jc, out);
  spa_topocentric(latitude_deg, longitude_deg, elevation_m, atmosphere, declination_rad, out);
  out.equation_of_time_min = spa_equation_of_time_min(jme, out);
  return out;
}

}  // namespace brdf::phys
