#include "lut/runtime/scaled_columns.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "lut/runtime/fixed_point.h"

namespace brdf::rt {

double ScaledColumns::value(std::uint32_t r, std::uint32_t c) const {
  return static_cast<double>(raw[static_cast<std::size_t>(r) * cols + c]) * scale(c);
}

double ScaledColumns::scale(std::uint32_t c) const { return std::ldexp(1.0, -frac_bits[c]); }

ScaledColumns ScaledColumns::encode(std::uint32_t rows, std::uint32_t cols,
                                    const std::vector<double>& values, EncodeReport* report) {
  if (values.size() != static_cast<std::size_t>(rows) * cols)
    throw std::invalid_argument("ScaledColumns::encode: size mismatch");
  ScaledColumns out;
  out.rows = rows;
  out.cols = cols;
  out.raw.resize(values.size());
  out.frac_bits.resize(cols);
  EncodeReport rep;
  constexpr double kRawMax = 2147483647.0;
  for (std::uint32_t c = 0; c < cols; ++c) {
    double peak = 0;
    for (std::uint32_t r = 0; r < rows; ++r) {
      const double v = values[static_cast<std::size_t>(r) * cols + c];
      if (!std::isfinite(v)) throw std::invalid_argument("ScaledColumns::encode: non-finite value");
      peak = std::max(peak, std::abs(v));
    }
    int n = kMaxFracBits;
    if (peak > 0) {
      // Largest n with round(peak * 2^n) <= 2^31 - 1: start from the exponent, step down once
      // if rounding would reach 2^31.
      int e = 0;
      std::frexp(peak, &e);  // peak = m * 2^e, m in [0.5, 1)
      n = 31 - e;
      if (std::floor(std::ldexp(peak, n) + 0.5) > kRawMax) --n;
      n = std::min(n, kMaxFracBits);
      if (n < kMinFracBits) {
        n = kMinFracBits;
        rep.saturated = true;
      }
    }
    out.frac_bits[c] = n;
    for (std::uint32_t r = 0; r < rows; ++r) {
      const std::size_t i = static_cast<std::size_t>(r) * cols + c;
      NarrowStatus st;
      out.raw[i] = saturating_round<std::int32_t>(std::ldexp(values[i], n), &st);
      if (st == NarrowStatus::kSaturated) rep.saturated = true;
      rep.max_abs_error = std::max(rep.max_abs_error, std::abs(out.value(r, c) - values[i]));
    }
  }
  if (report != nullptr) *report = rep;
  return out;
}

std::vector<std::int32_t> ScaledColumns::serialize() const {
  std::vector<std::int32_t> w;
  w.reserve(2 + cols + raw.size());
  w.push_back(static_cast<std::int32_t>(rows));
  w.push_back(static_cast<std::int32_t>(cols));
  w.insert(w.end(), frac_bits.begin(), frac_bits.end());
  w.insert(w.end(), raw.begin(), raw.end());
  return w;
}

ScaledColumns ScaledColumns::parse(const std::vector<std::int32_t>& words,
                                   const std::string& what) {
  if (words.size() < 2) throw lut::FormatError(what + ": scaled table shorter than its header");
  if (words[0] < 0 || words[1] < 0) throw lut::FormatError(what + ": negative table dimensions");
  ScaledColumns out;
  out.rows = static_cast<std::uint32_t>(words[0]);
  out.cols = static_cast<std::uint32_t>(words[1]);
  const std::uint64_t need = 2 + std::uint64_t{out.cols} + std::uint64_t{out.rows} * out.cols;
  if (need != words.size())
    throw lut::FormatError(what + ": " + std::to_string(out.rows) + " x " +
                           std::to_string(out.cols) + " table needs " + std::to_string(need) +
                           " words, section has " + std::to_string(words.size()));
  out.frac_bits.assign(words.begin() + 2, words.begin() + 2 + out.cols);
  for (const int n : out.frac_bits)
    if (n < kMinFracBits || n > kMaxFracBits)
      throw lut::FormatError(what + ": column scale 2^-" + std::to_string(n) + " is out of range");
  out.raw.assign(words.begin() + 2 + out.cols, words.end());
  return out;
}

}  // namespace brdf::rt
