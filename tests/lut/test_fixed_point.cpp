// Fixed-point types and the one saturating rounding narrow (lut/runtime/fixed_point.h), the
// per-column block floating point of the tables (scaled_columns.h) and exp2_approx
// (fast_math.h). Tolerances in LSB; references are exact binary fractions and std::exp2.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <utility>
#include <vector>

#include "lut/runtime/fast_math.h"
#include "lut/runtime/fixed_point.h"
#include "lut/runtime/scaled_columns.h"

namespace brdf::rt {
namespace {

TEST(FixedPoint, RangesFollowTheQmnNotation) {
  // Q1.15: [-1, 1 - 2^-15]; UQ16.16: [0, 65536 - 2^-16].
  EXPECT_EQ(Q1_15::min_value(), -1.0);
  EXPECT_EQ(Q1_15::max_value(), 1.0 - std::ldexp(1.0, -15));
  EXPECT_EQ(UQ16_16::min_value(), 0.0);
  EXPECT_EQ(UQ16_16::max_value(), 65536.0 - std::ldexp(1.0, -16));
  EXPECT_EQ(Q8_24::lsb(), std::ldexp(1.0, -24));
  static_assert(sizeof(Q1_15::raw_type) == 2 && sizeof(UQ16_16::raw_type) == 4);
}

TEST(FixedPoint, RoundsToNearestTiesAwayFromZero) {
  const double lsb = Q1_15::lsb();
  NarrowStatus st;
  EXPECT_EQ(Q1_15::from_double(0.25, &st).raw(), 8192);  // exact binary fraction
  EXPECT_EQ(st, NarrowStatus::kExact);
  EXPECT_EQ(Q1_15::from_double(0.4 * lsb).raw(), 0);
  EXPECT_EQ(Q1_15::from_double(0.5 * lsb, &st).raw(), 1);  // tie away from zero
  EXPECT_EQ(st, NarrowStatus::kRounded);
  EXPECT_EQ(Q1_15::from_double(-0.5 * lsb).raw(), -1);
  EXPECT_EQ(Q1_15::from_double(-0.49 * lsb).raw(), 0);
  EXPECT_EQ(Q1_15::from_double(2.5 * lsb).raw(), 3);
  // Added error at most 1/2 LSB over the range (random values, fixed seed).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0 - lsb);
  for (int i = 0; i < 10000; ++i) {
    const double x = u(rng);
    EXPECT_LE(std::abs(Q1_15::from_double(x).to_double() - x), 0.5 * lsb);
  }
}

TEST(FixedPoint, SaturatesNeverWraps) {
  NarrowStatus st;
  EXPECT_EQ(Q1_15::from_double(1.0, &st).raw(), 32767);  // 1.0 is just out of range
  EXPECT_EQ(st, NarrowStatus::kSaturated);
  EXPECT_EQ(Q1_15::from_double(-1.0, &st).raw(), -32768);
  EXPECT_EQ(st, NarrowStatus::kExact);
  EXPECT_EQ(Q1_15::from_double(-7.0).raw(), -32768);
  EXPECT_EQ(Q1_15::from_double(std::numeric_limits<double>::infinity()).raw(), 32767);
  EXPECT_EQ(UQ16_16::from_double(-0.1, &st).raw(), 0u);
  EXPECT_EQ(st, NarrowStatus::kSaturated);
  EXPECT_EQ(UQ16_16::from_double(1e9).raw(), 0xFFFFFFFFu);
  EXPECT_EQ(Q1_15::from_double(std::nan(""), &st).raw(), 0);
  EXPECT_EQ(st, NarrowStatus::kNaN);
  // Largest value that rounds down stays in range: max + 0.49 LSB -> max.
  EXPECT_EQ(Q1_15::from_double(Q1_15::max_value() + 0.49 * Q1_15::lsb(), &st).raw(), 32767);
  EXPECT_EQ(st, NarrowStatus::kRounded);
}

TEST(FixedPoint, WideAccumulatorNarrowMatchesRealNarrow) {
  // A Q2.30 x Q2.30 product has 60 fractional bits; narrowing it to Q2.30 by the integer
  // path equals narrowing the exact real product (reference: the double narrow, exact here
  // because the raw values are small enough for the product to be exact in double).
  std::mt19937 rng(3);
  std::uniform_int_distribution<std::int32_t> u(-(1 << 26), 1 << 26);
  for (int i = 0; i < 10000; ++i) {
    const std::int64_t a = u(rng), b = u(rng);
    const Q2_30 wide = Q2_30::from_wide(a * b, 60);
    const Q2_30 real = Q2_30::from_double(std::ldexp(static_cast<double>(a * b), -60));
    EXPECT_EQ(wide.raw(), real.raw()) << a << " * " << b;
  }
  // Ties away from zero on the integer path too.
  EXPECT_EQ(Q1_15::from_wide(3, 16).raw(), 2);                          // 1.5 LSB -> 2
  EXPECT_EQ(Q1_15::from_wide(-3, 16).raw(), -2);                        // -1.5 LSB -> -2
  EXPECT_EQ(Q1_15::from_wide(5, 17).raw(), 1);                          // 1.25 LSB -> 1
  EXPECT_EQ(Q1_15::from_wide(std::int64_t{1} << 40, 15).raw(), 32767);  // saturates
  EXPECT_EQ(Q1_15::from_wide(3, 14).raw(), 6);  // fewer fractional bits: exact shift
  EXPECT_EQ(Q1_15::from_wide(std::int64_t{1} << 60, 0).raw(), 32767);  // shift overflow saturates
}

TEST(ScaledColumns, EachColumnKeeps31BitsAtItsPeak) {
  // Columns with very different magnitudes (1e-6 .. 1e6): each comes back within 2^-31 of its
  // own peak (half an LSB of its format).
  const std::vector<double> v = {1e6, -3e-6, 0.5, 0.0, -2e5, 1e-6, 0.25, 0.0};
  ScaledColumns::EncodeReport rep;
  const ScaledColumns s = ScaledColumns::encode(2, 4, v, &rep);
  EXPECT_FALSE(rep.saturated);
  const double peak[4] = {1e6, 3e-6, 0.5, 0.0};
  for (std::uint32_t r = 0; r < 2; ++r)
    for (std::uint32_t c = 0; c < 4; ++c)
      EXPECT_LE(std::abs(s.value(r, c) - v[r * 4 + c]), std::ldexp(peak[c], -31) + 0.0)
          << r << "," << c;
  EXPECT_EQ(s.value(1, 3), 0.0);
  // Round trip through the serialized words.
  const ScaledColumns p = ScaledColumns::parse(s.serialize(), "test");
  EXPECT_EQ(p.raw, s.raw);
  EXPECT_EQ(p.frac_bits, s.frac_bits);
  // Peak exactly at a power of two minus a hair: rounding must not overflow to 2^31.
  const ScaledColumns q = ScaledColumns::encode(1, 1, {std::nextafter(1.0, 0.0)});
  EXPECT_LE(std::abs(q.value(0, 0) - 1.0), std::ldexp(1.0, -31));
}

TEST(ScaledColumns, ParseRefusesInconsistentWords) {
  EXPECT_THROW(ScaledColumns::parse({2, 2, 0, 0, 1, 2, 3}, "t"), lut::FormatError);
  EXPECT_THROW(ScaledColumns::parse({1, 1, 500, 7}, "t"), lut::FormatError);
  EXPECT_THROW(ScaledColumns::parse({-1, 1, 0}, "t"), lut::FormatError);
}

// Reference: std::exp2 (correctly rounded to within 1 ulp in glibc). Bound stated in
// fast_math.h: 1e-8 relative over the clamped range.
TEST(FastMath, Exp2ApproxRelativeErrorBelow1e8) {
  double worst = 0;
  for (double y = -60.0; y <= 30.0; y += 0.000731) {
    const double ref = std::exp2(y);
    worst = std::max(worst, std::abs(exp2_approx(y) / ref - 1.0));
  }
  EXPECT_LT(worst, 1e-8);
  // Integers come back exactly (x = 0 in the polynomial).
  EXPECT_EQ(exp2_approx(0.0), 1.0);
  EXPECT_EQ(exp2_approx(-20.0), std::ldexp(1.0, -20));
  EXPECT_EQ(exp2_approx(10.0), 1024.0);
  // Clamp guard: no inf/NaN/denormal surprises at the ends.
  EXPECT_EQ(exp2_approx(-5000.0), exp2_approx(-1000.0));
  EXPECT_TRUE(std::isfinite(exp2_approx(1e300)));
}

// Reference: std::atan2 (glibc, within an ulp). Bound stated in fast_math.h: 2 ulp, over unit
// directions (the geometry's use), arbitrary magnitudes (the octant reduction) and the
// neighbourhood of the reduction's switch at tan(pi/8); the limits and guards exactly.
TEST(FastMath, PolarAngleWithinTwoUlpOfAtan2) {
  const auto ulp_error = [](double a, double ref) {
    return a == ref ? 0.0
                    : std::abs(a - ref) / (std::nextafter(std::abs(ref), INFINITY) - std::abs(ref));
  };
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1, 1), e10(-300, 300), th(0, 3.14159265358979323846);
  double worst = 0;
  for (int i = 0; i < 400000; ++i) {
    double s = std::abs(u(rng)), c = u(rng);
    if (i % 4 == 1) {  // any magnitudes
      s *= std::pow(10.0, e10(rng));
      c *= std::pow(10.0, e10(rng));
    } else if (i % 4 == 2) {  // a unit direction
      const double t = th(rng);
      s = std::sin(t);
      c = std::cos(t);
    } else if (i % 4 == 3) {  // r = s / c around tan(pi/8)
      s = 0.41421356237309504880 * (1 + 1e-3 * u(rng));
      c = 1.0;
    }
    worst = std::max(worst, ulp_error(polar_angle_rad(s, c), std::atan2(s, c)));
  }
  EXPECT_LE(worst, 2.0);
  EXPECT_GT(worst, 0.0);  // not std::atan2 itself
  // Limits: the axes and the diagonals exactly as atan2 gives them.
  const double inf = std::numeric_limits<double>::infinity();
  for (const auto& [s, c] : std::vector<std::pair<double, double>>{{0, 1},
                                                                   {0, -1},
                                                                   {0, 0},
                                                                   {0, -0.0},
                                                                   {1, 0},
                                                                   {1, 1},
                                                                   {1, -1},
                                                                   {inf, 1},
                                                                   {1, inf},
                                                                   {1, -inf},
                                                                   {inf, inf},
                                                                   {5e-324, 1},
                                                                   {1, 5e-324},
                                                                   {1e-300, 1e300}})
    EXPECT_EQ(polar_angle_rad(s, c), std::atan2(s, c)) << s << ", " << c;
  EXPECT_TRUE(std::isnan(polar_angle_rad(std::nan(""), 1)));
  EXPECT_TRUE(std::isnan(polar_angle_rad(1, std::nan(""))));
}

}  // namespace
}  // namespace brdf::rt
