#include "firmware/drivers/gpiod_sync_lines.h"

#include <poll.h>

#include <cerrno>
#include <cstdlib>
#include <gpiod.hpp>
#include <stdexcept>
#include <system_error>

namespace brdf::fw {

struct GpiodSyncLines::Lines {
  gpiod::chip chip;
  gpiod::line trigger;
  gpiod::line pps;
  gpiod::line healthy;
  int trigger_fd = -1;
  int pps_fd = -1;
  bool prefer_pps = false;  // alternates when both inputs are ready, so neither starves
};

GpiodSyncLines::GpiodSyncLines(Clock& clock, GpioConfig config)
    : clock_(clock), config_(std::move(config)) {}

GpiodSyncLines::~GpiodSyncLines() { close(); }

Status GpiodSyncLines::translate_current_exception(const char* operation) {
  try {
    throw;
  } catch (const std::system_error& e) {
    const int err = e.code().value();
    error_.set("%s: %s: %s (errno %d)", config_.chip.c_str(), operation, e.what(), err);
    return status_from_errno(err);
  } catch (const std::out_of_range& e) {
    error_.set("%s: %s: %s", config_.chip.c_str(), operation, e.what());
    return Status::kInvalid;  // a line offset beyond the chip
  } catch (const std::logic_error& e) {
    error_.set("%s: %s: %s", config_.chip.c_str(), operation, e.what());
    return Status::kInvalid;
  } catch (const std::exception& e) {
    error_.set("%s: %s: %s", config_.chip.c_str(), operation, e.what());
    return Status::kOther;
  }
}

Status GpiodSyncLines::open() {
  close();
  try {
    auto lines = std::make_unique<Lines>();
    lines->chip.open(config_.chip, gpiod::chip::OPEN_LOOKUP);
    const auto edge = [](bool falling) {
      return falling ? gpiod::line_request::EVENT_FALLING_EDGE
                     : gpiod::line_request::EVENT_RISING_EDGE;
    };
    lines->trigger = lines->chip.get_line(config_.trigger_line);
    lines->trigger.request({config_.consumer, edge(config_.trigger_falling_edge), {}});
    lines->pps = lines->chip.get_line(config_.pps_line);
    lines->pps.request({config_.consumer, edge(config_.pps_falling_edge), {}});
    lines->healthy = lines->chip.get_line(config_.healthy_line);
    lines->healthy.request(
        {config_.consumer, gpiod::line_request::DIRECTION_OUTPUT,
         config_.active_low_healthy ? gpiod::line_request::FLAG_ACTIVE_LOW : std::bitset<32>{}},
        0);
    lines->trigger_fd = lines->trigger.event_get_fd();
    lines->pps_fd = lines->pps.event_get_fd();
    lines_ = std::move(lines);
    timebase_ = 0;
    return Status::kOk;
  } catch (...) { return translate_current_exception("open"); }
}

void GpiodSyncLines::close() noexcept {
  if (!lines_) return;
  try {
    lines_->healthy.set_value(0);  // not healthy once we stop driving it
  } catch (...) {}
  // Closing the chip releases every request made through it.
  lines_.reset();
}

Status GpiodSyncLines::wait_event(std::chrono::nanoseconds timeout, SyncEvent& event) {
  if (!lines_) {
    error_.set("%s: wait_event: lines not open", config_.chip.c_str());
    return Status::kStopped;
  }
  const std::int64_t deadline = clock_.monotonic_ns() + timeout.count();
  pollfd fds[2] = {{lines_->trigger_fd, POLLIN | POLLPRI, 0},
                   {lines_->pps_fd, POLLIN | POLLPRI, 0}};
  for (;;) {
    const std::int64_t left = std::max<std::int64_t>(0, deadline - clock_.monotonic_ns());
    timespec ts{static_cast<time_t>(left / kNsPerSecond), static_cast<long>(left % kNsPerSecond)};
    fds[0].revents = fds[1].revents = 0;
    const int r = ::ppoll(fds, 2, &ts, nullptr);
    if (r < 0) {
      const int err = errno;
      if (err == EINTR && clock_.monotonic_ns() < deadline) continue;
      error_.set("%s: ppoll: errno %d", config_.chip.c_str(), err);
      return status_from_errno(err);
    }
    if (r == 0) return Status::kTimeout;
    break;
  }
  for (const pollfd& p : fds) {
    if (p.revents & (POLLERR | POLLHUP | POLLNVAL)) {
      error_.set("%s: event descriptor reports POLLERR/POLLHUP", config_.chip.c_str());
      return Status::kIoError;
    }
  }
  const bool trigger_ready = (fds[0].revents & (POLLIN | POLLPRI)) != 0;
  const bool pps_ready = (fds[1].revents & (POLLIN | POLLPRI)) != 0;
  const bool take_pps = pps_ready && (!trigger_ready || lines_->prefer_pps);
  lines_->prefer_pps = !take_pps;
  try {
    const gpiod::line_event e = take_pps ? lines_->pps.event_read() : lines_->trigger.event_read();
    event.source = take_pps ? SyncSource::kPps : SyncSource::kFrameTrigger;
    event.rising = e.event_type == gpiod::line_event::RISING_EDGE;
    std::int64_t ts = e.timestamp.count();
    const std::int64_t mono = clock_.monotonic_ns();
    const std::int64_t real = clock_.realtime_ns();
    if (timebase_ == 0) timebase_ = std::llabs(ts - mono) <= std::llabs(ts - real) ? 1 : 2;
    if (timebase_ == 2) ts -= real - mono;
    event.timestamp_ns = ts;
    return Status::kOk;
  } catch (...) { return translate_current_exception("event_read"); }
}

Status GpiodSyncLines::set_healthy(bool healthy) {
  if (!lines_) {
    error_.set("%s: set_healthy: lines not open", config_.chip.c_str());
    return Status::kStopped;
  }
  try {
    lines_->healthy.set_value(healthy ? 1 : 0);
    return Status::kOk;
  } catch (...) { return translate_current_exception("set_value"); }
}

}  // namespace brdf::fw
