#include "firmware/pipeline/time_keeper.h"

#include <algorithm>
#include <cmath>

namespace brdf::fw {

TimeKeeper::TimeKeeper(const Clock& clock, TimeKeeperConfig config)
    : clock_(clock), config_(config) {}

void TimeKeeper::on_event(const SyncEvent& e) {
  if (e.source == SyncSource::kFrameTrigger) {
    triggers_[trigger_edges_ % triggers_.size()] = e.timestamp_ns;  // edge number n + 1 at n
    ++trigger_edges_;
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
      fit_count_ = 0;
    }
  }
  have_pps_ = true;
  pps_ns_ = e.timestamp_ns;
  pps_label_s_ = label;
  fit_label_s_[fit_next_] = label;
  fit_edge_ns_[fit_next_] = e.timestamp_ns;
  fit_next_ = (fit_next_ + 1) % fit_window();
  fit_count_ = std::min(fit_count_ + 1, fit_window());
  if (have_rate_ && fit_count_ >= 3) fit_rate();
}

std::size_t TimeKeeper::fit_window() const {
  return std::clamp<std::size_t>(config_.rate_fit_edges, 2, kMaxFitEdges);
}

// Least squares of edge time against label over the ring: the slope is the rate (ns per UTC
// second), the fitted line at the last label the anchor. Offsets from the newest edge keep the
// sums exact in doubles.
void TimeKeeper::fit_rate() {
  const std::size_t n = fit_count_;
  double sx = 0, sy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    sx += static_cast<double>(fit_label_s_[i] - pps_label_s_);
    sy += static_cast<double>(fit_edge_ns_[i] - pps_ns_);
  }
  const double mx = sx / static_cast<double>(n), my = sy / static_cast<double>(n);
  double sxx = 0, sxy = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const double dx = static_cast<double>(fit_label_s_[i] - pps_label_s_) - mx;
    sxx += dx * dx;
    sxy += dx * (static_cast<double>(fit_edge_ns_[i] - pps_ns_) - my);
  }
  if (!(sxx > 0)) return;
  const double rate = sxy / sxx;
  if (std::abs((rate - 1e9) / 1e3) > config_.max_rate_error_ppm) return;
  rate_ns_per_s_ = rate;
  pps_ns_ += static_cast<std::int64_t>(std::llround(my - rate * mx));  // the line at the label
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

TriggerMatch TimeKeeper::match_trigger(std::int64_t expected_edge_ns) {
  TriggerMatch m;
  const std::uint64_t kept = triggers_.size();
  const std::uint64_t first = trigger_edges_ > kept ? trigger_edges_ - kept : 0;
  std::int64_t best = 0;
  for (std::uint64_t n = std::max(first, paired_index_); n < trigger_edges_; ++n) {
    const std::int64_t t = triggers_[n % kept];
    const std::int64_t off = t > expected_edge_ns ? t - expected_edge_ns : expected_edge_ns - t;
    if (off > config_.trigger_window_ns) continue;
    if (!m.matched || off < best) {
      m.matched = true;
      m.edge_ns = t;
      m.edge_index = n + 1;
      best = off;
    }
  }
  if (!m.matched) return m;
  m.edges_skipped = paired_index_ > 0 ? m.edge_index - paired_index_ - 1 : 0;
  paired_index_ = m.edge_index;
  return m;
}

}  // namespace brdf::fw
