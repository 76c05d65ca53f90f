// The whole on-board pipeline driven through the fakes (SimulatedFlight: fake V4L2 device,
// fake GPIO, fake nav, the real V4L2 source, pipeline and ENVI sink). Every test states the
// faults it scripts and asserts the counters, markers and products exactly; physical checks
// (recovered temperature) name their tolerance and where it comes from.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <csignal>
#include <cmath>

#include "firmware/app/signals.h"
#include "firmware/app/simulation.h"
#include "firmware/pipeline/pixel_flags.h"
#include "tests/firmware/firmware_fixture.h"

namespace brdf::fw {
namespace {

using ::testing::EndsWith;
using ::testing::HasSubstr;
using ::testing::StartsWith;
using namespace brdf::fw::fwtest;

constexpr std::uint32_t kBands = 8;
constexpr std::uint32_t kPixels = 64;

SimulationConfig small_flight(std::uint64_t lines) {
  SimulationConfig c;
  c.lines = lines;
  c.sensor.pixels = kPixels;
  c.sensor.fov_deg = 40.0;
  return c;
}

PipelineConfig inline_config() {
  PipelineConfig p;
  p.threaded = false;
  return p;
}

struct Outputs {
  std::map<std::string, std::string> header;
  std::vector<float> temperature;
  std::vector<std::uint32_t> flags;
  std::map<std::string, std::string> flags_header;
  std::vector<std::string> csv;
};

Outputs read_outputs(const TempDir& dir, int set = 0) {
  char base[32];
  std::snprintf(base, sizeof base, "sim_%04d_", set);
  Outputs o;
  o.header = read_envi_header(dir.file(std::string(base) + "temperature.hdr"));
  o.temperature = read_raw<float>(dir.file(std::string(base) + "temperature.bil"));
  o.flags = read_raw<std::uint32_t>(dir.file(std::string(base) + "flags.bil"));
  o.flags_header = read_envi_header(dir.file(std::string(base) + "flags.hdr"));
  o.csv = read_lines(dir.file(std::string(base) + "lines.csv"));
  // The per-line lists live in the lines CSV only (the header's rewrite stays O(1)); gathered
  // here, from the CSV's line rows, under the names of the header keys they replace.
  std::string seq, times, quality;
  for (const std::string& row : o.csv) {
    if (row.rfind("line,", 0) != 0) continue;
    std::vector<std::string> c;
    std::stringstream ss(row);
    for (std::string f; std::getline(ss, f, ',');) c.push_back(f);
    const char* sep = seq.empty() ? "" : ",";
    seq += sep + c[1];
    times += sep + c[5];
    quality += std::string(sep) + (c[6] == "pps_locked" ? "0" : c[6] == "holdover" ? "1" : "2");
  }
  o.header["frame sequence"] = seq;
  o.header["line time utc"] = times;
  o.header["time quality"] = quality;
  return o;
}

std::vector<std::string> csv_rows(const Outputs& o, const std::string& kind) {
  std::vector<std::string> rows;
  for (const std::string& r : o.csv)
    if (r.rfind(kind + ",", 0) == 0) rows.push_back(r);
  return rows;
}

std::vector<std::uint64_t> sequences(const Outputs& o) {
  std::vector<std::uint64_t> v;
  for (const double d : header_numbers(o.header.at("frame sequence")))
    v.push_back(static_cast<std::uint64_t>(d));
  return v;
}

std::vector<std::uint64_t> iota_except(std::uint64_t n, std::uint64_t from, std::uint64_t to) {
  std::vector<std::uint64_t> v;
  for (std::uint64_t k = 0; k < n; ++k)
    if (k < from || k > to) v.push_back(k);
  return v;
}

TEST(Pipeline, NormalFlightLineRecoversTheSceneAndWritesEveryLine) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(60), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok()) << flight.error();
  const PipelineResult r = flight.run(inline_config());
  ASSERT_EQ(r.status, Status::kOk) << r.message;
  const Counters& c = flight.pipeline()->counters();
  EXPECT_EQ(c.lines_captured.load(), 60u);
  EXPECT_EQ(c.lines_written.load(), 60u);
  EXPECT_EQ(c.gaps.load(), 0u);
  EXPECT_EQ(c.gap_lines.load(), 0u);
  EXPECT_EQ(c.timeouts.load(), 0u);
  EXPECT_EQ(c.corrupt_buffers.load(), 0u);
  EXPECT_EQ(c.lines_not_pps_locked.load(), 0u);
  EXPECT_EQ(c.lines_nav_degraded.load(), 0u);
  // The two dead elements of the simulated response inside 8 bands x 64 pixels: (7, 17).
  EXPECT_EQ(c.bad_pixel_samples.load(), 60u);

