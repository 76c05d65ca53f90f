#include "firmware/drivers/nav_transports.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <numbers>

namespace brdf::fw {
namespace {

// Returns the next parsed record from the assembler, skipping blank/comment lines.
// kOk, kCorrupt (error set) or kWouldBlock (no complete line).
Status next_record(LineAssembler& lines, NavRecord& out, ErrorText& error, const char* where,
                   std::uint64_t& line_number) {
  std::string_view line;
  bool overlong = false;
  while (lines.next_line(line, overlong)) {
    ++line_number;
    if (overlong) {
      error.set("%s: line %llu: nav record longer than %zu bytes, skipped", where,
                static_cast<unsigned long long>(line_number), LineAssembler::kMaxLine);
      return Status::kCorrupt;
    }
    ErrorText why;
    const Status s = parse_nav_record(line, out, why);
    if (s == Status::kWouldBlock) continue;
    if (s != Status::kOk)
      error.set("%s: line %llu: %s", where, static_cast<unsigned long long>(line_number),
                why.c_str());
    return s;
  }
  return Status::kWouldBlock;
}

int poll_in(int fd, std::chrono::milliseconds timeout) {
  pollfd p{fd, POLLIN, 0};
  int r = 0;
  do { r = ::poll(&p, 1, static_cast<int>(timeout.count())); } while (r < 0 && errno == EINTR);
  if (r > 0 && !(p.revents & POLLIN)) return 0;  // POLLHUP on a pipe without a writer
  return r;
}

}  // namespace

StreamNavSource::~StreamNavSource() {
  if (owns_fd_ && fd_ >= 0) ::close(fd_);
}

Status StreamNavSource::open() {
  if (path_ == "-") {
    fd_ = STDIN_FILENO;
    owns_fd_ = false;
    ::fcntl(fd_, F_SETFL, ::fcntl(fd_, F_GETFL) | O_NONBLOCK);
  } else {
    fd_ = ::open(path_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC);
    if (fd_ < 0) {
      const int err = errno;
      error_.set("%s: open: %s (errno %d)", path_.c_str(), std::strerror(err), err);
      return status_from_errno(err);
    }
    owns_fd_ = true;
  }
  struct stat st {};
  is_fifo_ = ::fstat(fd_, &st) == 0 &&
             (S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode) || S_ISSOCK(st.st_mode));
  return Status::kOk;
}

Status StreamNavSource::read(std::chrono::milliseconds timeout, NavRecord& out) {
  if (fd_ < 0) return Status::kStopped;
  for (;;) {
    const Status s = next_record(lines_, out, error_, path_.c_str(), line_number_);
    if (s != Status::kWouldBlock) return s;
    if (eof_) return Status::kEndOfStream;
    const ssize_t n = ::read(fd_, lines_.space(), lines_.space_left());
    if (n > 0) {
      lines_.commit(static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) {
      if (!is_fifo_) {
        eof_ = true;
        lines_.terminate_partial();  // a last record without '\n'
        continue;
      }
      return Status::kTimeout;  // a pipe without a writer: nothing now
    }
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EAGAIN) {
      if (timeout.count() <= 0 || poll_in(fd_, timeout) <= 0) return Status::kTimeout;
      timeout = std::chrono::milliseconds{0};
      continue;
    }
    error_.set("%s: read: %s (errno %d)", path_.c_str(), std::strerror(err), err);
    return status_from_errno(err);
  }
}

UdpNavSource::~UdpNavSource() {
  if (fd_ >= 0) ::close(fd_);
}

