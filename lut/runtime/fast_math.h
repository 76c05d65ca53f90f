#pragma once
// Transcendental-free helpers for the per-sample loops of the kernel. Standard library only.
#include <bit>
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
inline double exp2_clamped(double y) {
  constexpr double kShifter = 6755399441055744.0;  // 1.5 * 2^52: adding it rounds to an integer
  const double t = y + kShifter;
  const double n = t - kShifter;
  const double x = (y - n) * 0.69314718055994530942;
  // e^x, Horner form of sum_{k<=7} x^k / k!
  double p = 1.0 / 5040.0;
  p = p * x + 1.0 / 720.0;
  p = p * x + 1.0 / 120.0;
  p = p * x + 1.0 / 24.0;
  p = p * x + 1.0 / 6.0;
  p = p * x + 0.5;
  p = p * x + 1.0;
  p = p * x + 1.0;
  // 2^n from the low bits of t (two's complement n in the mantissa): (bits + 1023) << 52 keeps
  // exactly the 11 exponent bits of n + 1023.
  const std::uint64_t bits = std::bit_cast<std::uint64_t>(t);
  const double scale = std::bit_cast<double>((bits + 1023u) << 52);
  return p * scale;
}

inline double exp2_approx(double y) { return exp2_clamped(exp2_clamp(y)); }

}  // namespace brdf::rt