  const Outputs o = read_outputs(out);
  EXPECT_EQ(o.header.at("samples"), "64");
  EXPECT_EQ(o.header.at("lines"), "60");
  EXPECT_EQ(o.header.at("bands"), "8");
  EXPECT_EQ(o.header.at("interleave"), "bil");
  EXPECT_EQ(o.header.at("data type"), "4");
  // The flags product is uint32 (ENVI 13): the flag word has bits above 15.
  EXPECT_EQ(o.flags_header.at("data type"), "13");
  EXPECT_EQ(o.flags.size(), std::size_t{60} * kPixels);
  EXPECT_EQ(o.header.at("gaps"), "");
  EXPECT_EQ(o.header.at("gap lines"), "0");
  const std::vector<double> wl = header_numbers(o.header.at("wavelength"));
  ASSERT_EQ(wl.size(), kBands);
  EXPECT_NEAR(wl[0], 7.6, 1e-6);
  EXPECT_NEAR(wl[7], 12.3, 1e-6);
  EXPECT_EQ(sequences(o), iota_except(60, 1, 0));
  // Line time: the trigger edge of frame k, exactly (1 us: the header's 6 decimals).
  const std::vector<double> t = header_numbers(o.header.at("line time utc"));
  ASSERT_EQ(t.size(), 60u);
  for (std::uint64_t k = 0; k < 60; ++k)
    EXPECT_NEAR(t[k], flight.scene().frame_utc_s(k), 1e-6) << k;
  EXPECT_EQ(csv_rows(o, "line").size(), 60u);
  EXPECT_THAT(csv_rows(o, "line")[0], HasSubstr(",pps_locked,"));

  // Physics: the recovered temperature is the scene's, within the count quantization
  // (1 count = 2.6e-3 K at 12.3 um, 300 K, halved by rounding, magnified 1 / (tau eps) = 1.17)
  // plus float rounding: 0.005 K. The dead element is NaN, never a number.
  ASSERT_EQ(o.temperature.size(), std::size_t{60} * kBands * kPixels);
  double worst = 0;
  for (std::uint64_t k = 0; k < 60; ++k) {
    for (std::uint32_t b = 0; b < kBands; ++b) {
      for (std::uint32_t x = 0; x < kPixels; ++x) {
        const float v = o.temperature[(k * kBands + b) * kPixels + x];
        if (b == 7 && x == 17) {
          EXPECT_TRUE(std::isnan(v));
          continue;
        }
        ASSERT_TRUE(std::isfinite(v)) << k << " " << b << " " << x;
        worst = std::max(
            worst, std::abs(static_cast<double>(v) - flight.scene().surface_temperature(k, x)));
      }
    }
    EXPECT_NE(o.flags[k * kPixels + 17] & kFwBadPixel, 0);
    EXPECT_EQ(o.flags[k * kPixels + 16] & (kFwBadPixel | kFwSaturatedCounts), 0);
  }
  EXPECT_LT(worst, 0.005);
}

