#pragma once
// Transcendental-free helpers for the per-sample loops of the kernel and its per-pixel geometry.
// Standard library only.
#include <bit>
#include <cmath>
#include <cstdint>

namespace brdf::rt {

// exp2_approx(y): 2^y for y in [-1000, 1000] (clamped to that range), by range reduction y = n + f with
// n = round(y), |f| <= 1/2, and the degree-7 Taylor polynomial of e^x at x = f ln 2
// (|x| <= 0.3466). Truncation error |x|^8 / 8! <= 5.3e-9 relative; with rounding the measured
// maximum relative error against std::exp2 is below 6e-9 (tests/lut/test_runtime.cpp enforces
// 1e-8). Pure arithmetic and integer bit operations: it vectorizes (SSE2 and up).

// The guard as its own step: y clamped to [-1000, 1000] (NaN stays NaN).
inline double exp2_clamp(double y) {
  y = y < -1000.0 ? -1000.0 : y;
  return y > 1000.0 ? 1000.0 : y;
}

// 2^y for |y| <= 1000 already (exp2_clamp): the polynomial without the clamp. Loops call the
// two in separate passes: with the clamp inlined, GCC threads the clamped paths into constants
// and the remaining path is not if-converted (FP ops may trap), so the loop would not vectorize.
// The constants of exp2_clamped, which the vector versions in kernel_x86_v3.cpp and
// kernel_x86_v4.cpp evaluate in the same order (so that every path gives the same 2^y).
inline constexpr double kExp2Shifter =
    6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
inline constexpr double kLn2 = 0.69314718055994530942;
// e^x = sum_{k<=7} x^k / k!, Horner order: p = kExp2Taylor[0], then p = p x + kExp2Taylor[i].
inline constexpr double kExp2Taylor[8] = {1.0 / 5040.0, 1.0 / 720.0, 1.0 / 120.0, 1.0 / 24.0,
                                          1.0 / 6.0,    0.5,         1.0,         1.0};

inline double exp2_clamped(double y) {
  const double t = y + kExp2Shifter;
  const double n = t - kExp2Shifter;
  const double x = (y - n) * kLn2;
  double p = kExp2Taylor[0];
#pragma GCC unroll 8
  for (int i = 1; i < 8; ++i) p = p * x + kExp2Taylor[i];
  // 2^n from the low bits of t (two's complement n in the mantissa): (bits + 1023) << 52 keeps
  // exactly the 11 exponent bits of n + 1023.
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(t);
  const double scale = std::bit_cast<double>((bits + 1023u) << 52);
  return p * scale;
}

inline double exp2_approx(double y) { return exp2_clamped(exp2_clamp(y)); }

}  // namespace brdf::rt

// polar_angle_rad(s, c): atan2(s, c) for s >= 0 (a zenith angle from its sine and cosine, or any
// angle in [0, pi]), without a call into libm: the per-pixel geometry needs two of them, and
// libm's atan2 was 15 % of the kernel's time. Octant reduction to r = min / max in [0, 1] (the
// division exact to rounding), then, for r > tan(pi/8), atan(r) = pi/4 + atan((r - 1)/(r + 1)),
// so that |t| <= tan(pi/8) and atan(t) = t + t z P(z), z = t^2, P of degree 10: the polynomial
// interpolating (atan(sqrt z) - sqrt z) / z^1.5 at 11 Chebyshev nodes of [0, tan^2(pi/8)],
// computed in 60-digit arithmetic (0.60 ulp from atan on that range in double). Always inlined:
// prepare_geometry's two calls are independent chains that the CPU then overlaps. The constants
// pi/4, pi/2, pi are added as a double and its remainder. Measured against std::atan2 within
// 2 ulp (tests/lut/test_fixed_point.cpp). Guards: (0, +0) -> 0, (0, -0) -> pi, as atan2; NaN in
// either argument gives NaN; a negative s is taken as |s| (callers pass a norm).
[[gnu::always_inline]] inline double polar_angle_rad(double s, double c) {
  constexpr double kPi4Hi = 0.78539816339744827900, kPi4Lo = 3.0616169978683830179e-17;
  constexpr double kPi2Hi = 1.5707963267948965580, kPi2Lo = 6.1232339957367660359e-17;
  constexpr double kPiHi = 3.1415926535897931160, kPiLo = 1.2246467991473532072e-16;
  constexpr double kTanPi8 = 0.41421356237309504880;
  double ay = std::fabs(s), ax = std::fabs(c);
  if (!(ay <= 1.7976931348623157e308 && ax <= 1.7976931348623157e308)) [[unlikely]] {
    if (std::isnan(ay) || std::isnan(ax)) return s + c;
    ay = std::isinf(ay) ? 1.0 : 0.0;  // an infinite side: the angle of its limit direction
    ax = std::isinf(ax) ? 1.0 : 0.0;
  }
  // Selections, not branches (the octants of successive pixels do not follow a pattern).
  const bool swap = ay > ax;  // the angle is above pi/4: atan2 = pi/2 - atan(ax / ay)
  const double num = swap ? ax : ay, den = swap ? ay : ax;
  if (!(den > 0)) [[unlikely]]
    return std::signbit(c) ? kPiHi : 0.0;  // s = c = 0
  const bool big = num > kTanPi8 * den;
  const double t = (big ? num - den : num) / (big ? num + den : den);
  const double z = t * t;
  // P(z) by Estrin's scheme (pairs, then powers z^2, z^4, z^8): the call is on the pixel's
  // critical path, and Estrin's dependent chain is 5 operations long where Horner's is 10 (4-8 %
  // of the kernel's time on three_materials); the rounding stays far below an ulp of the result,
  // since z P(z) <= 0.06 of t.
  constexpr double k[11] = {-0.3333333333333333,  0.1999999999999552,   -0.14285714284666542,
                            0.11111111015256361,  -0.09090904578123903, 0.07692183190826087,
                            -0.06664511447381948, 0.0585814891280221,   -0.0508544973794026,
                            0.03923165829558719,  -0.01917688711906226};
  const double z2 = z * z, z4 = z2 * z2, z8 = z4 * z4;
  const double r0 = (k[0] + k[1] * z) + (k[2] + k[3] * z) * z2;
  const double r1 = (k[4] + k[5] * z) + (k[6] + k[7] * z) * z2;
  const double r2 = (k[8] + k[9] * z) + k[10] * z2;
  const double p = (r0 + r1 * z4) + r2 * z8;
  double a = t + t * (z * p);
  a = (big ? kPi4Hi : 0.0) + (a + (big ? kPi4Lo : 0.0));  // exactly a when not big (a >= 0)
  a = swap ? kPi2Hi - (a - kPi2Lo) : a;
  return std::signbit(c) ? kPiHi - (a - kPiLo) : a;
}
