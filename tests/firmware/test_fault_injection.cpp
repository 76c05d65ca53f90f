// Fault injection: randomized, seeded fault schedules (make_fault_schedule) driven through the
// hardware fakes (FakeV4l2Device, FakeSyncLines, FakeNavSource, FakeSink over the EnviSink),
// and the invariants of FaultedFlight::check() after every run:
//   every frame is a written line or inside a written gap marker, exactly once;
//   captured + gap frames = frames, captured = written + refused, and per fault kind the
//   counter equals what the schedule injected (and the markers say the same);
//   no product sample computed from a saturated count or a bad element holds a number;
//   queues within their capacity, no heap growth from one run to the next.
// One test per fault kind (its rate alone), one with every kind at once on one thread and on
// three, and hand-placed schedules whose faults overlap (soak.h); each asserts from the
// pipeline's own counters that the faults were met, not only that the invariants hold. A failure names the seed; BRDF_FAULT_SEED=N runs only seed N, and BRDF_FAULT_DEBUG=1
// prints a failing run's summary, markers and log.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <malloc.h>

#include <cstdlib>
#include <string>

#include "firmware/app/simulation.h"
#include "firmware/app/soak.h"
#include "tests/firmware/firmware_fixture.h"

namespace brdf::fw {
namespace {

using ::testing::HasSubstr;
using namespace brdf::fw::fwtest;

constexpr std::uint32_t kBands = 8;
constexpr std::uint32_t kPixels = 64;  // > 53: the simulated hot spot (pixels 50-52) is inside

SimulationConfig flight_config(std::uint64_t lines, std::uint64_t seed) {
  SimulationConfig c;
  c.lines = lines;
  c.seed = seed;
  c.sensor.pixels = kPixels;
  c.sensor.fov_deg = 40.0;
  return c;
}

std::vector<std::uint64_t> seeds(std::uint64_t first, std::uint64_t count) {
  if (const char* one = std::getenv("BRDF_FAULT_SEED")) return {std::strtoull(one, nullptr, 10)};
  std::vector<std::uint64_t> v;
  for (std::uint64_t s = first; s < first + count; ++s) v.push_back(s);
  return v;
}

std::string joined(const std::vector<std::string>& v) {
  std::string out;
  for (const std::string& s : v) out += "\n  " + s;
  return out;
}

struct RunOutcome {
  bool ok = false;
  FaultSchedule schedule;
  std::uint64_t write_gaps = 0, restarts = 0, masked_seen = 0, nav_degraded = 0;
  // What the pipeline counted (the faults it actually met), beside what was scheduled.
  std::uint64_t gaps = 0, timeouts = 0, corrupt_buffers = 0, dqbuf_errors = 0, saturated = 0,
                nav_corrupt = 0, pps_lost = 0, pps_missed_seconds = 0, lines_unwritten = 0,
                lut_swaps = 0, lut_rejected = 0;
};

void collect_counters(const Counters& c, const FaultedFlight& f, RunOutcome& o) {
  o.write_gaps = c.write_gaps.load();
  o.restarts = c.stream_restarts.load();
  o.nav_degraded = c.lines_nav_degraded.load();
  o.gaps = c.gaps.load();
  o.timeouts = c.timeouts.load();
  o.corrupt_buffers = c.corrupt_buffers.load();
  o.dqbuf_errors = c.dqbuf_errors.load();
  o.saturated = c.saturated_samples.load();
  o.nav_corrupt = c.nav_corrupt.load();
  o.pps_lost = c.pps_lost.load();
  o.pps_missed_seconds = c.pps_missed_seconds.load();
  o.lines_unwritten = c.lines_unwritten.load();
  o.masked_seen = f.sink().masked_samples_seen();
}

// One flight under the schedule of `seed`; asserts every invariant, naming the seed.
RunOutcome run_seed(const std::string& lut, const FaultRates& rates, std::uint64_t seed,
                    bool threaded, std::uint64_t lines = 600) {
  TempDir out;
  PipelineConfig pc;
  pc.threaded = threaded;
  FaultedFlight f(flight_config(lines, seed), rates, lut, out.path(), "paint", pc);
  RunOutcome o;
  EXPECT_TRUE(f.ok()) << f.error();
  if (!f.ok()) return o;
  f.run();
  const std::vector<std::string> broken = f.check();
  EXPECT_TRUE(broken.empty()) << "seed " << seed << (threaded ? " (threaded)" : " (one thread)")
                              << ", rerun with BRDF_FAULT_SEED=" << seed << ":" << joined(broken);
  o.ok = broken.empty();
  if (!o.ok && std::getenv("BRDF_FAULT_DEBUG")) {
    std::printf("%s\n", f.flight().pipeline()->summary_json(f.result()).c_str());
    for (const Marker& m : f.sink().markers())
      std::printf("%s %s-%s n=%s reasons=%u\n", marker_kind_name(m.kind),
                  std::to_string(m.first).c_str(), std::to_string(m.last).c_str(),
                  std::to_string(m.count).c_str(), m.reasons);
    for (const std::string& l : f.flight().pipeline()->log_lines())
      std::printf("log: %s\n", l.c_str());
  }
  o.schedule = f.schedule();
  collect_counters(f.flight().pipeline()->counters(), f, o);
  o.lut_swaps = f.flight().holder().swaps();
  o.lut_rejected = f.flight().holder().rejected();
  return o;
}

class FaultInjection : public ::testing::Test {
 protected:
  void SetUp() override { lut_ = write_table(dir_, kBands); }
  TempDir dir_;
  std::string lut_;
};

TEST_F(FaultInjection, FrameFaultsDropsStallsEioErrorFlagsShortBuffersEintrSaturation) {
  FaultRates r;
  r.frame = 0.04;
  std::uint64_t faults = 0, saturated = 0, met = 0, saturated_met = 0;
  for (const std::uint64_t s : seeds(1, 10)) {
    const RunOutcome o = run_seed(lut_, r, s, false);
    faults += o.schedule.plan.frame_faults.size();
    saturated += o.schedule.plan.saturated_frames.size();
    met += o.gaps + o.timeouts + o.corrupt_buffers + o.dqbuf_errors;
    saturated_met += o.saturated;
    EXPECT_GT(o.masked_seen, 0u) << "seed " << s;  // the dead elements and the hot spot
  }
  EXPECT_GT(faults, 100u);
  EXPECT_GT(saturated, 10u);
  // Injected, not only scheduled: the pipeline met them (EINTR and the second frame of a drop
  // leave no count of their own, hence a lower bound).
  EXPECT_GT(met, 60u);
  EXPECT_GE(saturated_met, saturated * 3 * kBands);
}

TEST_F(FaultInjection, StallsLongEnoughToTripTheWatchdog) {
  FaultRates r;
  r.long_stall = 0.004;
  std::uint64_t restarts = 0;
  for (const std::uint64_t s : seeds(1, 8)) restarts += run_seed(lut_, r, s, false).restarts;
  EXPECT_GT(restarts, 4u);
}

TEST_F(FaultInjection, PpsOutagesAreHoldoverWithEveryMissedSecondCounted) {
  FaultRates r;
  r.pps_outage = 0.5;
  std::uint64_t outages = 0, lost = 0, missed = 0, scheduled_missed = 0;
  for (const std::uint64_t s : seeds(1, 5)) {
    const RunOutcome o = run_seed(lut_, r, s, false, 2500);
    outages += o.schedule.plan.pps_outages.size();
    scheduled_missed += o.schedule.pps_missed_seconds;
    lost += o.pps_lost;
    missed += o.pps_missed_seconds;
  }
  EXPECT_GT(outages, 6u);
  EXPECT_EQ(lost, outages);  // counted by the time keeper, not taken from the schedule
  EXPECT_EQ(missed, scheduled_missed);
}

TEST_F(FaultInjection, NavGapsAndGarbledRecordsDegradeAndFlagTheLinesOnly) {
  FaultRates r;
  r.nav_outage = 0.5;
  r.nav_corrupt = 0.05;
  std::uint64_t outages = 0, degraded = 0, corrupt = 0, corrupt_met = 0;
  for (const std::uint64_t s : seeds(1, 8)) {
    const RunOutcome o = run_seed(lut_, r, s, false, 1000);
    outages += o.schedule.nav_outages.size();
    corrupt += o.schedule.plan.corrupt_nav_records.size();
    corrupt_met += o.nav_corrupt;
    degraded += o.nav_degraded;
  }
  EXPECT_GT(outages, 8u);
  EXPECT_GT(corrupt, 50u);
  EXPECT_EQ(corrupt_met, corrupt);  // every garbled record reached the parser and was refused
  EXPECT_GT(degraded, 0u);          // outages beyond the extrapolation span make lines stale
}

TEST_F(FaultInjection, DiskFullOnTheSinkBecomesAWriteGapNothingVanishes) {
  FaultRates r;
  r.disk_full = 0.01;
  std::uint64_t windows = 0, write_gaps = 0, refused = 0;
  for (const std::uint64_t s : seeds(1, 10)) {
    const RunOutcome o = run_seed(lut_, r, s, false);
    windows += o.schedule.sink_full.size();
    write_gaps += o.write_gaps;
    refused += o.lines_unwritten;
  }
  EXPECT_GT(windows, 10u);
  EXPECT_GE(refused, windows);     // every spell refused at least one line
  EXPECT_EQ(write_gaps, windows);  // each full spell ends in one write gap
}

TEST_F(FaultInjection, TableSwapsGoodAndCorruptDuringStreaming) {
  FaultRates r;
  r.lut_swap = 0.01;
  r.lut_corrupt = 0.01;
  std::uint64_t good = 0, bad = 0, swaps = 0, refusals = 0;
  for (const std::uint64_t s : seeds(1, 8)) {
    const RunOutcome o = run_seed(lut_, r, s, false);
    good += o.schedule.good_lut_events;
    bad += o.schedule.corrupt_lut_events;
    swaps += o.lut_swaps;
    refusals += o.lut_rejected;
  }
  EXPECT_GT(good, 10u);
  EXPECT_GT(bad, 10u);
  EXPECT_EQ(swaps, good);  // the table holder's own counts
  EXPECT_EQ(refusals, bad);
}

TEST_F(FaultInjection, EveryKindAtOnceOnOneThread) {
  for (const std::uint64_t s : seeds(100, 16)) run_seed(lut_, FaultRates::all(0.03), s, false, 800);
}

TEST_F(FaultInjection, EveryKindAtOnceInTheThreadedPipeline) {
  for (const std::uint64_t s : seeds(200, 6)) run_seed(lut_, FaultRates::all(0.03), s, true, 1000);
}

// Overlapping faults (soak.h overlapping_fault_schedules): each schedule's faults on top of one
// another, over the random frame faults of a seed; the invariants hold and the pipeline's own
// counters show every overlapping fault was met: the numbers below are the schedules' (6
// garbled records, one PPS outage of 3 s, 10 refused write calls in one spell, 4 swaps and 4
// refusals), written out here rather than read back from the schedule.
RunOutcome run_overlap(const std::string& lut, const OverlapSchedule& o, std::uint64_t seed,
                       bool threaded) {
  TempDir out;
  PipelineConfig pc;
  pc.threaded = threaded;
  FaultedFlight f(flight_config(1000, seed), o.schedule, lut, out.path(), "paint", pc);
  RunOutcome r;
  EXPECT_TRUE(f.ok()) << f.error();
  if (!f.ok()) return r;
  f.run();
  const std::vector<std::string> broken = f.check();
  EXPECT_TRUE(broken.empty()) << o.name << ", seed " << seed
                              << (threaded ? " (threaded)" : " (one thread)") << joined(broken);
  r.ok = broken.empty();
  r.schedule = f.schedule();
  collect_counters(f.flight().pipeline()->counters(), f, r);
  r.lut_swaps = f.flight().holder().swaps();
  r.lut_rejected = f.flight().holder().rejected();
  return r;
}

std::vector<OverlapSchedule> overlaps(std::uint64_t seed) {
  const PipelineConfig pc;
  return overlapping_fault_schedules(flight_config(1000, seed), 0.02, pc.dequeue_timeout,
                                     pc.watchdog_timeouts);
}

void expect_overlap_injected(const OverlapSchedule& o, const RunOutcome& r, std::uint64_t seed) {
  const bool nav = o.name == "nav_inside_outage" || o.name == "everything";
  const bool disk = o.name == "disk_full_at_end" || o.name == "everything";
  const bool table = o.name == "table_burst" || o.name == "everything";
  SCOPED_TRACE(o.name + ", seed " + std::to_string(seed));
  EXPECT_EQ(r.nav_corrupt, nav ? 6u : 0u);
  EXPECT_EQ(r.pps_lost, nav ? 1u : 0u);
  EXPECT_EQ(r.pps_missed_seconds, nav ? 3u : 0u);
  if (nav) {
    EXPECT_GT(r.nav_degraded, 0u);  // 1.5 s without records: lines go stale
  }
  EXPECT_EQ(r.write_gaps, disk ? 1u : 0u);
  if (disk) {
    EXPECT_GE(r.lines_unwritten, 5u);  // 10 refused calls: at most half are gap retries
    EXPECT_LE(r.lines_unwritten, 10u);
  } else {
    EXPECT_EQ(r.lines_unwritten, 0u);
  }
  EXPECT_EQ(r.lut_swaps, table ? 4u : 0u);
  EXPECT_EQ(r.lut_rejected, table ? 4u : 0u);
  EXPECT_GT(r.gaps + r.timeouts + r.corrupt_buffers + r.dqbuf_errors, 0u);  // the frame faults
}

TEST_F(FaultInjection, OverlappingFaultsOnOneThread) {
  for (const std::uint64_t s : seeds(300, 3)) {
    const std::vector<OverlapSchedule> all = overlaps(s);
    ASSERT_EQ(all.size(), 4u);
    for (const OverlapSchedule& o : all)
      expect_overlap_injected(o, run_overlap(lut_, o, s, false), s);
  }
}

TEST_F(FaultInjection, OverlappingFaultsInTheThreadedPipeline) {
  for (const std::uint64_t s : seeds(310, 2))
    for (const OverlapSchedule& o : overlaps(s))
      expect_overlap_injected(o, run_overlap(lut_, o, s, true), s);
}

// A refused write, end to end: the ENVI files of the flight record the write gap (reason bit
// 6, kGapWriteError) in the lines CSV and in the header's gap list.
TEST_F(FaultInjection, AWriteGapIsInTheEnviRecording) {
  TempDir out;
  PipelineConfig pc;
  pc.threaded = false;
  FaultRates none;
  FaultedFlight f(flight_config(100, 1), none, lut_, out.path(), "paint", pc);
  ASSERT_TRUE(f.ok()) << f.error();
  // No faults are drawn: write call k is line k until the disk fills at call 40. Then line 40
  // is refused (call 40); before each later line the write gap is tried first: line 41 (calls
  // 41 gap, 42 line) and line 42 (43, 44) are refused too; at line 43 the gap is written (45),
  // then the line (46).
  f.sink().add_full_window({40, 5});
  f.run();
  EXPECT_TRUE(f.check().empty()) << joined(f.check());
  const Counters& c = f.flight().pipeline()->counters();
  EXPECT_EQ(c.lines_written.load(), 97u);
  EXPECT_EQ(c.lines_unwritten.load(), 3u);
  EXPECT_EQ(c.write_gaps.load(), 1u);
  const std::vector<std::string> csv = read_lines(out.file("sim_0000_lines.csv"));
  bool found = false;
  for (const std::string& row : csv) found |= row.rfind("gap,40,42,3,64,", 0) == 0;
  EXPECT_TRUE(found);
  const auto header = read_envi_header(out.file("sim_0000_temperature.hdr"));
  EXPECT_THAT(header.at("gaps"), HasSubstr("40-42"));
  EXPECT_EQ(header.at("lines"), "97");
}

// Memory: nothing accumulates across identical faulty runs, and the queues stayed within their
// bound (check()). After two warm-up runs (one-time lazy allocations of the run-time libraries:
// under qemu-aarch64 the heap grew once, by 576 bytes, on the second run) the heap in use may
// move by what the allocator keeps for reuse, under 4 KiB here, but does not grow with the number
// of runs: a leak of one line's buffer (384 x 103 x 4 bytes) or of one record per fault of a
// run (~100 faults) would exceed the bound within the six measured runs.
TEST_F(FaultInjection, NoHeapGrowthFromRunToRun) {
  constexpr int kWarmUp = 2, kRuns = 8;
  constexpr std::size_t kSlackBytes = 4096;
  std::size_t in_use[kRuns] = {};
  for (int k = 0; k < kRuns; ++k) {
    run_seed(lut_, FaultRates::all(0.03), 7, false, 800);
    in_use[k] = mallinfo2().uordblks;
  }
  std::string trace;
  for (std::size_t v : in_use) trace += std::to_string(v) + " ";
  for (int k = kWarmUp + 1; k < kRuns; ++k)
    EXPECT_LE(in_use[k], in_use[kWarmUp] + kSlackBytes)
        << "run " << k << "; heap in use per run: " << trace;
}

}  // namespace
}  // namespace brdf::fw