TEST(Pipeline, DroppedFramesBecomeAGapMarker) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(60), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  flight.device().script({20, FrameFault::kDrop, 3});
  ASSERT_EQ(flight.run(inline_config()).status, Status::kOk);
  const Counters& c = flight.pipeline()->counters();
  EXPECT_EQ(c.lines_written.load(), 57u);
  EXPECT_EQ(c.gaps.load(), 1u);
  EXPECT_EQ(c.gap_lines.load(), 3u);
  const Outputs o = read_outputs(out);
  EXPECT_EQ(o.header.at("lines"), "57");
  EXPECT_EQ(o.header.at("gaps"), "20-22");
  EXPECT_EQ(o.header.at("gap lines"), "3");
  EXPECT_EQ(sequences(o), iota_except(60, 20, 22));
  // The marker sits in stream order: after line 19, before line 23; reason: driver drop.
  const std::size_t row19 = 1 + 20;  // header row, 20 lines
  ASSERT_GT(o.csv.size(), row19 + 1);
  EXPECT_THAT(o.csv[row19], StartsWith("gap,20,22,3,1,"));
  EXPECT_THAT(o.csv[row19 + 1], StartsWith("line,23,"));
}

TEST(Pipeline, AStallIsATimeoutAndAGap) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(60), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  // 12 frames (120 ms) of silence after frame 19; the dequeue timeout is 100 ms: one timeout.
  flight.device().script({20, FrameFault::kStall, 12});
  ASSERT_EQ(flight.run(inline_config()).status, Status::kOk);
  const Counters& c = flight.pipeline()->counters();
  EXPECT_EQ(c.timeouts.load(), 1u);
  EXPECT_EQ(c.gaps.load(), 1u);
  EXPECT_EQ(c.gap_lines.load(), 12u);
  EXPECT_EQ(c.lines_written.load(), 48u);
  EXPECT_EQ(c.stream_restarts.load(), 0u);
  const Outputs o = read_outputs(out);
  EXPECT_EQ(o.header.at("gaps"), "20-31");
  EXPECT_EQ(o.header.at("gap lines"), "12");
  EXPECT_THAT(o.csv[21], StartsWith("timeout,19,19,1,0,"));
  // reasons = timeout (8) | driver drop (1): nothing else explains the twelve frames.
  EXPECT_THAT(o.csv[22], StartsWith("gap,20,31,12,9,"));
  EXPECT_THAT(o.csv[23], StartsWith("line,32,"));
}

TEST(Pipeline, ALongStallTripsTheWatchdogWhichRestartsTheStream) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(120), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  // 60 frames of silence (frames 20-79, until +810 ms): five 100 ms timeouts after frame 19
  // (+200 ms) end at +700 ms, when the watchdog restarts the stream; the sensor is still
  // silent, one more timeout expires at +800 ms, and frame 80 comes at +810 ms.
  flight.device().script({20, FrameFault::kStall, 60});
  ASSERT_EQ(flight.run(inline_config()).status, Status::kOk);
  const Counters& c = flight.pipeline()->counters();
  EXPECT_EQ(c.timeouts.load(), 6u);
  EXPECT_EQ(c.stream_restarts.load(), 1u);
  EXPECT_EQ(flight.device().stats().streamon, 2u);
  // The source continues the sequence across the restart by elapsed periods
  // (19 + round(610 ms / 10 ms) = 80), so the gap is exactly the silent frames.
  EXPECT_EQ(c.gaps.load(), 1u);
  EXPECT_EQ(c.gap_lines.load(), 60u);
  EXPECT_EQ(c.lines_written.load(), 60u);
  const Outputs o = read_outputs(out);
  EXPECT_EQ(o.header.at("gaps"), "20-79");
  // reasons: driver drop | timeout | restart = 1 | 8 | 16.
  EXPECT_THAT(csv_rows(o, "gap")[0], StartsWith("gap,20,79,60,25,"));
  EXPECT_THAT(csv_rows(o, "stream_restart")[0], StartsWith("stream_restart,19,19,1,"));
}

