#pragma once
// Fixed-point formats as types, and the one saturating, rounding narrow that every conversion
// into a fixed-point value goes through. Standard library only (linked by the firmware).
//
// Notation (ARM's): Qm.n is a signed value of m + n bits, m integer bits including the sign,
// n fractional bits: range [-2^(m-1), 2^(m-1) - 2^-n], LSB 2^-n. UQm.n is unsigned, m + n
// bits: range [0, 2^m - 2^-n]. Example: Q1_15 is int16 in [-1, 1 - 2^-15]; UQ16_16 is uint32
// in [0, 65536 - 2^-16].
//
// Rounding and saturation (the whole policy, used everywhere):
//   * round to nearest, ties away from zero: the added error is at most 1/2 LSB;
//   * a value beyond the range saturates to the nearest end (min or max), never wraps;
//   * NaN narrows to 0 and is reported by `narrow_status` (callers that can see NaN check it).
// So a narrow adds at most 1/2 LSB inside the range, and |x - max| (or |x - min|) outside it.
//
// Per-column block floating point (the tables' format, lut/runtime/scaled_columns.h): column c
// of a table is a Q(32-n_c).n_c vector in int32 with its own n_c chosen so that the column's
// largest magnitude just fits; every column is then a fixed-point vector in the sense above.
#include <cmath>
#include <cstdint>
#include <limits>
#include <type_traits>

namespace brdf::rt {

enum class NarrowStatus : std::uint8_t { kExact, kRounded, kSaturated, kNaN };

namespace detail {

template <int Bits, bool Signed>
struct StorageFor {
  static_assert(Bits == 8 || Bits == 16 || Bits == 32 || Bits == 64, "m + n must be 8/16/32/64");
  using type = std::conditional_t<
      Bits == 8, std::conditional_t<Signed, std::int8_t, std::uint8_t>,
      std::conditional_t<
          Bits == 16, std::conditional_t<Signed, std::int16_t, std::uint16_t>,
          std::conditional_t<Bits == 32, std::conditional_t<Signed, std::int32_t, std::uint32_t>,
                             std::conditional_t<Signed, std::int64_t, std::uint64_t>>>>;
};

}  // namespace detail

// The narrow: x (a real value, already in units of the target's LSB, i.e. x * 2^n) rounded to
// nearest with ties away from zero and saturated to [lo, hi]. Every fixed-point conversion in
// the project ends here. `status` (optional) says what happened.
template <class Raw>
Raw saturating_round(double scaled, NarrowStatus* status = nullptr) {
  constexpr double lo = static_cast<double>(std::numeric_limits<Raw>::min());
  // hi as a double: for 64-bit types 2^63 - 1 is not representable, so compare against 2^63
  // (exclusive) and return max() for anything at or above it.
  constexpr double hi_excl = static_cast<double>(std::numeric_limits<Raw>::max()) + 1.0;
  NarrowStatus s = NarrowStatus::kExact;
  Raw out;
  if (scaled != scaled) {  // NaN: no value to keep
    s = NarrowStatus::kNaN;
    out = 0;
  } else {
    // round half away from zero, without llround's int64 range limits
    const double r = scaled >= 0 ? std::floor(scaled + 0.5) : std::ceil(scaled - 0.5);
    if (r < lo) {
      s = NarrowStatus::kSaturated;
      out = std::numeric_limits<Raw>::min();
    } else if (r >= hi_excl) {
      s = NarrowStatus::kSaturated;
      out = std::numeric_limits<Raw>::max();
    } else {
      out = static_cast<Raw>(r);
      if (r != scaled) s = NarrowStatus::kRounded;
    }
  }
  if (status != nullptr) *status = s;
  return out;
}

// Integer form of the same narrow for wide accumulators: `wide` has `shift` more fractional
// bits than the target; the result is wide / 2^shift rounded (ties away from zero) and
// saturated to Raw. shift in [-62, 62] (negative: fewer fractional bits, exact left shift).
template <class Raw>
constexpr Raw saturating_round_shift(std::int64_t wide, int shift, NarrowStatus* status = nullptr) {
  std::int64_t q = wide;
  NarrowStatus s = NarrowStatus::kExact;
  if (shift < 0) {
    // Fewer fractional bits than the target: an exact left shift unless it overflows.
    const int left = -shift;
    const std::int64_t limit = left >= 63 ? 0 : (std::numeric_limits<std::int64_t>::max() >> left);
    if (wide > limit || wide < -limit) {
      q = wide > 0 ? std::numeric_limits<std::int64_t>::max()
                   : std::numeric_limits<std::int64_t>::min();
    } else {
      q = wide * (std::int64_t{1} << left);
    }
  } else if (shift > 0) {
    const std::int64_t half = std::int64_t{1} << (shift - 1);
    const std::int64_t mask = (std::int64_t{1} << shift) - 1;
    const std::int64_t mag = wide >= 0 ? wide : -(wide + 1) + 1;  // |wide| (no overflow unless min)
    if (wide == std::numeric_limits<std::int64_t>::min()) {
      q = -(std::int64_t{1} << (63 - shift));
    } else {
      const std::int64_t rounded = (mag >> shift) + (((mag & mask) >= half) ? 1 : 0);
      q = wide >= 0 ? rounded : -rounded;
      if ((mag & mask) != 0) s = NarrowStatus::kRounded;
    }
  }
  constexpr auto lo = static_cast<std::int64_t>(std::numeric_limits<Raw>::min());
  constexpr std::int64_t hi = (std::is_same_v<Raw, std::uint64_t>)
                                  ? std::numeric_limits<std::int64_t>::max()
                                  : static_cast<std::int64_t>(std::numeric_limits<Raw>::max());
  if (q < lo) {
    q = lo;
    s = NarrowStatus::kSaturated;
  } else if (q > hi) {
    q = hi;
    s = NarrowStatus::kSaturated;
  }
  if (status != nullptr) *status = s;
  return static_cast<Raw>(q);
}

// A fixed-point value: M integer bits (including the sign when Signed), N fractional bits.
template <int M, int N, bool Signed>
class Fixed {
 public:
  static constexpr int kIntBits = M;
  static constexpr int kFracBits = N;
  static constexpr bool kSigned = Signed;
  using raw_type = typename detail::StorageFor<M + N, Signed>::type;

