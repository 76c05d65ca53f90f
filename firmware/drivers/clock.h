#pragma once
// Time sources. The firmware works in two timebases:
//  * monotonic_ns(): CLOCK_MONOTONIC, the timebase of V4L2 buffer timestamps
//    (V4L2_BUF_FLAG_TIMESTAMP_MONOTONIC) and of libgpiod line events on kernels >= 5.7;
//  * realtime_ns(): CLOCK_REALTIME, nanoseconds since 1970-01-01T00:00:00 UTC without leap
//    seconds (POSIX time). It only labels PPS edges with their UTC second; between edges UTC is
//    carried by the monotonic clock (pipeline/time_keeper.h).
// Every wait in the firmware is bounded and measured on monotonic_ns().
#include <atomic>
#include <cstdint>

namespace brdf::fw {

inline constexpr std::int64_t kNsPerSecond = 1'000'000'000;
inline constexpr std::int64_t kNsPerMillisecond = 1'000'000;

class Clock {
 public:
  virtual ~Clock() = default;
  virtual std::int64_t monotonic_ns() const = 0;
  virtual std::int64_t realtime_ns() const = 0;
  // Blocks the caller until monotonic_ns() >= deadline (a fake clock jumps there instead).
  virtual void sleep_until(std::int64_t monotonic_deadline_ns) = 0;
};

// The Linux clocks (clock_gettime, clock_nanosleep with TIMER_ABSTIME).
class SystemClock final : public Clock {
 public:
  std::int64_t monotonic_ns() const override;
  std::int64_t realtime_ns() const override;
  void sleep_until(std::int64_t monotonic_deadline_ns) override;
};

// A clock that moves only when told to. Fakes of devices advance it to the instant of the
// event they deliver, so a whole flight line runs in milliseconds and deterministically.
// realtime = monotonic + offset, with an optional rate error of the monotonic clock against
// true time (drift_ppm > 0: the local oscillator runs fast), which the PPS tracking measures.
class FakeClock final : public Clock {
 public:
  explicit FakeClock(std::int64_t start_monotonic_ns = 1000 * kNsPerSecond,
                     std::int64_t realtime_at_start_ns = 0)
      : mono_(start_monotonic_ns),
        start_mono_(start_monotonic_ns),
        realtime_at_start_(realtime_at_start_ns) {}

  // With real-time pacing the clock also follows real time (never slower): a program that falls
  // behind sees the sensor's time go on, as on the board.
  std::int64_t monotonic_ns() const override {
    if (paced_) catch_up();
    return mono_.load(std::memory_order_acquire);
  }
  // The system clock is assumed disciplined (NTP/GPS): it reads true UTC.
  std::int64_t realtime_ns() const override { return true_utc_ns_at(monotonic_ns()); }
  // Jumps to the deadline; with real-time pacing, first waits until as much real time has
  // passed since the pacing began (the benchmark's sensor then delivers at its true rate).
  void sleep_until(std::int64_t deadline_ns) override;
  void set_realtime_pacing(bool on);

  // Moves time forward (never backward: a smaller value is ignored).
  void advance_to(std::int64_t monotonic_ns) {
    std::int64_t now = mono_.load(std::memory_order_relaxed);
    while (monotonic_ns > now &&
           !mono_.compare_exchange_weak(now, monotonic_ns, std::memory_order_acq_rel)) {}
  }
  void advance_by(std::int64_t delta_ns) { mono_.fetch_add(delta_ns, std::memory_order_acq_rel); }

  void set_drift_ppm(double drift_ppm) { drift_ppm_ = drift_ppm; }
  double drift_ppm() const { return drift_ppm_; }
  std::int64_t start_monotonic_ns() const { return start_mono_; }
  std::int64_t realtime_at_start_ns() const { return realtime_at_start_; }

  // True UTC at a monotonic instant, and its inverse (used by fakes to place PPS edges).
  std::int64_t true_utc_ns_at(std::int64_t monotonic_ns) const {
    const double elapsed = static_cast<double>(monotonic_ns - start_mono_);
    return realtime_at_start_ + static_cast<std::int64_t>(elapsed / (1.0 + 1e-6 * drift_ppm_));
  }
  std::int64_t monotonic_at_true_utc_ns(std::int64_t utc_ns) const {
    const double elapsed = static_cast<double>(utc_ns - realtime_at_start_);
    return start_mono_ + static_cast<std::int64_t>(elapsed * (1.0 + 1e-6 * drift_ppm_));
  }

 private:
  void catch_up() const;
  mutable std::atomic<std::int64_t> mono_;
  std::int64_t start_mono_;
  std::int64_t realtime_at_start_;
  double drift_ppm_ = 0.0;
  bool paced_ = false;
  std::int64_t pace_origin_fake_ns_ = 0, pace_origin_real_ns_ = 0;
};

}  // namespace brdf::fw