TEST(Pipeline, EioFromDqbufLosesOneFrameAndSaysSo) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(60), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  flight.device().script({20, FrameFault::kDqbufError, 1, EIO});
  ASSERT_EQ(flight.run(inline_config()).status, Status::kOk);
  const Counters& c = flight.pipeline()->counters();
  EXPECT_EQ(c.dqbuf_errors.load(), 1u);
  EXPECT_EQ(c.gaps.load(), 1u);
  EXPECT_EQ(c.gap_lines.load(), 1u);
  EXPECT_EQ(c.lines_written.load(), 59u);
  const Outputs o = read_outputs(out);
  EXPECT_EQ(o.header.at("gaps"), "20-20");
  EXPECT_THAT(csv_rows(o, "gap")[0], StartsWith("gap,20,20,1,4,"));  // I/O error
  bool logged = false;
  for (const std::string& l : flight.pipeline()->log_lines())
    logged |= l.find("VIDIOC_DQBUF") != std::string::npos && l.find("errno 5") != std::string::npos;
  EXPECT_TRUE(logged);
}

TEST(Pipeline, ThreeEioInARowRestartTheStream) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(60), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  for (std::uint64_t k = 20; k < 23; ++k)
    flight.device().script({k, FrameFault::kDqbufError, 1, EIO});
  ASSERT_EQ(flight.run(inline_config()).status, Status::kOk);
  const Counters& c = flight.pipeline()->counters();
  EXPECT_EQ(c.dqbuf_errors.load(), 3u);
  EXPECT_EQ(c.stream_restarts.load(), 1u);
  EXPECT_EQ(c.gap_lines.load(), 3u);
  EXPECT_EQ(c.lines_written.load(), 57u);
  const Outputs o = read_outputs(out);
  // I/O error (4) | restart (16); the three losses are all explained: no driver-drop bit.
  EXPECT_THAT(csv_rows(o, "gap")[0], StartsWith("gap,20,22,3,20,"));
}

TEST(Pipeline, CorruptBuffersAreCountedAndRecorded) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(60), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  flight.device().script({20, FrameFault::kErrorFlag});
  flight.device().script({25, FrameFault::kShortBuffer});
  flight.device().script({30, FrameFault::kInterruptPoll});  // retried: no loss
  ASSERT_EQ(flight.run(inline_config()).status, Status::kOk);
  const Counters& c = flight.pipeline()->counters();
  EXPECT_EQ(c.corrupt_buffers.load(), 2u);
  EXPECT_EQ(c.gaps.load(), 2u);
  EXPECT_EQ(c.gap_lines.load(), 2u);
  EXPECT_EQ(c.lines_written.load(), 58u);
  const Outputs o = read_outputs(out);
  EXPECT_EQ(o.header.at("gaps"), "20-20,25-25");  // "20-20, 25-25" with spaces collapsed
  EXPECT_THAT(csv_rows(o, "gap")[0], StartsWith("gap,20,20,1,2,"));
  EXPECT_THAT(csv_rows(o, "gap")[1], StartsWith("gap,25,25,1,2,"));
}

TEST(Pipeline, LostFramesAtTheEndOfTheLineAreAGapToo) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(40), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  flight.device().script({37, FrameFault::kDrop, 3});
  ASSERT_EQ(flight.run(inline_config()).status, Status::kOk);
  const Counters& c = flight.pipeline()->counters();
  EXPECT_EQ(c.lines_written.load(), 37u);
  EXPECT_EQ(c.gap_lines.load(), 3u);
  // The sensor fell silent after frame 36 (its last three frames lost, then the end of the
  // line): one dequeue timed out before the end of input was known.
  EXPECT_EQ(c.timeouts.load(), 1u);
  const Outputs o = read_outputs(out);
  EXPECT_EQ(o.header.at("gaps"), "37-39");
  // driver drop (1) | timeout (8) | end of input (32)
  EXPECT_THAT(o.csv.back(), StartsWith("gap,37,39,3,41,"));
}