  static constexpr double lsb() { return 1.0 / static_cast<double>(std::uint64_t{1} << N); }
  static constexpr double min_value() {
    return static_cast<double>(std::numeric_limits<raw_type>::min()) * lsb();
  }
  static constexpr double max_value() {
    return static_cast<double>(std::numeric_limits<raw_type>::max()) * lsb();
  }

  constexpr Fixed() = default;
  static constexpr Fixed from_raw(raw_type r) {
    Fixed f;
    f.raw_ = r;
    return f;
  }
  // The narrow from a real value (policy above).
  static Fixed from_double(double x, NarrowStatus* status = nullptr) {
    return from_raw(saturating_round<raw_type>(std::ldexp(x, N), status));
  }
  // The narrow from a wide integer accumulator with `wide_frac_bits` >= N fractional bits.
  static constexpr Fixed from_wide(std::int64_t wide, int wide_frac_bits,
                                   NarrowStatus* status = nullptr) {
    return from_raw(saturating_round_shift<raw_type>(wide, wide_frac_bits - N, status));
  }

  constexpr raw_type raw() const { return raw_; }
  double to_double() const { return std::ldexp(static_cast<double>(raw_), -N); }
  float to_float() const { return static_cast<float>(to_double()); }
  constexpr bool operator==(const Fixed&) const = default;

 private:
  raw_type raw_ = 0;
};

using Q1_15 = Fixed<1, 15, true>;
using UQ0_16 = Fixed<0, 16, false>;
using Q1_31 = Fixed<1, 31, true>;
using Q2_30 = Fixed<2, 30, true>;
using Q8_24 = Fixed<8, 24, true>;
using Q16_16 = Fixed<16, 16, true>;
using UQ16_16 = Fixed<16, 16, false>;

}  // namespace brdf::rt
