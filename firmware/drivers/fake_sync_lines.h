#pragma once
// A scriptable stand-in for the GPIO lines. Edges are generated on the Clock's timeline:
//  * frame trigger: first_trigger_ns + k * trigger_period_ns (k = 0, 1, ...), each edge
//    delivered once its time has come;
//  * PPS: one edge per true UTC second n, at FakeClock::monotonic_at_true_utc_ns(n s) +
//    pps_offset_ns, so an oscillator drift set on the FakeClock shows as a PPS interval that is
//    not 1e9 ns; seconds inside an outage [from, to) produce no edge.
// wait_event() with a timeout advances the clock to the edge when it falls within it (a
// FakeClock jumps), else reports kTimeout. inject() makes the next calls fail with an errno.
#include <cstdint>
#include <vector>

#include "firmware/drivers/clock.h"
#include "firmware/drivers/error_text.h"
#include "firmware/drivers/sync_lines.h"

namespace brdf::fw {

struct PpsOutage {
  std::int64_t from_utc_s = 0;  // first missing second
  std::int64_t to_utc_s = 0;    // first second present again
};

struct FakeSyncConfig {
  bool trigger_enabled = true;
  std::int64_t first_trigger_ns = 0;
  std::int64_t trigger_period_ns = 10'000'000;
  bool pps_enabled = true;
  std::int64_t pps_offset_ns = 0;
  // A receiver's PPS jitter: the edge of UTC second n comes pps_jitter_ns late for
  // even n and as much early for odd n (the worst case for a rate from two edges).
  std::int64_t pps_jitter_ns = 0;
  // Edges from this many seconds before the clock's start are pending at the first look, as
  // in the kernel's event queue of lines requested before streaming began.
  std::int64_t pps_history_s = 0;
  std::vector<PpsOutage> pps_outages;
  // Trigger edges k that never come (a missed edge on the line), in increasing order.
  std::vector<std::int64_t> missing_triggers;
};

class FakeSyncLines final : public SyncLines {
 public:
  FakeSyncLines(FakeClock& clock, FakeSyncConfig config);

  Status wait_event(std::chrono::nanoseconds timeout, SyncEvent& event) override;
  Status set_healthy(bool healthy) override;
  const char* last_error() const override { return error_.c_str(); }

  void inject(int err, int times = 1) {
    inject_errno_ = err;
    inject_times_ = times;
  }
  bool healthy() const { return healthy_; }
  // Every value written to the output line, in order (capacity reserved up front).
  const std::vector<bool>& healthy_history() const { return healthy_history_; }
  std::uint64_t pps_delivered() const { return pps_delivered_; }
  std::uint64_t triggers_delivered() const { return triggers_delivered_; }

 private:
  std::int64_t pps_time(std::int64_t utc_second) const;
  bool in_outage(std::int64_t utc_second) const;
  void skip_outages();

  FakeClock& clock_;
  FakeSyncConfig config_;
  ErrorText error_;
  std::int64_t next_trigger_k_ = 0;
  std::int64_t next_pps_second_ = 0;
  int inject_errno_ = 0;
  int inject_times_ = 0;
  bool healthy_ = false;
  std::vector<bool> healthy_history_;
  std::uint64_t pps_delivered_ = 0;
  std::uint64_t triggers_delivered_ = 0;
};

}  // namespace brdf::fw