TEST(Pipeline, PpsLossIsHoldoverWithTheMeasuredDriftThenRelock) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulationConfig cfg = small_flight(600);  // 6 s
  // An INS at 200 Hz: the navigation join of line 398 (3.989 s) waits for the record of
  // 3.990 s, before the relock edge (at 50 Hz it would wait for 4.000 s, past that edge, and
  // frame 399 would be timed from it).
  cfg.nav.rate_hz = 200.0;
  const auto s0 = static_cast<std::int64_t>(cfg.nav.start_utc_s);
  SimulatedFlight flight(cfg, lut, out.path(), "paint", {{s0 + 1, s0 + 4}});
  ASSERT_TRUE(flight.ok());
  flight.clock().set_drift_ppm(20.0);  // the board's oscillator runs 20 ppm fast
  PipelineConfig pc = inline_config();
  pc.products = (1u << kProductTemperature) | (1u << kProductFlags);
  ASSERT_EQ(flight.run(pc).status, Status::kOk);
  const Counters& c = flight.pipeline()->counters();
  // Last edge at s0; holdover once an exposure is more than 1.5 s after it: frame k has its
  // exposure at (k + 1) * 10 ms - 1 ms, so from k = 150. The edge of s0 + 4 s comes at
  // 4 s * (1 + 20e-6) = 4.00008 s on the fast oscillator, after frame 399 (4.000 s), so frame
  // 400 is the first locked again.
  EXPECT_EQ(c.pps_lost.load(), 1u);
  EXPECT_EQ(c.pps_missed_seconds.load(), 3u);
  EXPECT_EQ(c.lines_not_pps_locked.load(), 250u);
  EXPECT_EQ(c.lines_written.load(), 600u);
  const Outputs o = read_outputs(out);
  EXPECT_THAT(csv_rows(o, "pps_lost")[0], StartsWith("pps_lost,150,150,0,"));
  EXPECT_THAT(csv_rows(o, "pps_regained")[0], StartsWith("pps_regained,400,400,3,"));
  const std::vector<double> q = header_numbers(o.header.at("time quality"));
  const std::vector<double> t = header_numbers(o.header.at("line time utc"));
  ASSERT_EQ(q.size(), 600u);
  for (std::uint64_t k = 0; k < 600; ++k) {
    EXPECT_EQ(q[k], (k >= 150 && k < 400) ? 1.0 : 0.0) << k;
    // Holdover with the measured rate keeps UTC to the microsecond; without the rate the
    // 20 ppm would have moved it by up to 50 us.
    EXPECT_NEAR(t[k], flight.scene().frame_utc_s(k), 2e-6) << k;
    EXPECT_EQ((o.flags[k * kPixels] & kFwTimeNotLocked) != 0, k >= 150 && k < 400) << k;
  }
  // The drift column of a holdover line: the rate measured before the outage, 20 ppm (the
  // fake clock's integer nanoseconds: within 0.002 ppm).
  const std::string row = csv_rows(o, "line")[200];
  EXPECT_THAT(row, HasSubstr(",holdover,"));
  std::vector<std::string> cols;
  std::stringstream ss(row);
  for (std::string col; std::getline(ss, col, ',');) cols.push_back(col);
  ASSERT_GT(cols.size(), 7u);
  EXPECT_NEAR(std::stod(cols[7]), 20.0, 0.002);
}

TEST(Pipeline, TableSwapDuringStreamingTakesEffectBetweenLines) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  const std::string lut2 = write_table(dir, kBands, "second.lut");
  TempDir out;
  SimulatedFlight flight(small_flight(60), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  PipelineConfig pc = inline_config();
  bool loaded = false;
  pc.before_line = [&](std::uint64_t seq) {
    if (seq == 30) {
      std::string message;
      loaded = flight.holder().load(lut2, message);
    }
  };
  ASSERT_EQ(flight.run(pc).status, Status::kOk);
  EXPECT_TRUE(loaded);
  EXPECT_EQ(flight.holder().swaps(), 1u);
  EXPECT_EQ(flight.holder().generation(), 2u);
  EXPECT_EQ(flight.pipeline()->counters().lines_written.load(), 60u);
  const Outputs o = read_outputs(out);
  const std::vector<std::string> lines = csv_rows(o, "line");
  for (std::size_t k = 0; k < 60; ++k) EXPECT_THAT(lines[k], EndsWith(k < 30 ? ",1" : ",2")) << k;
  EXPECT_THAT(csv_rows(o, "lut_swap")[0], StartsWith("lut_swap,30,30,2,"));
}

