#include "firmware/drivers/clock.h"

#include <cerrno>
#include <ctime>

namespace brdf::fw {
namespace {

std::int64_t read_clock(clockid_t id) {
  timespec ts{};
  clock_gettime(id, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * kNsPerSecond + ts.tv_nsec;
}

}  // namespace

std::int64_t SystemClock::monotonic_ns() const { return read_clock(CLOCK_MONOTONIC); }
std::int64_t SystemClock::realtime_ns() const { return read_clock(CLOCK_REALTIME); }

void SystemClock::sleep_until(std::int64_t deadline_ns) {
  timespec ts{};
  ts.tv_sec = static_cast<time_t>(deadline_ns / kNsPerSecond);
  ts.tv_nsec = static_cast<long>(deadline_ns % kNsPerSecond);
  // clock_nanosleep returns the error number (not -1/errno); EINTR resumes the same deadline.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {}
}

void FakeClock::set_realtime_pacing(bool on) {
  paced_ = on;
  pace_origin_fake_ns_ = monotonic_ns();
  pace_origin_real_ns_ = read_clock(CLOCK_MONOTONIC);
}

void FakeClock::catch_up() const {
  const std::int64_t real =
      pace_origin_fake_ns_ + (read_clock(CLOCK_MONOTONIC) - pace_origin_real_ns_);
  std::int64_t now = mono_.load(std::memory_order_relaxed);
  while (real > now && !mono_.compare_exchange_weak(now, real, std::memory_order_acq_rel)) {}
}

void FakeClock::sleep_until(std::int64_t deadline_ns) {
  if (paced_) {
    SystemClock real;
    real.sleep_until(pace_origin_real_ns_ + (deadline_ns - pace_origin_fake_ns_));
  }
  advance_to(deadline_ns);
}

}  // namespace brdf::fw
