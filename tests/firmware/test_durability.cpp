// Recordings survive a power cut, a SIGKILL and a failing disk (drivers/envi_sink.h): every
// header on disk describes data on disk, at most one sync cadence of lines is missing behind
// it, a failed fdatasync becomes a gap of its own reason and never lines counted as written,
// and a restart repairs the set a crash left open. References: the invariants themselves,
// checked against what was offered to the sink (exact counts, no tolerance).
#include <fcntl.h>
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <map>
#include <set>

#include "firmware/app/sensor_app.h"
#include "firmware/app/simulation.h"
#include "firmware/drivers/envi_sink.h"
#include "firmware/drivers/fake_file_io.h"
#include "tests/firmware/firmware_fixture.h"

namespace brdf::fw {
namespace {

using namespace brdf::fw::fwtest;
using ::testing::HasSubstr;

constexpr std::uint32_t kSamples = 5, kBands = 3;
constexpr std::size_t kLineBytes[2] = {kSamples * kBands * 2, kSamples * 2};  // raw, flags

SinkLayout small_layout() {
  SinkLayout l;
  l.samples = kSamples;
  for (std::uint32_t b = 0; b < kBands; ++b) {
    l.wavelength_um.push_back(8.0 + b);
    l.fwhm_um.push_back(0.1);
  }
  ProductSpec raw{"raw", "raw counts", "counts", EnviType::kU16, kBands, true, {}};
  ProductSpec flags{"flags", "pixel flags", "bits", EnviType::kU16, 1, false, {"flags"}};
  l.products = {raw, flags};
  return l;
}

struct SetOnDisk {
  std::uint64_t header_lines[2] = {0, 0};
  std::uint64_t data_lines[2] = {0, 0};
  std::uint64_t data_remainder[2] = {0, 0};
  std::uint64_t csv_line_rows = 0;
  bool csv_partial_row = false;
  bool headers = false;
};

std::uint64_t header_lines(const std::string& text) {
  const std::size_t at = text.find("\nlines = ");
  return at == std::string::npos ? ~std::uint64_t{0} : std::stoull(text.substr(at + 9));
}

SetOnDisk inspect(const FakeFileIo& io, const std::string& base) {
  SetOnDisk s;
  const char* names[2] = {"raw", "flags"};
  s.headers = true;
  for (int p = 0; p < 2; ++p) {
    const std::string hdr = base + names[p] + ".hdr", bil = base + names[p] + ".bil";
    if (!io.exists(hdr)) {
      s.headers = false;
      EXPECT_TRUE(!io.exists(bil) || io.contents(bil).empty()) << bil << " has data, no header";
      continue;
    }
    const std::vector<std::uint8_t> h = io.contents(hdr);
    s.header_lines[p] = header_lines(std::string(h.begin(), h.end()));
    const std::size_t n = io.contents(bil).size();
    s.data_lines[p] = n / kLineBytes[p];
    s.data_remainder[p] = n % kLineBytes[p];
  }
  const std::vector<std::uint8_t> csv = io.contents(base + "lines.csv");
  const std::string text(csv.begin(), csv.end());
  s.csv_partial_row = !text.empty() && text.back() != '\n';
  for (std::size_t at = 0; at < text.size();) {
    if (text.compare(at, 5, "line,") == 0) ++s.csv_line_rows;
    const std::size_t nl = text.find('\n', at);
    if (nl == std::string::npos) break;
    at = nl + 1;
  }
  return s;
}

// Writes lines 0.. at 100 lines/s through a sink on `io` until a call fails; returns how many
// the sink accepted.
std::uint64_t write_until_failure(FakeFileIo& io, std::uint64_t max_lines) {
  EnviSinkConfig cfg;
  cfg.directory = "/rec";
  cfg.prefix = "f";
  cfg.sync_seconds = 0.1;  // 10 lines
  cfg.io = &io;
  EnviSink sink(cfg);
  if (sink.open(small_layout()) != Status::kOk) return 0;
  std::vector<std::uint16_t> raw(kSamples * kBands), flags(kSamples);
  const void* data[] = {raw.data(), flags.data()};
  std::uint64_t accepted = 0;
  for (std::uint64_t k = 0; k < max_lines; ++k) {
    std::fill(raw.begin(), raw.end(), static_cast<std::uint16_t>(k));
    LineRecord r;
    r.sequence = k;
    r.t_utc_s = 1000.0 + 0.01 * static_cast<double>(k);
    if (k % 17 == 5 &&
        sink.write_marker({MarkerKind::kTimeout, k, k, 1, 0, r.t_utc_s}) != Status::kOk)
      break;
    if (sink.write_line(r, data) != Status::kOk) break;
    ++accepted;
  }
  return accepted;  // the sink is destroyed without a clean close when the power is off
}

// A power cut at every point of a recording: what the fake file layer keeps is only what was
// made durable. Before any repair, each header's lines are on disk in the data and the CSV and
// at most one cadence (10 lines) behind what was accepted; a restart repairs the set to the
// lines all three hold, equal everywhere, and opens the next index.
TEST(Durability, APowerCutAnywhereLeavesHeadersThatDescribeTheData) {
  int cuts = 0;
  for (std::uint64_t cut = 1; cut < 420; cut += 3) {
    FakeFileIo io;
    io.mkdir("/rec", 0755);
    io.cut_after(cut);
    const std::uint64_t accepted = write_until_failure(io, 200);
    io.power_cut();
    const SetOnDisk s = inspect(io, "/rec/f_0000_");
    if (!s.headers) {
      EXPECT_LT(accepted, 1u) << "cut " << cut << ": lines accepted, no header";
      continue;
    }
    ++cuts;
    for (int p = 0; p < 2; ++p) {
      EXPECT_LE(s.header_lines[p], s.data_lines[p]) << "cut " << cut;
      EXPECT_LE(s.header_lines[p], s.csv_line_rows) << "cut " << cut;
      // One cadence: the 0.1 s of lines after the last sync and the one that reaches it (11).
      EXPECT_LE(accepted, s.header_lines[p] + 11) << "cut " << cut << ": more than a cadence lost";
    }
    // The restart: recovery, then a new set.
    EnviSinkConfig cfg;
    cfg.directory = "/rec";
    cfg.prefix = "f";
    cfg.io = &io;
    EnviSink again(cfg);
    ASSERT_EQ(again.open(small_layout()), Status::kOk) << again.last_error();
    EXPECT_EQ(again.set_index(), 1u);
    again.close();
    const SetOnDisk r = inspect(io, "/rec/f_0000_");
    EXPECT_FALSE(r.csv_partial_row) << "cut " << cut;
    for (int p = 0; p < 2; ++p) {
      EXPECT_EQ(r.header_lines[p], r.csv_line_rows) << "cut " << cut;
      EXPECT_EQ(r.data_lines[p], r.csv_line_rows) << "cut " << cut;
      EXPECT_EQ(r.data_remainder[p], 0u) << "cut " << cut;
      EXPECT_GE(r.header_lines[p], s.header_lines[p]) << "cut " << cut;
    }
  }
  EXPECT_GT(cuts, 100);
}

// fdatasync fails once (EIO): the lines since the last good sync are taken back (the files cut
// to it), reported with their frame range, and the recording goes on.
TEST(Durability, AFailedSyncTakesTheUnsyncedLinesBackAndSaysWhich) {
  FakeFileIo io;
  io.mkdir("/rec", 0755);
  // Syncs: open (3 fdatasyncs for the 2 data files and the CSV, plus 2 headers), then every
  // 10 lines. The 4th sync's first fdatasync fails: lines 20..29 were not made durable.
  EnviSinkConfig cfg;
  cfg.directory = "/rec";
  cfg.prefix = "f";
  cfg.sync_seconds = 0.1;
  cfg.io = &io;
  EnviSink sink(cfg);
  ASSERT_EQ(sink.open(small_layout()), Status::kOk);
  const std::uint64_t before = io.calls(FakeFileIo::Op::kFdatasync);
  io.fail(FakeFileIo::Op::kFdatasync, EIO, before + 2 * 5, 1);  // two cadences later
  std::vector<std::uint16_t> raw(kSamples * kBands), flags(kSamples);
  const void* data[] = {raw.data(), flags.data()};
  SinkEvents lost;
  for (std::uint64_t k = 0; k < 50; ++k) {
    LineRecord r;
    r.sequence = k;
    r.t_utc_s = 1000.0 + 0.01 * static_cast<double>(k);
    ASSERT_EQ(sink.write_line(r, data), Status::kOk);
    const SinkEvents e = sink.take_events();
    if (e.lost) lost = e;
  }
  ASSERT_TRUE(lost.lost);
  // One cadence (10 or 11 lines: the sync comes with the line 0.1 s after the last one) up to
  // and with the line that triggered the failing sync, after two good ones.
  EXPECT_EQ(lost.lost_lines, lost.lost_last - lost.lost_first + 1);
  EXPECT_GE(lost.lost_lines, 10u);
  EXPECT_LE(lost.lost_lines, 11u);
  EXPECT_GE(lost.lost_first, 20u);
  EXPECT_LE(lost.lost_first, 22u);
  EXPECT_EQ(sink.stats().sync_failures, 1u);
  EXPECT_EQ(sink.lines_written(), 50u - lost.lost_lines);
  ASSERT_EQ(sink.close(), Status::kOk);
  const SetOnDisk s = inspect(io, "/rec/f_0000_");
  EXPECT_EQ(s.csv_line_rows, 50u - lost.lost_lines);
  EXPECT_EQ(s.header_lines[0], 50u - lost.lost_lines);
  EXPECT_EQ(s.data_lines[0], 50u - lost.lost_lines);
  EXPECT_EQ(s.data_lines[1], 50u - lost.lost_lines);
}

// Through the whole pipeline: the lost lines become one gap of reason kGapSyncLost, they are
// not counted as written, and every frame is a line row or inside a gap of the CSV.
TEST(Durability, ThePipelineRecordsASyncLossAsAGapOfItsOwnReason) {
  TempDir dir;
  const std::string lut = write_table(dir, 4);
  FakeFileIo io;
  SimulationConfig c;
  c.lines = 300;
  c.sensor.pixels = 16;
  c.sync_seconds = 0.5;
  c.file_io = &io;
  SimulatedFlight flight(c, lut, dir.file("rec"), "paint");
  ASSERT_TRUE(flight.ok()) << flight.error();
  // fdatasync calls: 2 headers at open, then per sync 3 data files (raw, flags, CSV) and 2
  // headers: 0-1, 2-6, 7-11, ...; call 22 is the first of the fifth sync (a data file).
  io.fail(FakeFileIo::Op::kFdatasync, EIO, 22, 1);
  PipelineConfig pc;
  pc.threaded = false;
  pc.products = (1u << kProductRaw) | (1u << kProductFlags);
  ASSERT_EQ(flight.run(pc).status, Status::kOk);
  const Counters& k = flight.pipeline()->counters();
  EXPECT_EQ(flight.sink().stats().sync_failures, 1u)
      << flight.sink().stats().syncs << " " << io.calls(FakeFileIo::Op::kFdatasync);
  EXPECT_GT(k.lines_sync_lost.load(), 0u);
  EXPECT_EQ(k.sync_failures.load(), 1u);
  EXPECT_EQ(k.lines_written.load() + k.lines_sync_lost.load(), k.lines_captured.load());
  const std::vector<std::uint8_t> bytes = io.contents(dir.file("rec") + "/sim_0000_lines.csv");
  std::stringstream csv(std::string(bytes.begin(), bytes.end()));
  std::set<std::uint64_t> seen;
  std::uint64_t sync_gaps = 0, lines = 0;
  for (std::string row; std::getline(csv, row);) {
    std::vector<std::string> f;
    std::stringstream ss(row);
    for (std::string x; std::getline(ss, x, ',');) f.push_back(x);
    if (f[0] == "line") {
      EXPECT_TRUE(seen.insert(std::stoull(f[1])).second) << row;
      ++lines;
    } else if (f[0] == "gap") {
      if (std::stoul(f[4]) & kGapSyncLost) ++sync_gaps;
      EXPECT_EQ(std::stoull(f[3]), k.lines_sync_lost.load()) << row;
      for (std::uint64_t s = std::stoull(f[1]); s <= std::stoull(f[2]); ++s)
        EXPECT_TRUE(seen.insert(s).second) << row;
    }
  }
  EXPECT_EQ(sync_gaps, 1u);
  EXPECT_EQ(lines, k.lines_written.load());
  EXPECT_EQ(seen.size(), 300u);
  EXPECT_EQ(*seen.rbegin(), 299u);
}

// statvfs below the threshold raises the alarm once per fall; the pipeline counts and marks it.
TEST(Durability, LowSpaceIsAlarmedBeforeTheDiskIsFull) {
  TempDir dir;
  const std::string lut = write_table(dir, 4);
  FakeFileIo io;
  io.set_capacity(400'000);
  SimulationConfig c;
  c.lines = 200;
  c.sensor.pixels = 16;
  c.low_space_bytes = 380'000;  // the first syncs are above it, later ones below
  c.file_io = &io;
  SimulatedFlight flight(c, lut, dir.file("rec"), "paint");
  ASSERT_TRUE(flight.ok()) << flight.error();
  PipelineConfig pc;
  pc.threaded = false;
  pc.products = (1u << kProductRaw) | (1u << kProductFlags);
  ASSERT_EQ(flight.run(pc).status, Status::kOk);
  EXPECT_EQ(flight.pipeline()->counters().low_space_alarms.load(), 1u);
  EXPECT_EQ(flight.pipeline()->counters().lines_written.load(), 200u);
  const std::vector<std::uint8_t> bytes = io.contents(dir.file("rec") + "/sim_0000_lines.csv");
  EXPECT_THAT(std::string(bytes.begin(), bytes.end()), HasSubstr("\nlow_space,"));
}

// A real process of the program, killed with SIGKILL in the middle of a simulated flight on a
// real folder: every header on disk describes data on disk (the page cache survives a
// SIGKILL, so the data may hold up to one cadence more), and the next start repairs the set.
TEST(Durability, SigkillMidFlightLeavesConsistentHeadersAndARestartRepairsThem) {
  TempDir dir;
  const std::string lut = write_table(dir, 4);
  const std::string out = dir.file("rec");
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const int null = ::open("/dev/null", O_WRONLY);
    ::dup2(null, 1);
    ::dup2(null, 2);
    std::vector<std::string> args = {
        "brdf-sensor",  "--simulate", "10000000",   "--lut", lut,         "--out", out,
        "--sim-pixels", "8",          "--material", "paint", "--threads", "1"};
    std::vector<char*> argv;
    for (std::string& a : args) argv.push_back(a.data());
    argv.push_back(nullptr);
    ::_exit(run_sensor_app(static_cast<int>(args.size()), argv.data()));
  }
  // Wait until a few syncs have happened (the header's lines move), then kill.
  const std::string hdr = out + "/sim_0000_raw.hdr";
  for (int i = 0; i < 600; ++i) {
    ::usleep(20'000);
    const auto h =
        std::filesystem::exists(hdr) ? read_envi_header(hdr) : std::map<std::string, std::string>{};
    if (h.count("lines") && std::stoull(h.at("lines")) >= 500) break;
  }
  ::usleep(137'000);
  ASSERT_EQ(::kill(child, SIGKILL), 0);
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFSIGNALED(status));
  const std::size_t line_bytes[2] = {8 * 4 * 2, 8 * 4};  // raw uint16 x 4 bands, flags uint32
  const char* names[2] = {"raw", "flags"};
  const std::uint64_t csv_rows = [&] {
    std::uint64_t n = 0;
    for (const std::string& r : read_lines(out + "/sim_0000_lines.csv"))
      n += r.rfind("line,", 0) == 0 ? 1 : 0;
    return n;
  }();
  for (int p = 0; p < 2; ++p) {
    const auto h = read_envi_header(out + "/sim_0000_" + names[p] + ".hdr");
    const std::uint64_t lines = std::stoull(h.at("lines"));
    const std::uint64_t data =
        std::filesystem::file_size(out + "/sim_0000_" + names[p] + ".bil") / line_bytes[p];
    EXPECT_GE(lines, 500u);
    EXPECT_LE(lines, data) << names[p];
    EXPECT_LE(lines, csv_rows) << names[p];
    EXPECT_LE(data, lines + 101) << names[p] << ": more than one cadence (100 lines) unsynced";
  }
  // The restart repairs set 0 and writes set 1.
  TempDir sink;
  std::vector<std::string> args = {"brdf-sensor", "--simulate", "30",   "--lut",
                                   lut,           "--out",      out,    "--sim-pixels",
                                   "8",           "--material", "paint"};
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::testing::internal::CaptureStdout();
  ASSERT_EQ(run_sensor_app(static_cast<int>(args.size()), argv.data()), 0);
  ::testing::internal::GetCapturedStdout();
  EXPECT_TRUE(std::filesystem::exists(out + "/sim_0001_raw.hdr"));
  std::uint64_t rows = 0;
  for (const std::string& r : read_lines(out + "/sim_0000_lines.csv"))
    rows += r.rfind("line,", 0) == 0 ? 1 : 0;
  for (int p = 0; p < 2; ++p) {
    const auto h = read_envi_header(out + "/sim_0000_" + names[p] + ".hdr");
    EXPECT_EQ(std::stoull(h.at("lines")), rows) << names[p];
    EXPECT_EQ(std::filesystem::file_size(out + "/sim_0000_" + names[p] + ".bil"),
              rows * line_bytes[p])
        << names[p];
  }
}

}  // namespace
}  // namespace brdf::fw
