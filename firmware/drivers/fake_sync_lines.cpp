#include "firmware/drivers/fake_sync_lines.h"

#include <algorithm>
#include <cstring>

namespace brdf::fw {

FakeSyncLines::FakeSyncLines(FakeClock& clock, FakeSyncConfig config)
    : clock_(clock), config_(std::move(config)) {
  healthy_history_.reserve(1024);
  // The first PPS edge not yet in the past.
  const std::int64_t utc = clock_.true_utc_ns_at(clock_.monotonic_ns());
  next_pps_second_ = utc / kNsPerSecond;
  while (pps_time(next_pps_second_) < clock_.monotonic_ns()) ++next_pps_second_;
  next_pps_second_ -= config_.pps_history_s;
  skip_outages();
  if (config_.trigger_period_ns <= 0) config_.trigger_enabled = false;
}

std::int64_t FakeSyncLines::pps_time(std::int64_t utc_second) const {
  const std::int64_t jitter = utc_second % 2 == 0 ? config_.pps_jitter_ns : -config_.pps_jitter_ns;
  return clock_.monotonic_at_true_utc_ns(utc_second * kNsPerSecond) + config_.pps_offset_ns +
         jitter;
}

bool FakeSyncLines::in_outage(std::int64_t utc_second) const {
  for (const PpsOutage& o : config_.pps_outages)
    if (utc_second >= o.from_utc_s && utc_second < o.to_utc_s) return true;
  return false;
}

void FakeSyncLines::skip_outages() {
  while (in_outage(next_pps_second_)) ++next_pps_second_;
}

Status FakeSyncLines::wait_event(std::chrono::nanoseconds timeout, SyncEvent& event) {
  while (std::find(config_.missing_triggers.begin(), config_.missing_triggers.end(),
                   next_trigger_k_) != config_.missing_triggers.end())
    ++next_trigger_k_;
  if (inject_times_ > 0) {
    --inject_times_;
    error_.set("fake gpio: wait_event: %s (errno %d)", std::strerror(inject_errno_), inject_errno_);
    return status_from_errno(inject_errno_);
  }
  const std::int64_t t_trigger =
      config_.trigger_enabled
          ? config_.first_trigger_ns + next_trigger_k_ * config_.trigger_period_ns
          : INT64_MAX;
  const std::int64_t t_pps = config_.pps_enabled ? pps_time(next_pps_second_) : INT64_MAX;
  const bool pps_first = t_pps <= t_trigger;
  const std::int64_t t = pps_first ? t_pps : t_trigger;
  const std::int64_t now = clock_.monotonic_ns();
  if (t == INT64_MAX || t > now + timeout.count()) {
    if (timeout.count() > 0) clock_.advance_to(now + timeout.count());
    return Status::kTimeout;
  }
  clock_.advance_to(t);
  event.rising = true;
  event.timestamp_ns = t;
  if (pps_first) {
    event.source = SyncSource::kPps;
    ++next_pps_second_;
    skip_outages();
    ++pps_delivered_;
  } else {
    event.source = SyncSource::kFrameTrigger;
    ++next_trigger_k_;
    ++triggers_delivered_;
  }
  return Status::kOk;
}

Status FakeSyncLines::set_healthy(bool healthy) {
  if (healthy_history_.empty() || healthy != healthy_) {
    if (healthy_history_.size() < healthy_history_.capacity()) healthy_history_.push_back(healthy);
  }
  healthy_ = healthy;
  return Status::kOk;
}

}  // namespace brdf::fw
