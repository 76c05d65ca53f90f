#pragma once
// NavSource transports for the record format of nav_source.h.
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/drivers/clock.h"
#include "firmware/drivers/nav_source.h"

namespace brdf::fw {

// A regular file, a named pipe, or "-" for standard input, read without blocking.
// End of a regular file is kEndOfStream; a pipe without a writer just has no data (kTimeout),
// so the navigation process may restart without stopping the sensor.
class StreamNavSource final : public NavSource {
 public:
  explicit StreamNavSource(std::string path) : path_(std::move(path)) {}
  ~StreamNavSource() override;
  StreamNavSource(const StreamNavSource&) = delete;
  StreamNavSource& operator=(const StreamNavSource&) = delete;

  Status open();
  Status read(std::chrono::milliseconds timeout, NavRecord& out) override;
  const char* last_error() const override { return error_.c_str(); }

 private:
  std::string path_;
  int fd_ = -1;
  bool owns_fd_ = false;
  bool is_fifo_ = false;
  bool eof_ = false;
  std::uint64_t line_number_ = 0;
  LineAssembler lines_;
  ErrorText error_;
};

// UDP datagrams on 127.0.0.1:port (loopback only: the navigation process runs on the board).
// port 0 binds an ephemeral port (bound_port() tells which).
class UdpNavSource final : public NavSource {
 public:
  explicit UdpNavSource(std::uint16_t port) : port_(port) {}
  ~UdpNavSource() override;
  UdpNavSource(const UdpNavSource&) = delete;
  UdpNavSource& operator=(const UdpNavSource&) = delete;

  Status open();
  std::uint16_t bound_port() const { return port_; }
  Status read(std::chrono::milliseconds timeout, NavRecord& out) override;
  const char* last_error() const override { return error_.c_str(); }

 private:
  std::uint16_t port_;
  int fd_ = -1;
  std::uint64_t datagrams_ = 0;
  LineAssembler lines_;
  ErrorText error_;
};

// A simulated navigation unit: a straight, level flight line with a gentle roll oscillation,
// records at rate_hz of true UTC from start_utc_s - history_s, each available latency_s after
// its time on the FakeClock (an INS delivers 10-50 ms late). read() with a timeout waits as a
// real source blocks: it moves the clock to the next record's arrival, or to the timeout. The default line (34.5 N, 117.25 W, 2024-06-21T19:30Z, heading
// 70 deg) has the sun near 12 deg zenith to the south-south-east, so the specular direction
// falls in the right half of a 40 deg swath.
// Records inside an outage are not produced; records listed in corrupt_records come out as
// malformed text (kCorrupt), as a garbled serial line would.
struct FakeNavConfig {
  double start_utc_s = 1718998200.0;  // 2024-06-21T19:30:00Z, near local noon
  double lat_deg = 34.5;
  double lon_deg = -117.25;
  double height_m = 1500.0;
  double heading_deg = 70.0;  // flight direction, clockwise from north
  double speed_m_s = 60.0;
  double roll_amplitude_deg = 1.0;
  double roll_period_s = 7.0;
  double pitch_deg = 0.5;
  double crab_deg = 1.5;  // yaw = heading + crab
  double rate_hz = 50.0;
  double history_s = 0.0;  // records start this long before start_utc_s (already received)
  double latency_s = 0.0;  // a record arrives this long after its time (late-record mode)
  struct Outage {
    double from_utc_s;
    double to_utc_s;
  };
  std::vector<Outage> outages;
  std::vector<std::uint64_t> corrupt_records;  // record indices, increasing
};

class FakeNavSource final : public NavSource {
 public:
  FakeNavSource(FakeClock& clock, FakeNavConfig config);
  Status read(std::chrono::milliseconds timeout, NavRecord& out) override;
  const char* last_error() const override { return error_.c_str(); }
  // The trajectory itself, for tests that compare against it.
  NavRecord truth(double t_utc_s) const;

 private:
  FakeClock& clock_;
  FakeNavConfig config_;
  std::uint64_t next_ = 0;
  std::size_t next_corrupt_ = 0;
  ErrorText error_;
};

}  // namespace brdf::fw
