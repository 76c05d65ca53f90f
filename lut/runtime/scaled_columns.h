#pragma once
// Per-column block floating point: the storage format of every table of a correction file.
// Standard library only.
//
// A rows x cols matrix is stored row-major as int32 raw values; column c has its own number of
// fractional bits n_c, so element (r, c) is raw * 2^-n_c: column c is a Q(32-n_c).n_c
// fixed-point vector (lut/runtime/fixed_point.h). encode() picks, per column, the largest n_c
// for which the column's largest magnitude still fits (|raw| <= 2^31 - 1), so every column
// keeps 31 significant bits at its peak: the quantization error of element (r, c) is at most
// 2^-(n_c + 1) <= 2^-31 * max_r |v(r, c)| (half an LSB; the narrow of fixed_point.h).
// n_c is limited to [kMinFracBits, kMaxFracBits]; a column whose peak needs n_c below the limit
// saturates, which encode() reports (the baker refuses such a table).
//
// In the file: one i32 section: rows, cols, then cols values of n_c, then rows*cols raw values.
#include <cstdint>
#include <string>
#include <vector>

#include "lut/format/lut_file.h"

namespace brdf::rt {

struct ScaledColumns {
  static constexpr int kMinFracBits = -60;
  static constexpr int kMaxFracBits = 120;

  std::uint32_t rows = 0, cols = 0;
  std::vector<std::int32_t> raw;        // rows * cols, row-major
  std::vector<std::int32_t> frac_bits;  // n_c per column

  double value(std::uint32_t r, std::uint32_t c) const;
  // 2^-n_c (exact in double for the allowed n_c).
  double scale(std::uint32_t c) const;

  struct EncodeReport {
    double max_abs_error = 0;  // max |decoded - value| over all elements
    bool saturated = false;    // some column exceeded the kMinFracBits range
  };
  // `values` is rows*cols, row-major. NaN or infinite values are refused (std::invalid_argument:
  // a programmer error of the baker).
  static ScaledColumns encode(std::uint32_t rows, std::uint32_t cols,
                              const std::vector<double>& values, EncodeReport* report = nullptr);

  std::vector<std::int32_t> serialize() const;
  // Validates sizes and n_c ranges; FormatError naming `what`.
  static ScaledColumns parse(const std::vector<std::int32_t>& words, const std::string& what);
};

}  // namespace brdf::rt
