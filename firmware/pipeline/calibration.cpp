#include "firmware/pipeline/calibration.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include "firmware/pipeline/pixel_flags.h"
#include "lut/format/lut_file.h"

namespace brdf::fw {

Calibration::Calibration(std::uint32_t pixels, std::uint32_t bands, std::vector<float> gain,
                         std::vector<float> offset, std::vector<std::uint8_t> bad)
    : pixels_(pixels),
      bands_(bands),
      gain_(std::move(gain)),
      offset_(std::move(offset)),
      bad_(std::move(bad)) {
  const std::size_t n = std::size_t{pixels} * bands;
  if (pixels == 0 || bands == 0 || gain_.size() != n || offset_.size() != n || bad_.size() != n)
    throw std::invalid_argument("calibration: " + std::to_string(pixels) + " x " +
                                std::to_string(bands) +
                                " needs that many gains, offsets and flags");
  // A non-finite coefficient can never give a radiance: mark the element bad.
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(gain_[i]) || !std::isfinite(offset_[i])) bad_[i] = 1;
}

Calibration Calibration::from_two_views(std::uint32_t pixels, std::uint32_t bands,
                                        std::span<const float> cold, std::span<const float> hot,
                                        std::span<const double> l_cold,
                                        std::span<const double> l_hot, double min_response) {
  const std::size_t n = std::size_t{pixels} * bands;
  if (cold.size() != n || hot.size() != n || l_cold.size() != bands || l_hot.size() != bands)
    throw std::invalid_argument("calibration: two-view inputs do not match " +
                                std::to_string(pixels) + " pixels x " + std::to_string(bands) +
                                " bands");
  std::vector<float> gain(n), offset(n);
  std::vector<std::uint8_t> bad(n, 0);
  for (std::uint32_t b = 0; b < bands; ++b) {
    for (std::uint32_t x = 0; x < pixels; ++x) {
      const std::size_t i = std::size_t{b} * pixels + x;
      const double response = static_cast<double>(hot[i]) - static_cast<double>(cold[i]);
      // Guard: a saturated view or a response below the floor has no usable slope.
      const bool saturated = cold[i] >= kSaturatedCount || hot[i] >= kSaturatedCount;
      if (saturated || !(response >= min_response)) {
        bad[i] = 1;
        gain[i] = offset[i] = 0.0f;
        continue;
      }
      const double g = (l_hot[b] - l_cold[b]) / response;
      gain[i] = static_cast<float>(g);
      offset[i] = static_cast<float>(l_cold[b] - g * static_cast<double>(cold[i]));
    }
  }
  return Calibration(pixels, bands, std::move(gain), std::move(offset), std::move(bad));
}

std::uint64_t Calibration::bad_count() const {
  std::uint64_t n = 0;
  for (const std::uint8_t b : bad_) n += b != 0 ? 1 : 0;
  return n;
}

void Calibration::apply(const std::uint16_t* counts, float* radiance, std::uint32_t* pixel_flags,
                        CalibrationStats& stats) const {
  constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
  constexpr float kSaturatedRadiance = std::numeric_limits<float>::max();
  for (std::uint32_t b = 0; b < bands_; ++b) {
    const std::size_t row = std::size_t{b} * pixels_;
    const std::uint16_t* c = counts + row;
    const float* g = gain_.data() + row;
    const float* o = offset_.data() + row;
    const std::uint8_t* bad = bad_.data() + row;
    float* r = radiance + row;
    for (std::uint32_t x = 0; x < pixels_; ++x) {
      if (bad[x] != 0) {
        r[x] = kNaN;
        pixel_flags[x] |= kFwBadPixel;
        ++stats.bad_samples;
      } else if (c[x] == kSaturatedCount) {
        r[x] = kSaturatedRadiance;
        pixel_flags[x] |= kFwSaturatedCounts;
        ++stats.saturated_samples;
      } else {
        r[x] = g[x] * static_cast<float>(c[x]) + o[x];
      }
    }
  }
}

Calibration Calibration::read(const std::string& path) {
  const lut::LutFile f = lut::LutFile::read(path);
  const auto shape = f.array<std::uint32_t>("cal.shape");
  if (shape.size() != 2)
    throw lut::FormatError(path + ": section 'cal.shape' holds " + std::to_string(shape.size()) +
                           " values, expected 2 (pixels, bands)");
  const std::size_t n = std::size_t{shape[0]} * shape[1];
  auto gain = f.array<float>("cal.gain");
  auto offset = f.array<float>("cal.offset");
  auto bad = f.array<std::uint8_t>("cal.bad");
  if (shape[0] == 0 || shape[1] == 0 || gain.size() != n || offset.size() != n || bad.size() != n)
    throw lut::FormatError(path + ": calibration of " + std::to_string(shape[0]) + " x " +
                           std::to_string(shape[1]) + " has " + std::to_string(gain.size()) +
                           " gains, " + std::to_string(offset.size()) + " offsets, " +
                           std::to_string(bad.size()) + " flags");
  return Calibration(shape[0], shape[1], std::move(gain), std::move(offset), std::move(bad));
}

void Calibration::write(const std::string& path) const {
  lut::FileWriter w;
  const std::uint32_t shape[2] = {pixels_, bands_};
  w.add_array<std::uint32_t>("cal.shape", shape);
  w.add_array<float>("cal.gain", gain_);
  w.add_array<float>("cal.offset", offset_);
  w.add_array<std::uint8_t>("cal.bad", bad_);
  w.write(path);
}

}  // namespace brdf::fw
