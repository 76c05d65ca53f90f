#pragma once
// Line time from the GPS PPS and the frame trigger.
//
// A PPS edge marks a whole UTC second; the system clock (disciplined by the GPS receiver's
// time messages) only says WHICH second: the label is round(realtime at the edge). Between
// edges, UTC is carried by the monotonic clock at the rate measured between the last two edges:
//   utc(t) = label + (t - t_pps) * 1e9 / rate_ns_per_s,   drift_ppm = (rate - 1e9) / 1e3.
// Quality per instant:
//   kPpsLocked  the last edge is at most lock_window_ns old and a rate has been measured;
//   kHoldover   the last edge is older, up to holdover_limit_ns: same formula, last rate;
//   kFreeRun    no edge yet, or older than the holdover limit: UTC from the system clock.
// Edge screening: an edge in the same UTC second as the previous one is a glitch (ignored);
// an interval whose rate is off by more than max_rate_error_ppm restarts the rate measurement.
//
// Frame trigger: edges are kept in a small ring; a frame's exposure instant is the latest
// trigger edge in (buffer timestamp - trigger_window_ns, buffer timestamp]. No edge there:
// the buffer timestamp is used and the line says so (trigger_matched = false).
#include <array>
#include <cstdint>

#include "firmware/drivers/clock.h"
#include "firmware/drivers/sink.h"
#include "firmware/drivers/sync_lines.h"

namespace brdf::fw {

struct TimeKeeperConfig {
  std::int64_t lock_window_ns = 1'500'000'000;
  std::int64_t holdover_limit_ns = 60 * kNsPerSecond;
  double max_rate_error_ppm = 500.0;
  std::int64_t trigger_window_ns = 20'000'000;  // two nominal line periods
};

struct TimeStamp {
  double t_utc_s = 0;
  TimeQuality quality = TimeQuality::kFreeRun;
  float drift_ppm = 0;
  float since_pps_s = -1;
};

class TimeKeeper {
 public:
  TimeKeeper(const Clock& clock, TimeKeeperConfig config = {});

  void on_event(const SyncEvent& event);
  TimeStamp stamp(std::int64_t monotonic_ns) const;
  // Exposure instant for a buffer timestamp (see above); true when a trigger edge matched.
  bool exposure_time(std::int64_t buffer_ns, std::int64_t& exposure_ns) const;

  std::uint64_t pps_edges() const { return pps_edges_; }
  std::uint64_t pps_glitches() const { return pps_glitches_; }
  std::uint64_t pps_rate_rejects() const { return pps_rate_rejects_; }
  // Whole seconds for which no PPS edge arrived between two accepted edges.
  std::uint64_t pps_missed_seconds() const { return pps_missed_seconds_; }
  std::uint64_t trigger_edges() const { return trigger_edges_; }

 private:
  const Clock& clock_;
  TimeKeeperConfig config_;
  bool have_pps_ = false;
  bool have_rate_ = false;
  std::int64_t pps_ns_ = 0;       // monotonic time of the last accepted edge
  std::int64_t pps_label_s_ = 0;  // the UTC second it marks
  double rate_ns_per_s_ = 1e9;
  std::uint64_t pps_edges_ = 0, pps_glitches_ = 0, pps_rate_rejects_ = 0, pps_missed_seconds_ = 0;
  std::uint64_t trigger_edges_ = 0;
  std::array<std::int64_t, 16> triggers_{};  // ring of recent trigger edges
  std::size_t trigger_next_ = 0;
};

}  // namespace brdf::fw