TEST(Pipeline, ACorruptTableIsRefusedAndTheOldOneStaysInUse) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  // A bit flipped inside a section: its CRC no longer matches.
  std::vector<char> bytes = read_raw<char>(lut);
  bytes[bytes.size() / 2] ^= 0x01;
  const std::string bad = dir.file("corrupt.lut");
  std::ofstream(bad, std::ios::binary)
      .write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  TempDir out;
  SimulatedFlight flight(small_flight(60), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  // Through the control loop, in the threaded pipeline: the request is made at line 30 and the
  // correction thread waits (bounded) until the refusal is known.
  PipelineConfig pc;
  pc.threaded = true;
  Pipeline* self = nullptr;
  pc.before_line = [&](std::uint64_t seq) {
    if (seq != 30) return;
    self->request_lut_reload(bad);
    for (int i = 0; i < 2000 && flight.holder().rejected() == 0; ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
  };
  ASSERT_EQ(flight.run(pc, [&](Pipeline& p) { self = &p; }).status, Status::kOk);
  EXPECT_EQ(flight.holder().rejected(), 1u);
  EXPECT_EQ(flight.holder().swaps(), 0u);
  EXPECT_EQ(flight.holder().generation(), 1u);
  EXPECT_EQ(flight.pipeline()->counters().lines_written.load(), 60u);
  const Outputs o = read_outputs(out);
  for (const std::string& line : csv_rows(o, "line")) EXPECT_THAT(line, EndsWith(",1"));
  EXPECT_THAT(csv_rows(o, "lut_rejected")[0], StartsWith("lut_rejected,30,30,1,"));
  bool said = false;
  for (const std::string& l : flight.pipeline()->log_lines())
    said |= l.find("refused, previous one stays in use") != std::string::npos &&
            l.find("corrupt.lut") != std::string::npos;
  EXPECT_TRUE(said);
}

TEST(Pipeline, SigtermMidLineDrainsAndClosesCleanly) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(200), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  PipelineConfig pc = inline_config();
  // SIGTERM arrives while line 40 is being corrected: the line completes, nothing after it is
  // taken, and the files are closed with complete headers.
  pc.before_line = [](std::uint64_t seq) {
    if (seq == 40) std::raise(SIGTERM);
  };
  std::unique_ptr<SignalScope> signals;
  ASSERT_EQ(flight.run(pc, [&](Pipeline& p) { signals = std::make_unique<SignalScope>(p); }).status,
            Status::kOk);
  signals.reset();
  const Counters& c = flight.pipeline()->counters();
  EXPECT_EQ(c.lines_captured.load(), 41u);
  EXPECT_EQ(c.lines_written.load(), 41u);
  EXPECT_EQ(c.gaps.load(), 0u);  // a stop is not a loss: nothing after it was captured
  const Outputs o = read_outputs(out);
  EXPECT_EQ(o.header.at("lines"), "41");
  EXPECT_EQ(o.temperature.size(), std::size_t{41} * kBands * kPixels);
  EXPECT_FALSE(flight.device().is_open());
  EXPECT_EQ(flight.device().mapped_count(), 0);
  EXPECT_FALSE(flight.sync().healthy());
}

TEST(Pipeline, SigtermInTheThreadedPipelineLosesNothingCaptured) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(400), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  PipelineConfig pc;
  pc.threaded = true;
  pc.before_line = [](std::uint64_t seq) {
    if (seq == 40) std::raise(SIGTERM);
  };
  std::unique_ptr<SignalScope> signals;
  ASSERT_EQ(flight.run(pc, [&](Pipeline& p) { signals = std::make_unique<SignalScope>(p); }).status,
            Status::kOk);
  signals.reset();
  const Counters& c = flight.pipeline()->counters();
  // Capture runs ahead of correction by at most the slots in flight.
  EXPECT_GE(c.lines_captured.load(), 41u);
  EXPECT_LE(c.lines_captured.load(), 41u + 8u);
  EXPECT_EQ(c.lines_written.load(), c.lines_captured.load());
  const Outputs o = read_outputs(out);
  EXPECT_EQ(o.header.at("lines"), std::to_string(c.lines_written.load()));
  EXPECT_EQ(o.temperature.size(), std::size_t{c.lines_written.load()} * kBands * kPixels);
  EXPECT_EQ(sequences(o), iota_except(c.lines_written.load(), 1, 0));
}

