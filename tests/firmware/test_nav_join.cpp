// Navigation joined in the correction stage (Pipeline::join_nav): a bounded wait for the first
// record after the line time (an INS delivers its records 10-50 ms late), a record ring sized to
// the record rate, extrapolation past a stated limit flagged (bit 13), no interpolation across a
// gap wider than a few record periods, and lines without their trigger edge flagged (bit 14).
// References: the fake INS's own trajectory (FakeNavSource::truth), the record times it was
// configured with, and closed-form bounds on the interpolation error.
#include <gtest/gtest.h>

#include <cmath>
#include <sstream>

#include "firmware/app/simulation.h"
#include "firmware/pipeline/nav_interpolator.h"
#include "firmware/pipeline/pixel_flags.h"
#include "tests/firmware/firmware_fixture.h"

namespace brdf::fw {
namespace {

using namespace brdf::fw::fwtest;

constexpr std::uint32_t kPixels = 16;

// Columns of a "line" row of the lines CSV (envi_sink.cpp, kCsvColumns).
constexpr std::size_t kColTime = 5, kColNavQuality = 10, kColRoll = 14;

struct Joined {
  std::unique_ptr<SimulatedFlight> flight;
  std::vector<std::vector<std::string>> lines;
  std::vector<std::uint32_t> flags;  // line-major, kPixels per line (the uint32 product)
  std::uint64_t written = 0, gaps = 0, extrapolated = 0, degraded = 0, waits = 0, wait_timeouts = 0;
};

Joined fly(const SimulationConfig& c, const PipelineConfig& pc, const TempDir& out,
           const std::string& lut) {
  Joined j;
  j.flight = std::make_unique<SimulatedFlight>(c, lut, out.path(), "paint");
  EXPECT_TRUE(j.flight->ok()) << j.flight->error();
  EXPECT_EQ(j.flight->run(pc).status, Status::kOk);
  const Counters& k = j.flight->pipeline()->counters();
  j.written = k.lines_written.load();
  j.gaps = k.gaps.load();
  j.extrapolated = k.lines_nav_extrapolated.load();
  j.degraded = k.lines_nav_degraded.load();
  j.waits = k.nav_waits.load();
  j.wait_timeouts = k.nav_wait_timeouts.load();
  for (const std::string& row : read_lines(out.file("sim_0000_lines.csv"))) {
    if (row.rfind("line,", 0) != 0) continue;
    std::vector<std::string> f;
    std::stringstream ss(row);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    j.lines.push_back(f);
  }
  j.flags = read_raw<std::uint32_t>(out.file("sim_0000_flags.bil"));
  return j;
}

SimulationConfig ins_flight(std::uint64_t lines, double rate_hz, double latency_s) {
  SimulationConfig c;
  c.lines = lines;
  c.sensor.pixels = kPixels;
  c.nav.rate_hz = rate_hz;
  c.nav.latency_s = latency_s;
  return c;
}

PipelineConfig inline_config(double nav_rate_hz) {
  PipelineConfig p;
  p.threaded = false;
  p.products = (1u << kProductRaw) | (1u << kProductFlags);
  p.nav_rate_hz = nav_rate_hz;
  return p;
}

bool every_pixel_has(const Joined& j, std::size_t line, std::uint32_t bit) {
  for (std::uint32_t x = 0; x < kPixels; ++x)
    if ((j.flags[line * kPixels + x] & bit) == 0) return false;
  return true;
}

bool no_pixel_has(const Joined& j, std::size_t line, std::uint32_t bit) {
  for (std::uint32_t x = 0; x < kPixels; ++x)
    if ((j.flags[line * kPixels + x] & bit) != 0) return false;
  return true;
}

// An INS at 200 Hz whose records arrive 30 ms after their time. The correction waits for the
// record after each line time (at most 5 ms + 50 ms), so every line is interpolated between the
// two records around it, none flagged. The roll oscillation (1 deg, 7 s) bounds the linear
// interpolation error over 5 ms at A w^2 h^2 / 8 = 2.5e-6 deg; the join at capture time (no
// wait) extrapolated every line by 25-35 ms instead.
TEST(NavJoin, LateRecordsAreWaitedForAndEveryLineIsInterpolated) {
  TempDir dir, out;
  const std::string lut = write_table(dir, 4);
  const Joined j = fly(ins_flight(100, 200.0, 0.030), inline_config(200.0), out, lut);
  ASSERT_EQ(j.written, 100u);
  EXPECT_EQ(j.gaps, 0u);
  EXPECT_EQ(j.extrapolated, 0u);
  EXPECT_EQ(j.degraded, 0u);
  EXPECT_EQ(j.wait_timeouts, 0u);
  EXPECT_GT(j.waits, 0u);
  ASSERT_EQ(j.lines.size(), 100u);
  for (std::size_t k = 0; k < j.lines.size(); ++k) {
    EXPECT_EQ(j.lines[k][kColNavQuality], "interpolated") << k;
    const double t = std::stod(j.lines[k][kColTime]);
    EXPECT_NEAR(std::stod(j.lines[k][kColRoll]), j.flight->nav().truth(t).roll_deg, 5e-6) << k;
    EXPECT_TRUE(no_pixel_has(j, k, kFwNavExtrapolated | kFwNavStale)) << k;
  }
}

// Records 60 ms late while the line waits only 5 ms past its time (--nav-latency-ms 0): the
// wait ends without the next record, the pose is extrapolated 50-65 ms past the last record,
// beyond the 10 ms limit and within the 100 ms reach: quality "extrapolated", flag bit 13 on
// every pixel of every line, counted; never stale. The wait is bounded: no frame is lost to it.
TEST(NavJoin, RecordsLaterThanTheWaitAreExtrapolatedAndFlagged) {
  TempDir dir, out;
  const std::string lut = write_table(dir, 4);
  PipelineConfig pc = inline_config(200.0);
  pc.nav_max_latency_s = 0.0;
  const Joined j = fly(ins_flight(50, 200.0, 0.060), pc, out, lut);
  ASSERT_EQ(j.written, 50u);
  EXPECT_EQ(j.gaps, 0u);
  EXPECT_EQ(j.degraded, 0u);
  EXPECT_EQ(j.extrapolated, 50u);
  EXPECT_EQ(j.wait_timeouts, 50u);
  ASSERT_EQ(j.lines.size(), 50u);
  for (std::size_t k = 0; k < j.lines.size(); ++k) {
    EXPECT_EQ(j.lines[k][kColNavQuality], "extrapolated") << k;
    EXPECT_TRUE(every_pixel_has(j, k, kFwNavExtrapolated)) << k;
    EXPECT_TRUE(no_pixel_has(j, k, kFwNavStale)) << k;
  }
}

// An outage of the INS (100 Hz) from start + 0.20 s to start + 0.50 s: the last record before it
// is at start + 0.19 s. With a maximum interpolation gap of 4 record periods (40 ms), no line
// inside is interpolated across the 310 ms hole: within 10 ms of the last record extrapolated
// unflagged, to 100 ms extrapolated and flagged (bit 13), beyond that stale (bit 11). The old
// 1 s gap interpolated across it as if nothing had happened.
TEST(NavJoin, AGapOfMoreThanAFewRecordPeriodsIsNotBridged) {
  TempDir dir, out;
  const std::string lut = write_table(dir, 4);
  SimulationConfig c = ins_flight(80, 100.0, 0.0);
  const double s0 = c.nav.start_utc_s;
  c.nav.outages = {{s0 + 0.195, s0 + 0.495}};
  const Joined j = fly(c, inline_config(100.0), out, lut);
  ASSERT_EQ(j.written, 80u);
  const double last = s0 + 0.19, next = s0 + 0.50, eps = 1e-4;
  std::uint64_t stale = 0, flagged = 0;
  for (std::size_t k = 0; k < j.lines.size(); ++k) {
    const double t = std::stod(j.lines[k][kColTime]);
    const std::string& q = j.lines[k][kColNavQuality];
    if (t < last - eps || t > next + eps) {
      EXPECT_EQ(q, "interpolated") << k;
      EXPECT_TRUE(no_pixel_has(j, k, kFwNavExtrapolated | kFwNavStale)) << k;
    } else if (t > last + eps && t < last + 0.01 - eps) {
      EXPECT_EQ(q, "extrapolated") << k;
      EXPECT_TRUE(no_pixel_has(j, k, kFwNavExtrapolated | kFwNavStale)) << k;
    } else if (t > last + 0.01 + eps && t < last + 0.1 - eps) {
      EXPECT_EQ(q, "extrapolated") << k;
      EXPECT_TRUE(every_pixel_has(j, k, kFwNavExtrapolated)) << k;
      ++flagged;
    } else if (t > last + 0.1 + eps && t < next - eps) {
      EXPECT_EQ(q, "stale") << k;
      EXPECT_TRUE(every_pixel_has(j, k, kFwNavStale)) << k;
      ++stale;
    }
  }
  EXPECT_EQ(flagged, 9u);  // lines at 0.209 .. 0.289 s
  EXPECT_EQ(stale, 21u);   // lines at 0.299 .. 0.499 s
  EXPECT_EQ(j.extrapolated, flagged);
}

// A line without its trigger edge (frame 30) carries flag bit 14 on every pixel; the others not.
TEST(NavJoin, ATriggerUnmatchedLineIsFlagged) {
  TempDir dir, out;
  const std::string lut = write_table(dir, 4);
  SimulationConfig c = ins_flight(60, 100.0, 0.0);
  c.missing_triggers = {30};
  const Joined j = fly(c, inline_config(100.0), out, lut);
  ASSERT_EQ(j.written, 60u);
  for (std::size_t k = 0; k < 60; ++k) {
    if (k == 30)
      EXPECT_TRUE(every_pixel_has(j, k, kFwTriggerUnmatched));
    else
      EXPECT_TRUE(no_pixel_has(j, k, kFwTriggerUnmatched)) << k;
  }
}

// The record ring holds 0.5 s of records at the stated rate, never fewer than 16.
TEST(NavJoin, TheRecordRingIsSizedToTheRecordRate) {
  EXPECT_EQ(nav_ring_capacity(200.0, 0.5), 100u);
  EXPECT_EQ(nav_ring_capacity(100.0, 0.5), 50u);
  EXPECT_EQ(nav_ring_capacity(10.0, 0.5), NavInterpolator::kMinRecords);
  EXPECT_EQ(nav_ring_capacity(0.0, 0.5), NavInterpolator::kMinRecords);
  // 200 Hz for 1 s through a 200 Hz ring: the last 100 are held, older ones are gone.
  NavInterpolator nav(nav_ring_capacity(200.0, 0.5), 0.1, 0.02);
  for (int i = 0; i < 200; ++i) ASSERT_TRUE(nav.push({i * 0.005, double(i), 0, 0, 0, 0, 0}));
  EXPECT_EQ(nav.size(), 100u);
  EXPECT_NEAR(nav.at(0.9925).lat_deg, 198.5, 1e-9);
  EXPECT_EQ(nav.at(0.4).quality, NavQuality::kStale);
  const NavSample s = nav.at(0.995 + 0.03);
  EXPECT_EQ(s.quality, NavQuality::kExtrapolated);
  EXPECT_NEAR(s.beyond_last_s, 0.03, 1e-12);
  EXPECT_NEAR(s.lat_deg, 199.0 + 6.0, 1e-9);  // slope 1 per 5 ms
}

// The fake INS's late-record mode: a record is there latency_s after its time; a read with a
// timeout moves the fake clock to its arrival, or to the timeout when it comes later.
TEST(NavJoin, TheFakeInsDeliversLateAndItsReadWaitsLikeABlockingRead) {
  FakeClock clock(1000 * kNsPerSecond, 1718998200LL * kNsPerSecond);
  FakeNavConfig cfg;
  cfg.rate_hz = 100.0;
  cfg.latency_s = 0.030;
  FakeNavSource nav(clock, cfg);
  NavRecord r;
  EXPECT_EQ(nav.read(std::chrono::milliseconds{0}, r), Status::kTimeout);  // record 0 is 30 ms off
  EXPECT_EQ(nav.read(std::chrono::milliseconds{10}, r), Status::kTimeout);
  EXPECT_EQ(clock.monotonic_ns(), 1000 * kNsPerSecond + 10'000'000);  // waited the timeout
  ASSERT_EQ(nav.read(std::chrono::milliseconds{50}, r), Status::kOk);
  EXPECT_DOUBLE_EQ(r.t_utc_s, 1718998200.0);
  EXPECT_EQ(clock.monotonic_ns(), 1000 * kNsPerSecond + 30'000'000);  // woke at the arrival
}

}  // namespace
}  // namespace brdf::fw