Status UdpNavSource::open() {
  fd_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_NONBLOCK | SOCK_CLOEXEC, 0);
  if (fd_ < 0) {
    const int err = errno;
    error_.set("udp nav: socket: %s (errno %d)", std::strerror(err), err);
    return status_from_errno(err);
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(port_);
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  if (::bind(fd_, reinterpret_cast<const sockaddr*>(&addr), sizeof addr) < 0) {
    const int err = errno;
    error_.set("udp nav: bind 127.0.0.1:%u: %s (errno %d)", port_, std::strerror(err), err);
    ::close(fd_);
    fd_ = -1;
    return status_from_errno(err);
  }
  socklen_t len = sizeof addr;
  ::getsockname(fd_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  return Status::kOk;
}

Status UdpNavSource::read(std::chrono::milliseconds timeout, NavRecord& out) {
  if (fd_ < 0) return Status::kStopped;
  char where[40];
  std::snprintf(where, sizeof where, "udp 127.0.0.1:%u", port_);
  for (;;) {
    const Status s = next_record(lines_, out, error_, where, datagrams_);
    if (s != Status::kWouldBlock) return s;
    if (lines_.space_left() < 1500) lines_.terminate_partial();
    const ssize_t n = ::recv(fd_, lines_.space(), lines_.space_left() - 1, 0);
    if (n >= 0) {
      lines_.commit(static_cast<std::size_t>(n));
      lines_.terminate_partial();  // a datagram holds whole records
      continue;
    }
    const int err = errno;
    if (err == EINTR) continue;
    if (err == EAGAIN) {
      if (timeout.count() <= 0 || poll_in(fd_, timeout) <= 0) return Status::kTimeout;
      timeout = std::chrono::milliseconds{0};
      continue;
    }
    error_.set("%s: recv: %s (errno %d)", where, std::strerror(err), err);
    return status_from_errno(err);
  }
}

FakeNavSource::FakeNavSource(FakeClock& clock, FakeNavConfig config)
    : clock_(clock), config_(std::move(config)) {}

NavRecord FakeNavSource::truth(double t_utc_s) const {
  constexpr double kEarthRadius_m = 6371008.8;  // mean radius: a flat-earth track is enough
  constexpr double kDegPerRad = 180.0 / std::numbers::pi;
  const double dt = t_utc_s - config_.start_utc_s;
  const double heading_rad = config_.heading_deg / kDegPerRad;
  const double north_m = config_.speed_m_s * dt * std::cos(heading_rad);
  const double east_m = config_.speed_m_s * dt * std::sin(heading_rad);
  NavRecord r;
  r.t_utc_s = t_utc_s;
  r.lat_deg = config_.lat_deg + north_m / kEarthRadius_m * kDegPerRad;
  r.lon_deg = config_.lon_deg +
              east_m / (kEarthRadius_m * std::cos(config_.lat_deg / kDegPerRad)) * kDegPerRad;
  r.height_m = config_.height_m;
  r.roll_deg =
      config_.roll_amplitude_deg * std::sin(2.0 * std::numbers::pi * dt / config_.roll_period_s);
  r.pitch_deg = config_.pitch_deg;
  r.yaw_deg = std::remainder(config_.heading_deg + config_.crab_deg, 360.0);
  return r;
}

Status FakeNavSource::read(std::chrono::milliseconds timeout, NavRecord& out) {
  const std::int64_t deadline_ns =
      clock_.monotonic_ns() + static_cast<std::int64_t>(timeout.count()) * 1'000'000;
  for (;;) {
    const double t =
        config_.start_utc_s - config_.history_s + static_cast<double>(next_) / config_.rate_hz;
    // Arrival in integer UTC nanoseconds (seconds as doubles resolve only ~0.2 us here).
    const std::int64_t arrival_utc_ns =
        std::llround((config_.start_utc_s - config_.history_s) * 1e9) +
        std::llround(static_cast<double>(next_) * 1e9 / config_.rate_hz + config_.latency_s * 1e9);
    if (arrival_utc_ns > clock_.true_utc_ns_at(clock_.monotonic_ns())) {
      // Not arrived yet: wait for it (the clock moves there) within the timeout.
      if (timeout.count() <= 0) return Status::kTimeout;
      std::int64_t arrival_ns = clock_.monotonic_at_true_utc_ns(arrival_utc_ns);
      arrival_ns = std::max(arrival_ns, clock_.monotonic_ns() + 1);  // always moves
      if (arrival_ns > deadline_ns) {
        clock_.sleep_until(deadline_ns);
        return Status::kTimeout;
      }
      clock_.sleep_until(arrival_ns);
      continue;
    }
    const std::uint64_t index = next_++;
    bool in_outage = false;
    for (const auto& o : config_.outages) in_outage |= t >= o.from_utc_s && t < o.to_utc_s;
    if (in_outage) continue;
    while (next_corrupt_ < config_.corrupt_records.size() &&
           config_.corrupt_records[next_corrupt_] < index)
      ++next_corrupt_;
    if (next_corrupt_ < config_.corrupt_records.size() &&
        config_.corrupt_records[next_corrupt_] == index) {
      ErrorText why;
      parse_nav_record("1718964000.0,34.5,-117.2,15#0.0,0,0,90", out, why);
      error_.set("fake nav: record %llu: %s", static_cast<unsigned long long>(index), why.c_str());
      return Status::kCorrupt;
    }
    out = truth(t);
    return Status::kOk;
  }
}

}  // namespace brdf::fw
