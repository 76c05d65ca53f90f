#include "firmware/pipeline/nav_interpolator.h"

#include <algorithm>
#include <cmath>

namespace brdf::fw {

std::size_t nav_ring_capacity(double record_rate_hz, double history_s) {
  const double n = std::ceil(record_rate_hz * history_s);
  if (!(n > static_cast<double>(NavInterpolator::kMinRecords))) return NavInterpolator::kMinRecords;
  return n < 1e6 ? static_cast<std::size_t>(n) : std::size_t{1000000};
}

NavInterpolator::NavInterpolator(std::size_t capacity_records, double max_extrapolation_s,
                                 double max_gap_s)
    : max_extrapolation_s_(max_extrapolation_s),
      max_gap_s_(max_gap_s),
      ring_(std::max(capacity_records, std::size_t{2})) {}

bool NavInterpolator::push(const NavRecord& r) {
  if (size_ > 0 && !(r.t_utc_s > get(size_ - 1).t_utc_s)) return false;
  if (size_ == ring_.size()) {
    ring_[head_] = r;
    head_ = (head_ + 1) % ring_.size();
  } else {
    ring_[(head_ + size_) % ring_.size()] = r;
    ++size_;
  }
  return true;
}

NavSample NavInterpolator::blend(const NavRecord& a, const NavRecord& b, double f, NavQuality q) {
  auto lerp = [f](double x, double y) { return x + f * (y - x); };
  // Angles that wrap: interpolate along the shorter arc.
  auto arc = [f](double x, double y) {
    return std::remainder(x + f * std::remainder(y - x, 360.0), 360.0);
  };
  NavSample s;
  s.quality = q;
  s.lat_deg = lerp(a.lat_deg, b.lat_deg);
  s.lon_deg = arc(a.lon_deg, b.lon_deg);
  s.height_m = lerp(a.height_m, b.height_m);
  s.roll_deg = lerp(a.roll_deg, b.roll_deg);
  s.pitch_deg = lerp(a.pitch_deg, b.pitch_deg);
  s.yaw_deg = arc(a.yaw_deg, b.yaw_deg);
  return s;
}

NavSample NavInterpolator::at(double t) const {
  if (size_ == 0) return NavSample{};
  const NavRecord& last = get(size_ - 1);
  if (t >= last.t_utc_s) {
    if (size_ >= 2 && t - last.t_utc_s <= max_extrapolation_s_) {
      const NavRecord& prev = get(size_ - 2);
      if (last.t_utc_s - prev.t_utc_s <= max_gap_s_) {
        const double f = (t - prev.t_utc_s) / (last.t_utc_s - prev.t_utc_s);
        NavSample s =
            blend(prev, last, f,
                  t == last.t_utc_s ? NavQuality::kInterpolated : NavQuality::kExtrapolated);
        s.beyond_last_s = t - last.t_utc_s;
        return s;
      }
    }
    return blend(last, last, 0.0,
                 t == last.t_utc_s ? NavQuality::kInterpolated : NavQuality::kStale);
  }
  const NavRecord& first = get(0);
  if (t < first.t_utc_s) return blend(first, first, 0.0, NavQuality::kStale);
  // Bisection for the bracketing pair: get(lo).t <= t < get(hi).t.
  std::size_t lo = 0, hi = size_ - 1;
  while (hi - lo > 1) {
    const std::size_t mid = lo + (hi - lo) / 2;
    if (get(mid).t_utc_s <= t)
      lo = mid;
    else
      hi = mid;
  }
  const NavRecord& a = get(lo);
  const NavRecord& b = get(hi);
  if (b.t_utc_s - a.t_utc_s > max_gap_s_) {
    // A navigation outage: no interpolation across it.
    return t - a.t_utc_s <= b.t_utc_s - t ? blend(a, a, 0.0, NavQuality::kStale)
                                          : blend(b, b, 0.0, NavQuality::kStale);
  }
  return blend(a, b, (t - a.t_utc_s) / (b.t_utc_s - a.t_utc_s), NavQuality::kInterpolated);
}

}  // namespace brdf::fw
