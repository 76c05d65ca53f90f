#pragma once
// Navigation at a line's time, from the records received so far (a ring allocated once, sized
// to the record rate; no allocation per record).
//   between two records no more than max_gap_s apart: linear interpolation (yaw and longitude
//     along the shorter arc), NavQuality::kInterpolated;
//   after the last record by at most max_extrapolation_s: linear extrapolation from the last two,
//     kExtrapolated (NavSample::beyond_last_s says how far: the caller flags it past its limit);
//   otherwise the nearest record's values, kStale (and kNone before any record).
// Records must come in increasing time; a record not after the previous one is refused.
#include <cstdint>
#include <vector>

#include "firmware/drivers/nav_source.h"
#include "firmware/drivers/sink.h"

namespace brdf::fw {

struct NavSample {
  NavQuality quality = NavQuality::kNone;
  double lat_deg = 0, lon_deg = 0, height_m = 0;
  double roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  double beyond_last_s = 0;  // t - the last record's time when extrapolated, else 0
};

// Records the ring holds: history_s of records at record_rate_hz, at least kMinRecords.
std::size_t nav_ring_capacity(double record_rate_hz, double history_s);

class NavInterpolator {
 public:
  static constexpr std::size_t kMinRecords = 16;
  explicit NavInterpolator(std::size_t capacity_records = 64, double max_extrapolation_s = 0.1,
                           double max_gap_s = 0.04);

  // false when the record is not later than the previous one (it is dropped).
  bool push(const NavRecord& r);
  NavSample at(double t_utc_s) const;
  double latest_time() const { return size_ > 0 ? get(size_ - 1).t_utc_s : 0.0; }
  std::size_t size() const { return size_; }
  std::size_t capacity() const { return ring_.size(); }

 private:
  const NavRecord& get(std::size_t i) const { return ring_[(head_ + i) % ring_.size()]; }
  static NavSample blend(const NavRecord& a, const NavRecord& b, double f, NavQuality q);

  double max_extrapolation_s_;
  double max_gap_s_;
  std::vector<NavRecord> ring_;
  std::size_t head_ = 0, size_ = 0;
};

}  // namespace brdf::fw
