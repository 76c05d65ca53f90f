#include "firmware/drivers/fake_sink.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>

#include "firmware/pipeline/pixel_flags.h"

namespace brdf::fw {
namespace {

constexpr const char* kFloatProducts[5] = {"radiance", "emission", "temperature", "glint",
                                           "lambertian_delta"};

}  // namespace

FakeSink::FakeSink(Sink* inner, const std::uint8_t* bad) : inner_(inner), bad_(bad) {}

void FakeSink::reserve(std::size_t lines, std::size_t markers) {
  lines_.reserve(lines);
  holes_.reserve(256);
  failed_lines_.reserve(lines);
  markers_.reserve(markers);
}

bool FakeSink::full_now() {
  const std::uint64_t call = calls_++;
  while (next_window_ < windows_.size() &&
         windows_[next_window_].first_call + windows_[next_window_].calls <= call)
    ++next_window_;
  return next_window_ < windows_.size() && windows_[next_window_].first_call <= call;
}

void FakeSink::cover(std::uint64_t first, std::uint64_t last, bool is_line) {
  if (first > covered_until_) {
    if (holes_.size() < holes_.capacity())
      holes_.push_back({covered_until_, first - 1});
    else
      ++overflow_;
  } else if (first < covered_until_) {
    // A late record (a write gap recorded after the sink took writes again) fills holes.
    bool filled = false;
    for (std::size_t i = 0; i < holes_.size();) {
      auto& [lo, hi] = holes_[i];
      if (last < lo || first > hi) {
        ++i;
        continue;
      }
      filled = true;
      if (first <= lo && last >= hi) {
        holes_.erase(holes_.begin() + static_cast<std::ptrdiff_t>(i));
        continue;
      }
      if (first > lo && last < hi) {  // splits the hole
        const std::pair<std::uint64_t, std::uint64_t> upper{last + 1, hi};
        hi = first - 1;
        if (holes_.size() < holes_.capacity())
          holes_.insert(holes_.begin() + static_cast<std::ptrdiff_t>(i) + 1, upper);
        else
          ++overflow_;
        break;
      }
      if (first <= lo)
        lo = last + 1;
      else
        hi = first - 1;
      ++i;
    }
    if (is_line && !filled) ++duplicates_;
  }
  if (last + 1 > covered_until_) covered_until_ = last + 1;
}

std::uint64_t FakeSink::hole_frames() const {
  std::uint64_t n = 0;
  for (const auto& [lo, hi] : holes_) n += hi - lo + 1;
  return n;
}

std::string FakeSink::first_hole() const {
  if (holes_.empty()) return {};
  return "frames " + std::to_string(holes_.front().first) + "-" +
         std::to_string(holes_.front().second) + " are neither written nor inside a written gap";
}

Status FakeSink::open(const SinkLayout& layout) {
  layout_ = layout;
  raw_ = flags_ = -1;
  for (int& f : floats_) f = -1;
  for (std::size_t p = 0; p < layout_.products.size(); ++p) {
    const std::string& name = layout_.products[p].name;
    if (name == "raw") raw_ = static_cast<int>(p);
    if (name == "flags") flags_ = static_cast<int>(p);
    for (int k = 0; k < 5; ++k)
      if (name == kFloatProducts[k]) floats_[k] = static_cast<int>(p);
  }
  closed_ = false;
  covered_until_ = 0;
  holes_.clear();
  if (inner_ != nullptr) {
    const Status s = inner_->open(layout);
    if (s != Status::kOk) error_.set("%s", inner_->last_error());
    return s;
  }
  return Status::kOk;
}

Status FakeSink::write_marker(const Marker& marker) {
  if (full_now()) {
    ++failed_markers_;
    error_.set("fake sink: marker %s at %llu: No space left on device (errno 28)",
               marker_kind_name(marker.kind), static_cast<unsigned long long>(marker.first));
    return Status::kIoError;
  }
  if (inner_ != nullptr) {
    if (const Status s = inner_->write_marker(marker); s != Status::kOk) {
      ++inner_errors_;
      error_.set("%s", inner_->last_error());
      return s;
    }
  }
  ++markers_accepted_;
  if (marker.kind == MarkerKind::kGap) cover(marker.first, marker.last, false);
  if (markers_.size() < markers_.capacity())
    markers_.push_back(marker);
  else
    ++overflow_;
  return Status::kOk;
}

void FakeSink::check_line(const LineRecord& r, std::span<const void* const> data,
                          FakeSinkLine& out) {
  out.sequence = r.sequence;
  out.time_quality = r.time_quality;
  out.nav_quality = r.nav_quality;
  out.lut_generation = r.lut_generation;
  out.masked_pixels = r.masked_pixels;
  const std::uint32_t w = layout_.samples;
  const std::uint32_t bands = static_cast<std::uint32_t>(layout_.wavelength_um.size());
  // The flags product as its spec says: uint32 (the pipeline's), uint16 (older layouts).
  const void* flags = flags_ >= 0 ? data[static_cast<std::size_t>(flags_)] : nullptr;
  const bool flags32 =
      flags_ >= 0 && layout_.products[static_cast<std::size_t>(flags_)].type == EnviType::kU32;
  const auto flag_at = [&](std::uint32_t x) -> std::uint32_t {
    return flags32 ? static_cast<const std::uint32_t*>(flags)[x]
                   : static_cast<const std::uint16_t*>(flags)[x];
  };
  const bool nav_stale = r.nav_quality == NavQuality::kStale || r.nav_quality == NavQuality::kNone;
  if (flags != nullptr && nav_stale)
    for (std::uint32_t x = 0; x < w; ++x)
      if (!(flag_at(x) & kFwNavStale)) ++out.nav_stale_flag_missing;
  if (raw_ < 0) return;
  const auto* raw = static_cast<const std::uint16_t*>(data[static_cast<std::size_t>(raw_)]);
  for (std::uint32_t b = 0; b < bands; ++b) {
    for (std::uint32_t x = 0; x < w; ++x) {
      const std::size_t i = std::size_t{b} * w + x;
      const bool saturated = raw[i] == 0xFFFF;
      const bool bad = bad_ != nullptr && bad_[i] != 0;
      if (!saturated && !bad) continue;
      ++masked_samples_seen_;
      const std::uint32_t need = (saturated ? kFwSaturatedCounts : 0u) | (bad ? kFwBadPixel : 0u);
      bool ok = flags == nullptr || (flag_at(x) & need) == need;
      const char* what = ok ? nullptr : "pixel flag missing";
      for (int k = 0; k < 5 && ok; ++k) {
        if (floats_[k] < 0) continue;
        const float v = static_cast<const float*>(data[static_cast<std::size_t>(floats_[k])])[i];
        // The radiance of a saturated count is +FLT_MAX (calibration.h: above every saturation
        // radiance, so the kernel flags it): a sentinel, not a number computed from the count.
        const bool sentinel = k == 0 && saturated && !bad && v == std::numeric_limits<float>::max();
        if (!std::isnan(v) && !sentinel) {
          ok = false;
          what = kFloatProducts[k];
        }
      }
      if (ok) continue;
      if (masked_violations_++ == 0) {
        char text[256];
        std::snprintf(text, sizeof text, "frame %llu band %u pixel %u (%s%s): %s holds a number",
                      static_cast<unsigned long long>(r.sequence), b, x,
                      saturated ? "saturated" : "", bad ? " bad element" : "", what);
        first_violation_ = text;
      }
    }
  }
}

Status FakeSink::write_line(const LineRecord& record, std::span<const void* const> data) {
  if (record.time_quality != TimeQuality::kPpsLocked) ++offered_not_locked_;
  if (record.nav_quality == NavQuality::kStale || record.nav_quality == NavQuality::kNone)
    ++offered_nav_degraded_;
  if (full_now()) {
    if (failed_lines_.size() < failed_lines_.capacity())
      failed_lines_.push_back(record.sequence);
    else
      ++overflow_;
    error_.set("fake sink: line %llu: No space left on device (errno 28)",
               static_cast<unsigned long long>(record.sequence));
    return Status::kIoError;
  }
  if (inner_ != nullptr) {
    if (const Status s = inner_->write_line(record, data); s != Status::kOk) {
      ++inner_errors_;
      error_.set("%s", inner_->last_error());
      return s;
    }
  }
  ++lines_accepted_;
  cover(record.sequence, record.sequence, true);
  FakeSinkLine line;
  check_line(record, data, line);
  if (lines_.size() < lines_.capacity())
    lines_.push_back(line);
  else
    ++overflow_;
  return Status::kOk;
}

Status FakeSink::close() {
  closed_ = true;
  if (inner_ != nullptr) {
    const Status s = inner_->close();
    if (s != Status::kOk) error_.set("%s", inner_->last_error());
    return s;
  }
  return Status::kOk;
}

}  // namespace brdf::fw