TEST(Pipeline, SaturatedCountsAreMaskedNotCorrected) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(30), lut, out.path(), "paint");
  ASSERT_TRUE(flight.ok());
  flight.scene().set_saturated_frames({10, 11});  // pixels 50-52 read 0xFFFF in every band
  ASSERT_EQ(flight.run(inline_config()).status, Status::kOk);
  const Counters& c = flight.pipeline()->counters();
  EXPECT_EQ(c.saturated_samples.load(), 2u * 3u * kBands);
  const Outputs o = read_outputs(out);
  for (std::uint64_t k = 9; k <= 12; ++k) {
    for (std::uint32_t x = 49; x <= 53; ++x) {
      const bool saturated = (k == 10 || k == 11) && x >= 50 && x <= 52;
      const std::uint32_t f = o.flags[k * kPixels + x];
      EXPECT_EQ((f & kFwSaturatedCounts) != 0, saturated) << k << " " << x;
      EXPECT_EQ((f & rt::kFlagSaturated) != 0, saturated) << k << " " << x;
      for (std::uint32_t b = 0; b < kBands; ++b)
        EXPECT_EQ(std::isnan(o.temperature[(k * kBands + b) * kPixels + x]), saturated);
    }
  }
}

TEST(Pipeline, GlintOnThePolishedMetalIsFlaggedWhereTheSpecularDirectionIs) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(20), lut, out.path(), "metal");
  ASSERT_TRUE(flight.ok());
  PipelineConfig pc = inline_config();
  ASSERT_EQ(flight.run(pc).status, Status::kOk);
  EXPECT_GT(flight.pipeline()->counters().glint_pixels.load(), 0u);
  const Outputs o = read_outputs(out);
  // The table's lobe is centred on the specular direction; the sun is near 12 deg zenith on
  // the right of the track: glint pixels are in the right half, none in the left.
  std::uint32_t left = 0, right = 0;
  double worst = 0;
  for (std::uint64_t k = 0; k < 20; ++k) {
    for (std::uint32_t x = 0; x < kPixels; ++x) {
      if (o.flags[k * kPixels + x] & rt::kFlagGlint) (x < kPixels / 2 ? left : right) += 1;
      if (x == 17) continue;
      for (std::uint32_t b = 0; b < kBands; ++b) {
        const float v = o.temperature[(k * kBands + b) * kPixels + x];
        if (std::isfinite(v))
          worst = std::max(
              worst, std::abs(static_cast<double>(v) - flight.scene().surface_temperature(k, x)));
      }
    }
  }
  EXPECT_EQ(left, 0u);
  EXPECT_GT(right, 0u);
  // The metal's emissivity is 0.05-0.08: a count's error is magnified 1 / (tau eps) ~ 22x, and
  // the glint term is subtracted: 0.1 K.
  EXPECT_LT(worst, 0.1);
}

