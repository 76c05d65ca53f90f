#include "firmware/pipeline/time_keeper.h"

#include <cmath>

namespace brdf::fw {

TimeKeeper::TimeKeeper(const Clock& clock, TimeKeeperConfig config)
    : clock_(clock), config_(config) {}

void TimeKeeper::on_event(const SyncEvent& e) {
  if (e.source == SyncSource::kFrameTrigger) {
    ++trigger_edges_;
    triggers_[trigger_next_] = e.timestamp_ns;
    trigger_next_ = (trigger_next_ + 1) % triggers_.size();
    return;
  }
  // Label the edge with the UTC second the system clock puts it nearest to.
  const std::int64_t real_at_edge = clock_.realtime_ns() - (clock_.monotonic_ns() - e.timestamp_ns);
  const std::int64_t label = (real_at_edge + kNsPerSecond / 2) / kNsPerSecond -
                             (real_at_edge + kNsPerSecond / 2 < 0 ? 1 : 0);
  if (have_pps_ && label <= pps_label_s_) {
    ++pps_glitches_;  // a second edge within the same second
    return;
  }
  ++pps_edges_;
  if (have_pps_) {
    const std::int64_t seconds = label - pps_label_s_;
    if (seconds > 1) pps_missed_seconds_ += static_cast<std::uint64_t>(seconds - 1);
    const double rate =
        static_cast<double>(e.timestamp_ns - pps_ns_) / static_cast<double>(seconds);
    const double ppm = (rate - 1e9) / 1e3;
    if (std::abs(ppm) <= config_.max_rate_error_ppm) {
      rate_ns_per_s_ = rate;
      have_rate_ = true;
    } else {
      ++pps_rate_rejects_;  // an edge out of place: measure the rate again from here
      have_rate_ = false;
      rate_ns_per_s_ = 1e9;
    }
  }
  have_pps_ = true;
  pps_ns_ = e.timestamp_ns;
  pps_label_s_ = label;
}

TimeStamp TimeKeeper::stamp(std::int64_t t) const {
  TimeStamp s;
  const std::int64_t age = t - pps_ns_;
  if (have_pps_ && age <= config_.holdover_limit_ns) {
    s.t_utc_s = static_cast<double>(pps_label_s_) + static_cast<double>(age) / rate_ns_per_s_;
    s.quality = (have_rate_ && age <= config_.lock_window_ns) ? TimeQuality::kPpsLocked
                                                              : TimeQuality::kHoldover;
    s.drift_ppm = have_rate_ ? static_cast<float>((rate_ns_per_s_ - 1e9) / 1e3) : 0.0f;
    s.since_pps_s = static_cast<float>(static_cast<double>(age) / 1e9);
    return s;
  }
  s.quality = TimeQuality::kFreeRun;
  s.t_utc_s = static_cast<double>(clock_.realtime_ns() - (clock_.monotonic_ns() - t)) / 1e9;
  s.since_pps_s = have_pps_ ? static_cast<float>(static_cast<double>(age) / 1e9) : -1.0f;
  return s;
}

bool TimeKeeper::exposure_time(std::int64_t buffer_ns, std::int64_t& exposure_ns) const {
  bool found = false;
  std::int64_t best = 0;
  const std::size_t n = trigger_edges_ < triggers_.size() ? trigger_edges_ : triggers_.size();
  for (std::size_t i = 0; i < n; ++i) {
    const std::int64_t t = triggers_[i];
    if (t <= buffer_ns && t > buffer_ns - config_.trigger_window_ns && (!found || t > best)) {
      best = t;
      found = true;
    }
  }
  exposure_ns = found ? best : buffer_ns;
  return found;
}

}  // namespace brdf::fw
