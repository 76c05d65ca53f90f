// GPIO sync lines and line time: FakeSyncLines (scripted edges, drift, outages, errno) feeding
// TimeKeeper, and the libgpiod driver's failure path on this host (no GPIO chip by that name).
// References: the PPS definition (one edge per UTC second); tolerances in ns.
#include <gtest/gtest.h>

#include <cerrno>
#include <string>

#include "firmware/drivers/fake_sync_lines.h"
#include "firmware/drivers/gpiod_sync_lines.h"
#include "firmware/pipeline/time_keeper.h"

namespace brdf::fw {
namespace {

constexpr std::int64_t kStartUtcNs = 1718998200LL * kNsPerSecond;  // a whole second

void drain(FakeSyncLines& lines, TimeKeeper& tk) {
  SyncEvent e;
  while (lines.wait_event(std::chrono::nanoseconds{0}, e) == Status::kOk) tk.on_event(e);
}

TEST(FakeSyncLines, DeliversPpsAndTriggerEdgesInTimeOrder) {
  FakeClock clock(1000 * kNsPerSecond, kStartUtcNs);
  FakeSyncConfig cfg;
  cfg.first_trigger_ns = clock.monotonic_ns() + 9'000'000;
  cfg.trigger_period_ns = 10'000'000;
  FakeSyncLines lines(clock, cfg);
  SyncEvent e;
  // The PPS of the start second is due now.
  ASSERT_EQ(lines.wait_event(std::chrono::nanoseconds{0}, e), Status::kOk);
  EXPECT_EQ(e.source, SyncSource::kPps);
  EXPECT_EQ(e.timestamp_ns, 1000 * kNsPerSecond);
  EXPECT_EQ(lines.wait_event(std::chrono::nanoseconds{0}, e), Status::kTimeout);
  // Waiting moves the fake clock to the next edge.
  ASSERT_EQ(lines.wait_event(std::chrono::milliseconds(100), e), Status::kOk);
  EXPECT_EQ(e.source, SyncSource::kFrameTrigger);
  EXPECT_EQ(e.timestamp_ns, 1000 * kNsPerSecond + 9'000'000);
  EXPECT_EQ(clock.monotonic_ns(), e.timestamp_ns);
  lines.inject(EIO);
  EXPECT_EQ(lines.wait_event(std::chrono::nanoseconds{0}, e), Status::kIoError);
  EXPECT_NE(std::string(lines.last_error()).find("errno 5"), std::string::npos);
  EXPECT_EQ(lines.set_healthy(true), Status::kOk);
  EXPECT_EQ(lines.set_healthy(true), Status::kOk);
  EXPECT_EQ(lines.set_healthy(false), Status::kOk);
  EXPECT_EQ(lines.healthy_history(), (std::vector<bool>{true, false}));
}

TEST(TimeKeeper, LockedTimeFollowsThePpsAtTheMeasuredRate) {
  FakeClock clock(1000 * kNsPerSecond, kStartUtcNs);
  clock.set_drift_ppm(-35.0);  // a slow oscillator
  FakeSyncConfig cfg;
  cfg.trigger_enabled = false;
  cfg.pps_history_s = 2;
  FakeSyncLines lines(clock, cfg);
  TimeKeeper tk(clock);
  drain(lines, tk);
  EXPECT_EQ(tk.pps_edges(), 3u);
  // Half a second later: UTC is the last edge's second plus 0.5 s, exactly (integer-ns fake).
  clock.advance_by(500'000'000);
  const TimeStamp s = tk.stamp(clock.monotonic_ns());
  EXPECT_EQ(s.quality, TimeQuality::kPpsLocked);
  EXPECT_NEAR(s.t_utc_s, static_cast<double>(clock.true_utc_ns_at(clock.monotonic_ns())) / 1e9,
              2e-9);
  EXPECT_NEAR(s.drift_ppm, -35.0, 0.002);
  EXPECT_EQ(s.since_pps_s, 0.5f);  // local-clock seconds since the edge
}

// A receiver whose PPS jitters by +-1 us (alternate seconds, the worst case for two edges) on a
// board whose oscillator runs 20 ppm fast. From the last two edges the rate is off by 2 ppm
// and UTC half a second after the edge by 2 us; the least-squares fit over 8 edges puts the
// rate within 0.1 ppm (closed form for this pattern: 4 J / 42 per second) and the time within
// 0.6 us (J / 3 at the fitted last edge, 0.5 s x the rate error, and the 0.24 us step of a
// double at 1.7e9 s).
TEST(TimeKeeper, TheClockRateIsFittedOverSeveralEdgesNotTwo) {
  FakeClock clock(1000 * kNsPerSecond, kStartUtcNs);
  clock.set_drift_ppm(20.0);
  FakeSyncConfig cfg;
  cfg.trigger_enabled = false;
  cfg.pps_jitter_ns = 1000;
  FakeSyncLines lines(clock, cfg);
  TimeKeeper tk(clock);
  drain(lines, tk);
  for (int k = 0; k < 12; ++k) {
    clock.advance_to(clock.monotonic_at_true_utc_ns(kStartUtcNs + (k + 1) * kNsPerSecond) + 2000);
    drain(lines, tk);
  }
  EXPECT_EQ(tk.pps_edges(), 13u);
  clock.advance_by(500'000'000);
  const TimeStamp s = tk.stamp(clock.monotonic_ns());
  EXPECT_EQ(s.quality, TimeQuality::kPpsLocked);
  EXPECT_NEAR(s.drift_ppm, 20.0, 0.1);
  EXPECT_NEAR(s.t_utc_s, static_cast<double>(clock.true_utc_ns_at(clock.monotonic_ns())) / 1e9,
              0.6e-6);
}

TEST(TimeKeeper, HoldoverThenFreeRunWhenThePpsStops) {
  FakeClock clock(1000 * kNsPerSecond, kStartUtcNs);
  clock.set_drift_ppm(50.0);
  FakeSyncConfig cfg;
  cfg.trigger_enabled = false;
  cfg.pps_history_s = 2;
  cfg.pps_outages = {{1718998201, 1718998300}};
  FakeSyncLines lines(clock, cfg);
  TimeKeeperConfig tc;
  tc.holdover_limit_ns = 10 * kNsPerSecond;
  TimeKeeper tk(clock, tc);
  drain(lines, tk);
  clock.advance_by(1'400'000'000);
  drain(lines, tk);
  EXPECT_EQ(tk.stamp(clock.monotonic_ns()).quality, TimeQuality::kPpsLocked);
  clock.advance_by(200'000'000);  // 1.6 s after the last edge
  drain(lines, tk);
  TimeStamp s = tk.stamp(clock.monotonic_ns());
  EXPECT_EQ(s.quality, TimeQuality::kHoldover);
  // Holdover keeps the measured rate: 50 ppm would otherwise be 80 us after 1.6 s.
  EXPECT_NEAR(s.t_utc_s, static_cast<double>(clock.true_utc_ns_at(clock.monotonic_ns())) / 1e9,
              2e-9);
  clock.advance_by(9 * kNsPerSecond);  // 10.6 s: past the holdover limit
  drain(lines, tk);
  s = tk.stamp(clock.monotonic_ns());
  EXPECT_EQ(s.quality, TimeQuality::kFreeRun);
  EXPECT_NEAR(s.t_utc_s, static_cast<double>(clock.realtime_ns()) / 1e9, 1e-9);
}

TEST(TimeKeeper, CountsMissedSecondsAndIgnoresGlitches) {
  FakeClock clock(1000 * kNsPerSecond, kStartUtcNs);
  TimeKeeper tk(clock);
  const std::int64_t t0 = clock.monotonic_ns();
  tk.on_event({SyncSource::kPps, true, t0});
  clock.advance_by(300'000'000);
  tk.on_event({SyncSource::kPps, true, t0 + 300'000'000});  // a second edge in the same second
  EXPECT_EQ(tk.pps_glitches(), 1u);
  clock.advance_to(t0 + 4 * kNsPerSecond);
  tk.on_event({SyncSource::kPps, true, t0 + 4 * kNsPerSecond});  // three seconds missed
  EXPECT_EQ(tk.pps_edges(), 2u);
  EXPECT_EQ(tk.pps_missed_seconds(), 3u);
  EXPECT_EQ(tk.stamp(t0 + 4 * kNsPerSecond).quality, TimeQuality::kPpsLocked);
  // An edge 700 ppm off the nominal second restarts the rate measurement (holdover meanwhile).
  clock.advance_to(t0 + 5 * kNsPerSecond + 700'000);
  tk.on_event({SyncSource::kPps, true, t0 + 5 * kNsPerSecond + 700'000});
  EXPECT_EQ(tk.pps_rate_rejects(), 1u);
  EXPECT_EQ(tk.stamp(clock.monotonic_ns()).quality, TimeQuality::kHoldover);
}

TEST(TimeKeeper, AFrameIsPairedWithTheEdgeWhereItsStampPutsItNeverANeighbour) {
  FakeClock clock;
  TimeKeeperConfig tc;
  tc.trigger_window_ns = 2'500'000;  // a quarter of the 10 ms period
  TimeKeeper tk(clock, tc);
  const std::int64_t t0 = clock.monotonic_ns();
  for (int k = 0; k < 40; ++k)
    if (k != 31) tk.on_event({SyncSource::kFrameTrigger, true, t0 + k * 10'000'000});
  // Frame 30's edge is expected 5 ms before its end-of-frame stamp.
  const TriggerMatch m = tk.match_trigger(t0 + 305'000'000 - 5'000'000);
  EXPECT_TRUE(m.matched);
  EXPECT_EQ(m.edge_ns, t0 + 300'000'000);
  // Frame 31's edge never came: the old rule (the latest edge within two periods) paired it
  // with frame 30's, 10 ms off; now it is unmatched.
  EXPECT_FALSE(tk.match_trigger(t0 + 310'000'000).matched);
  EXPECT_FALSE(tk.match_trigger(t0 + 900'000'000).matched);  // no edge at all there
  EXPECT_EQ(tk.trigger_edges(), 39u);
}

TEST(GpiodSyncLines, AMissingChipIsNoDeviceWithTheChipNamed) {
  SystemClock clock;
  GpioConfig cfg;
  cfg.chip = "brdf-no-such-gpiochip";
  GpiodSyncLines lines(clock, cfg);
  SyncEvent e;
  EXPECT_EQ(lines.wait_event(std::chrono::nanoseconds{0}, e), Status::kStopped);
  EXPECT_EQ(lines.set_healthy(true), Status::kStopped);
  const Status s = lines.open();
  EXPECT_EQ(s, Status::kNoDevice) << status_name(s) << ": " << lines.last_error();
  EXPECT_NE(std::string(lines.last_error()).find("brdf-no-such-gpiochip"), std::string::npos);
  EXPECT_EQ(lines.wait_event(std::chrono::nanoseconds{0}, e), Status::kStopped);
}

TEST(Status, ErrnoIsMappedOnce) {
  EXPECT_EQ(status_from_errno(0), Status::kOk);
  EXPECT_EQ(status_from_errno(EIO), Status::kIoError);
  EXPECT_EQ(status_from_errno(EAGAIN), Status::kWouldBlock);
  EXPECT_EQ(status_from_errno(EINTR), Status::kInterrupted);
  EXPECT_EQ(status_from_errno(ENODEV), Status::kNoDevice);
  EXPECT_EQ(status_from_errno(ENOENT), Status::kNoDevice);
  EXPECT_EQ(status_from_errno(EBUSY), Status::kBusy);
  EXPECT_EQ(status_from_errno(EINVAL), Status::kInvalid);
  EXPECT_EQ(status_from_errno(ENOMEM), Status::kNoMemory);
  EXPECT_EQ(status_from_errno(EACCES), Status::kPermission);
  EXPECT_EQ(status_from_errno(ENOTTY), Status::kUnsupported);
  EXPECT_EQ(status_from_errno(EPIPE), Status::kEndOfStream);
  EXPECT_EQ(status_from_errno(ETIMEDOUT), Status::kTimeout);
  EXPECT_EQ(status_from_errno(EXDEV), Status::kOther);
  EXPECT_STREQ(status_name(Status::kIoError), "io_error");
}

}  // namespace
}  // namespace brdf::fw