TEST(Pipeline, TheSameLineThroughTheKernelDirectlyGivesTheSameBits) {
  // The firmware adds nothing to the kernel: for one line, calling rt::Corrector on the
  // radiance and geometry products reproduces the temperature product bit for bit (the host
  // replay relies on this).
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulatedFlight flight(small_flight(5), lut, out.path(), "metal");
  ASSERT_TRUE(flight.ok());
  ASSERT_EQ(flight.run(inline_config()).status, Status::kOk);
  const auto radiance = read_raw<float>(out.file("sim_0000_radiance.bil"));
  const auto geometry = read_raw<double>(out.file("sim_0000_geometry.bil"));
  const auto temperature = read_raw<float>(out.file("sim_0000_temperature.bil"));
  const LoadedLut& table = *flight.holder().current();
  std::vector<float> rad(kBands), e(kBands), t(kBands), g(kBands), d(kBands);
  for (std::uint64_t k = 0; k < 5; ++k) {
    for (std::uint32_t x = 0; x < kPixels; ++x) {
      for (std::uint32_t b = 0; b < kBands; ++b) rad[b] = radiance[(k * kBands + b) * kPixels + x];
      double wi[3], ws[3];
      for (int j = 0; j < 3; ++j) {
        wi[j] = geometry[(k * 6 + static_cast<std::uint64_t>(j)) * kPixels + x];
        ws[j] = geometry[(k * 6 + 3 + static_cast<std::uint64_t>(j)) * kPixels + x];
      }
      table.corrector->correct_pixel(rad, rt::prepare_geometry(wi, ws), table.material,
                                     {e, t, g, d});
      for (std::uint32_t b = 0; b < kBands; ++b) {
        const float v = temperature[(k * kBands + b) * kPixels + x];
        if (std::isnan(t[b]))
          EXPECT_TRUE(std::isnan(v));
        else
          EXPECT_EQ(std::bit_cast<std::uint32_t>(v), std::bit_cast<std::uint32_t>(t[b]))
              << k << " " << x << " " << b;
      }
    }
  }
}

TEST(Simulate, FaultRateRunAccountsForEveryFrame) {
  TempDir dir;
  const std::string lut = write_table(dir, kBands);
  TempDir out;
  SimulationConfig cfg = small_flight(1000);
  cfg.fault_rate = 0.03;
  cfg.seed = 11;
  PipelineConfig pc;
  pc.threaded = true;
  pc.products = (1u << kProductTemperature) | (1u << kProductFlags);
  const SimulationResult r = run_simulation(cfg, lut, out.path(), pc, "paint");
  ASSERT_EQ(r.pipeline.status, Status::kOk) << r.pipeline.message;
  const FaultPlan& plan = r.plan;
  ASSERT_GT(plan.frame_faults.size(), 10u);
  // Every frame is written or inside a gap marker; nothing else.
  EXPECT_THAT(r.json,
              HasSubstr("\"lines_written\":" + std::to_string(1000 - plan.lost_frames) + ","));
  EXPECT_THAT(r.json, HasSubstr("\"gap_lines\":" + std::to_string(plan.lost_frames) + ","));
  EXPECT_THAT(r.json, HasSubstr("\"gaps\":" + std::to_string(plan.expected_gaps) + ","));
  EXPECT_THAT(r.json, HasSubstr("\"timeouts\":" + std::to_string(plan.expected_timeouts) + ","));
  EXPECT_THAT(r.json,
              HasSubstr("\"corrupt_buffers\":" + std::to_string(plan.expected_corrupt) + ","));
  EXPECT_THAT(r.json,
              HasSubstr("\"dqbuf_errors\":" + std::to_string(plan.expected_dqbuf_errors) + ","));
  EXPECT_THAT(r.json, HasSubstr("\"lut_swaps\":1,"));
  EXPECT_THAT(r.json, HasSubstr("\"lut_rejected\":1,"));
  EXPECT_THAT(r.json,
              HasSubstr("\"lut_signature_refused\":0,"));  // corrupt, not a signature refusal
  EXPECT_THAT(r.json, HasSubstr("\"pps_lost\":1,"));
  EXPECT_THAT(
      r.json,
      HasSubstr("\"nav_corrupt\":" + std::to_string(plan.corrupt_nav_records.size()) + ","));
  EXPECT_THAT(r.json, HasSubstr("\"saturated_samples\":" +
                                std::to_string(plan.saturated_frames.size() * 3 * kBands) + ","));
  for (const char* key :
       {"\"lines_captured\":", "\"p50_latency_ms\":", "\"p99_latency_ms\":", "\"lines_per_s\":"})
    EXPECT_THAT(r.json, HasSubstr(key));
}

}  // namespace
}  // namespace brdf::fw
