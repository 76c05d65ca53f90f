// Gaps seen by more than one witness (Pipeline::number_frame, TimeKeeper::match_trigger): the
// driver's counter, the buffer timestamps at the frame period, and the trigger edges paired with
// frames by count in a window under half a period; start-of-exposure stamps honoured and the
// line time at the middle of the integration. Each driver habit of the fakes has its test, and
// each test fails with the old rules (counter only; latest edge within two periods; every stamp
// taken as end of frame). References: the scripted faults and the fakes' frame times, exactly.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <sstream>

#include "firmware/app/simulation.h"
#include "tests/firmware/firmware_fixture.h"

namespace brdf::fw {
namespace {

using namespace brdf::fw::fwtest;
using ::testing::StartsWith;

std::vector<std::vector<std::string>> rows(const std::string& csv_path, const char* kind) {
  std::vector<std::vector<std::string>> out;
  for (const std::string& row : read_lines(csv_path)) {
    if (row.rfind(std::string(kind) + ",", 0) != 0) continue;
    std::vector<std::string> f;
    std::stringstream ss(row);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    out.push_back(f);
  }
  return out;
}

struct Flown {
  std::uint64_t written = 0, gaps = 0, gap_lines = 0, sequence_errors = 0, stuck = 0,
                disagreements = 0, unmatched = 0;
  std::vector<std::vector<std::string>> lines, gap_rows;
};

Flown fly(SimulationConfig c, const std::vector<ScriptedFault>& faults, TempDir& out,
          const std::string& lut, SimulatedFlight** keep = nullptr) {
  static std::unique_ptr<SimulatedFlight> flight;
  flight = std::make_unique<SimulatedFlight>(c, lut, out.path(), "paint");
  EXPECT_TRUE(flight->ok()) << flight->error();
  for (const ScriptedFault& f : faults) flight->device().script(f);
  PipelineConfig pc;
  pc.threaded = false;
  pc.products = (1u << kProductRaw) | (1u << kProductFlags);
  EXPECT_EQ(flight->run(pc).status, Status::kOk);
  const Counters& k = flight->pipeline()->counters();
  Flown r;
  r.written = k.lines_written.load();
  r.gaps = k.gaps.load();
  r.gap_lines = k.gap_lines.load();
  r.sequence_errors = k.sequence_errors.load();
  r.stuck = k.sequence_stuck.load();
  r.disagreements = k.sequence_disagreements.load();
  r.unmatched = k.lines_trigger_unmatched.load();
  r.lines = rows(out.file("sim_0000_lines.csv"), "line");
  r.gap_rows = rows(out.file("sim_0000_lines.csv"), "gap");
  if (keep != nullptr) *keep = flight.get();
  return r;
}

SimulationConfig flight_of(std::uint64_t lines) {
  SimulationConfig c;
  c.lines = lines;
  c.sensor.pixels = 16;
  return c;
}

// A driver that never sets v4l2_buffer.sequence: every frame says 0. The timestamps (and the
// trigger) still count the frames: the 3 dropped after frame 19 are a gap, the witnesses named.
TEST(Witnesses, AStuckSequenceCounterDoesNotHideDrops) {
  TempDir dir, out;
  const std::string lut = write_table(dir, 4);
  SimulationConfig c = flight_of(60);
  c.sequence_mode = SequenceMode::kStuck;
  const Flown r = fly(c, {{20, FrameFault::kDrop, 3}}, out, lut);
  EXPECT_EQ(r.sequence_errors, 0u);
  EXPECT_EQ(r.written, 57u);
  EXPECT_EQ(r.gaps, 1u);
  EXPECT_EQ(r.gap_lines, 3u);
  EXPECT_EQ(r.stuck, 57u - 1u);
  ASSERT_EQ(r.gap_rows.size(), 1u);
  EXPECT_EQ(r.gap_rows[0][1], "20");
  EXPECT_EQ(r.gap_rows[0][2], "22");
  const std::uint32_t reasons = static_cast<std::uint32_t>(std::stoul(r.gap_rows[0][4]));
  EXPECT_EQ(reasons, kGapDriverDrop | kGapTimestampWitness | kGapTriggerWitness);
  EXPECT_EQ(r.lines[20][1], "23");
}

// A driver that counts only the buffers it fills: the counter steps by one across the drop.
TEST(Witnesses, ACounterOfDeliveredBuffersOnlyDoesNotHideDrops) {
  TempDir dir, out;
  const std::string lut = write_table(dir, 4);
  SimulationConfig c = flight_of(60);
  c.sequence_mode = SequenceMode::kDeliveredOnly;
  const Flown r = fly(c, {{20, FrameFault::kDrop, 3}, {40, FrameFault::kDrop, 1}}, out, lut);
  EXPECT_EQ(r.written, 56u);
  EXPECT_EQ(r.gaps, 2u);
  EXPECT_EQ(r.gap_lines, 4u);
  EXPECT_EQ(r.disagreements, 2u);
  ASSERT_EQ(r.gap_rows.size(), 2u);
  EXPECT_EQ(r.gap_rows[0][1] + "-" + r.gap_rows[0][2], "20-22");
  EXPECT_EQ(r.gap_rows[1][1] + "-" + r.gap_rows[1][2], "40-40");
  // Every line's sequence is the frame it came from (the renderer's frame k fills it).
  for (std::size_t i = 0; i < r.lines.size(); ++i) {
    const std::uint64_t k = i < 20 ? i : i < 37 ? i + 3 : i + 4;
    EXPECT_EQ(r.lines[i][1], std::to_string(k)) << i;
  }
}

// No timestamps from the driver (stamped on arrival) and a stuck counter: the trigger edges
// alone count the frames.
TEST(Witnesses, TheTriggerEdgesAloneCountTheFramesWhenNothingElseCan) {
  TempDir dir, out;
  const std::string lut = write_table(dir, 4);
  SimulationConfig c = flight_of(60);
  c.sequence_mode = SequenceMode::kStuck;
  c.driver_timestamps = false;
  const Flown r = fly(c, {{30, FrameFault::kDrop, 2}}, out, lut);
  EXPECT_EQ(r.written, 58u);
  ASSERT_EQ(r.gap_rows.size(), 1u);
  EXPECT_EQ(r.gap_rows[0][1] + "-" + r.gap_rows[0][2], "30-31");
  EXPECT_EQ(std::stoul(r.gap_rows[0][4]), kGapDriverDrop | kGapTriggerWitness);
}

// One trigger edge missing on the line (frame 30's): that line is unmatched (counted, trigger
// 0, timed from its stamp); the old rule (latest edge within two periods) took frame 29's
// edge, 10 ms early, and called it matched. The neighbours keep their own edges.
TEST(Witnesses, ALineWithoutItsEdgeIsUnmatchedNotPairedWithTheNeighbours) {
  TempDir dir, out;
  const std::string lut = write_table(dir, 4);
  SimulationConfig c = flight_of(60);
  c.missing_triggers = {30};
  SimulatedFlight* flight = nullptr;
  const Flown r = fly(c, {}, out, lut, &flight);
  EXPECT_EQ(r.written, 60u);
  EXPECT_EQ(r.gaps, 0u);
  EXPECT_EQ(r.unmatched, 1u);
  for (std::size_t k = 0; k < 60; ++k) {
    EXPECT_EQ(r.lines[k][9], k == 30 ? "0" : "1") << k;
    // Matched or not, the line time is the exposure start (the edge, or the stamp minus the
    // edge-to-stamp delay): the scene's frame time, to the CSV's 17 digits.
    EXPECT_NEAR(std::stod(r.lines[k][5]), flight->scene().frame_utc_s(k), 1e-6) << k;
  }
}

// Start-of-exposure stamps (V4L2_BUF_FLAG_TSTAMP_SRC_SOE): the stamp is the exposure start, not
// the end of the frame 4 ms later. Honoured, every line pairs with its edge and the line time is
// the middle of the 2 ms integration; taken as an end-of-frame stamp, no line would pair (the
// expected edge 4 ms early, beyond the 2.5 ms window).
TEST(Witnesses, StartOfExposureStampsAreHonouredAndTheLineTimeIsMidIntegration) {
  TempDir dir, out;
  const std::string lut = write_table(dir, 4);
  SimulationConfig c = flight_of(40);
  c.trigger_lead_ns = 4'000'000;
  c.timestamp_soe = true;
  c.integration_ns = 2'000'000;
  SimulatedFlight* flight = nullptr;
  const Flown r = fly(c, {}, out, lut, &flight);
  EXPECT_EQ(r.written, 40u);
  EXPECT_EQ(r.unmatched, 0u);
  for (std::size_t k = 0; k < 40; ++k) {
    EXPECT_EQ(r.lines[k][9], "1") << k;
    EXPECT_NEAR(std::stod(r.lines[k][5]), flight->scene().frame_utc_s(k) + 1e-3, 1e-6) << k;
  }
}

// The pairing rule itself: by count, nearest to the expected instant within the window, each
// edge once.
TEST(Witnesses, TriggerPairingIsByCountInsideTheWindow) {
  FakeClock clock;
  TimeKeeperConfig tc;
  tc.trigger_window_ns = 2'500'000;
  TimeKeeper tk(clock, tc);
  const std::int64_t t0 = clock.monotonic_ns();
  for (int k = 0; k < 10; ++k)
    if (k != 5) tk.on_event({SyncSource::kFrameTrigger, true, t0 + k * 10'000'000});
  TriggerMatch m = tk.match_trigger(t0 + 300'000);  // frame 0, 0.3 ms late
  ASSERT_TRUE(m.matched);
  EXPECT_EQ(m.edge_ns, t0);
  EXPECT_EQ(m.edge_index, 1u);
  m = tk.match_trigger(t0 + 30'000'000 - 2'000'000);  // frame 3: frames 1, 2 never came
  ASSERT_TRUE(m.matched);
  EXPECT_EQ(m.edge_ns, t0 + 30'000'000);
  EXPECT_EQ(m.edges_skipped, 2u);
  EXPECT_FALSE(tk.match_trigger(t0 + 30'000'000).matched);  // that edge is taken
  EXPECT_TRUE(tk.match_trigger(t0 + 40'000'000).matched);
  EXPECT_FALSE(tk.match_trigger(t0 + 50'000'000).matched);  // frame 5's edge is missing
  m = tk.match_trigger(t0 + 60'000'000 + 2'400'000);
  ASSERT_TRUE(m.matched);
  EXPECT_EQ(m.edge_index, 6u);  // frame 6's edge is the 6th seen (5's never came)
  EXPECT_EQ(m.edges_skipped, 0u);
  EXPECT_FALSE(tk.match_trigger(t0 + 70'000'000 + 2'600'000).matched);  // outside the window
}

}  // namespace
}  // namespace brdf::fw
