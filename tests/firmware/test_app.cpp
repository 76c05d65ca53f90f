// The program `brdf-sensor`: options and configuration file, --help, --simulate end to end
// through run_sensor_app, the board path's failures on this host (no such video device, no
// such GPIO chip) with their messages and exit codes, and the firmware's layering.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>

#include "firmware/app/options.h"
#include "firmware/app/sensor_app.h"
#include "firmware/pipeline/calibration.h"
#include "tests/firmware/firmware_fixture.h"

namespace brdf::fw {
namespace {

using namespace brdf::fw::fwtest;
using ::testing::HasSubstr;

struct AppRun {
  int status = 0;
  std::string out, err;
};

AppRun run(std::vector<std::string> args) {
  args.insert(args.begin(), "brdf-sensor");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  ::testing::internal::CaptureStdout();
  ::testing::internal::CaptureStderr();
  AppRun r;
  r.status = run_sensor_app(static_cast<int>(args.size()), argv.data());
  r.out = ::testing::internal::GetCapturedStdout();
  r.err = ::testing::internal::GetCapturedStderr();
  return r;
}

void parse(Options& o, std::vector<std::string> args) {
  args.insert(args.begin(), "brdf-sensor");
  std::vector<char*> argv;
  for (std::string& a : args) argv.push_back(a.data());
  o.parse(static_cast<int>(argv.size()), argv.data());
}

TEST(Options, FlagsOverrideTheConfigurationFile) {
  TempDir dir;
  std::ofstream(dir.file("board.conf")) << "# sensor board\nwidth = 320\nheight=90   # bands\n"
                                        << "nav = udp:5600\nflip-across-track = on\n";
  Options o;
  parse(o, {"--config", dir.file("board.conf"), "--height", "103", "--lut=x.lut"});
  EXPECT_EQ(o.integer("width", 1, 8192), 320);
  EXPECT_EQ(o.integer("height", 1, 1024), 103);
  EXPECT_EQ(o.text("nav"), "udp:5600");
  EXPECT_EQ(o.text("lut"), "x.lut");
  EXPECT_TRUE(o.on("flip-across-track"));
  EXPECT_EQ(o.text("video"), "/dev/video0");  // default
  EXPECT_FALSE(o.given("calibration"));
}

TEST(Options, ErrorsNameTheOptionAndTheLine) {
  TempDir dir;
  std::ofstream(dir.file("bad.conf")) << "width = 320\nwidht = 1\n";
  auto message = [&](std::vector<std::string> args) {
    try {
      Options o;
      parse(o, std::move(args));
      o.integer("width", 1, 8192);
      o.text("calibration");
    } catch (const UsageError& e) { return std::string(e.what()); }
    return std::string();
  };
  EXPECT_THAT(message({"--config", dir.file("bad.conf")}),
              HasSubstr("bad.conf:2: unknown option 'widht'"));
  EXPECT_THAT(message({"--frobnicate", "1"}), HasSubstr("unknown option 'frobnicate'"));
  EXPECT_THAT(message({"--width"}), HasSubstr("--width needs a value"));
  EXPECT_THAT(message({"--width", "wide"}), HasSubstr("--width: 'wide' is not an integer"));
  EXPECT_THAT(message({"--width", "0"}), HasSubstr("--width: 0 is outside [1, 8192]"));
  EXPECT_THAT(message({"--width", "10"}), HasSubstr("--calibration is required"));
  EXPECT_THAT(message({"--bench=maybe"}), HasSubstr("takes on/off"));
  EXPECT_THAT(message({"stray"}), HasSubstr("unexpected argument 'stray'"));
}

TEST(App, HelpDocumentsEveryOptionAndTheModes) {
  const AppRun r = run({"--help"});
  EXPECT_EQ(r.status, 0);
  for (const OptionSpec& o : Options::specs())
    EXPECT_THAT(r.out, HasSubstr(std::string("--") + o.name));
  for (const char* s : {"--simulate N_LINES", "--fault-rate R", "config", "SIGTERM", "SIGHUP",
                        "lines_written", "gap_lines", "p99_latency_ms", "t_utc_s,lat_deg"})
    EXPECT_THAT(r.out, HasSubstr(s));
  EXPECT_THAT(run({"--version"}).out, HasSubstr("brdf-sensor "));
  const AppRun bad = run({"--simulate"});
  EXPECT_EQ(bad.status, 2);
  EXPECT_THAT(bad.err, HasSubstr("brdf-sensor: option --simulate needs a value"));
}

TEST(App, SimulatePrintsOneJsonObjectWithTheCounters) {
  TempDir dir;
  const std::string lut = write_table(dir, 6);
  TempDir out;
  const AppRun r = run({"--simulate", "80", "--lut", lut, "--out", out.path(), "--sim-pixels", "40",
                        "--fault-rate", "0.05", "--seed", "5", "--material", "paint"});
  ASSERT_EQ(r.status, 0) << r.err;
  // One line, one object, every key the issue asks for.
  ASSERT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1);
  EXPECT_EQ(r.out.front(), '{');
  for (const char* key :
       {"lines_captured", "lines_written", "gap_lines", "gaps", "timeouts", "corrupt_buffers",
        "lut_swaps", "p50_latency_ms", "p99_latency_ms", "lines_per_s"})
    EXPECT_TRUE(std::regex_search(r.out, std::regex(std::string("\"") + key + "\":[0-9.]+[,}]")))
        << key;
  EXPECT_THAT(r.out, HasSubstr("\"lut_swaps\":1,"));
  // The default products: what cannot be recomputed (raw counts, flags; the lines CSV).
  EXPECT_TRUE(std::filesystem::exists(out.file("sim_0000_raw.hdr")));
  EXPECT_TRUE(std::filesystem::exists(out.file("sim_0000_flags.hdr")));
  EXPECT_TRUE(std::filesystem::exists(out.file("sim_0000_lines.csv")));
  EXPECT_FALSE(std::filesystem::exists(out.file("sim_0000_temperature.hdr")));
  EXPECT_FALSE(std::filesystem::exists(out.file(".offered-corrupt.lut")));
  const AppRun missing =
      run({"--simulate", "10", "--lut", dir.file("none.lut"), "--out", out.path()});
  EXPECT_EQ(missing.status, 1);
  EXPECT_THAT(missing.out, HasSubstr("\"status\":\"invalid\""));
}

std::string bytes_of(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// A restart on the same output folder (a crash, a brown-out, the operator) continues at the
// next free set index and leaves the first recording byte for byte as it was. Reference: the
// first run's files, read before the second run.
TEST(App, ARestartNeverTouchesTheEarlierRecording) {
  TempDir dir;
  const std::string lut = write_table(dir, 6);
  TempDir out;
  const std::vector<std::string> args = {
      "--simulate",   "60", "--lut",      lut,     "--out",      out.path(),
      "--sim-pixels", "24", "--material", "paint", "--products", "raw,flags,temperature"};
  ASSERT_EQ(run(args).status, 0);
  std::map<std::string, std::string> first;
  for (const auto& e : std::filesystem::directory_iterator(out.path()))
    first[e.path().filename().string()] = bytes_of(e.path().string());
  ASSERT_TRUE(first.count("sim_0000_raw.bil"));
  ASSERT_TRUE(first.count("sim_0000_temperature.hdr"));
  EXPECT_EQ(read_envi_header(out.file("sim_0000_raw.hdr")).at("lines"), "60");
  // A second run with another sensor width: another calibration, so another calibration copy.
  std::vector<std::string> again = args;
  again[7] = "20";
  const AppRun r2 = run(again);
  ASSERT_EQ(r2.status, 0) << r2.err;
  for (const auto& [name, bytes] : first)
    EXPECT_EQ(bytes_of(out.file(name)), bytes) << name << " changed";
  EXPECT_EQ(read_envi_header(out.file("sim_0001_raw.hdr")).at("lines"), "60");
  EXPECT_EQ(read_envi_header(out.file("sim_0001_raw.hdr")).at("samples"), "20");
  EXPECT_EQ(read_envi_header(out.file("sim_0001_raw.hdr")).at("calibration file"),
            "sim_calibration_1.cal");
  EXPECT_EQ(read_envi_header(out.file("sim_0000_raw.hdr")).at("calibration file"),
            "sim_calibration.cal");
  EXPECT_TRUE(std::filesystem::exists(out.file("sim_calibration_1.cal")));
}

TEST(App, TheBoardPathReportsAMissingDeviceAndExitsOne) {
  TempDir dir;
  const std::string lut = write_table(dir, 6);
  const std::uint32_t w = 16, nb = 6;
  Calibration(w, nb, std::vector<float>(w * nb, 1e-3f), std::vector<float>(w * nb, 0.0f),
              std::vector<std::uint8_t>(w * nb, 0))
      .write(dir.file("board.cal"));
  const std::vector<std::string> common = {
      "--lut", lut,     "--calibration", dir.file("board.cal"), "--width", "16", "--height",
      "6",     "--out", dir.path(),      "--status-period-ms",  "0"};
  // The real V4L2 code against the real kernel: open(2) fails with ENOENT.
  std::vector<std::string> args = common;
  args.insert(args.end(), {"--video", dir.file("no-such-video"), "--gpio", "off"});
  AppRun r = run(args);
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("no-such-video: open: No such file or directory (errno 2)"));
  EXPECT_THAT(r.out, HasSubstr("\"status\":\"no_device\""));
  // The real libgpiod code: no chip of that name.
  args = common;
  args.insert(args.end(), {"--gpio-chip", "brdf-no-such-gpiochip"});
  r = run(args);
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("brdf-no-such-gpiochip"));
  // A calibration for another sensor.
  args = common;
  args[5] = "20";
  r = run(args);
  EXPECT_EQ(r.status, 1);
  EXPECT_THAT(r.err, HasSubstr("is for 16 x 6, the sensor is 20 x 6"));
}

// Every #include of the .h/.cpp files under `folder` matches `allowed` and names no host-only
// layer or library; returns the number of files read.
int check_includes(const std::string& folder, const std::regex& allowed) {
  const std::filesystem::path root = std::filesystem::path(BRDF_SOURCE_DIR) / folder;
  const std::regex include("#include\\s*[<\"]([^>\"]+)[>\"]");
  int files = 0;
  for (const auto& entry : std::filesystem::recursive_directory_iterator(root)) {
    if (!entry.is_regular_file()) continue;
    const std::string ext = entry.path().extension().string();
    if (ext != ".h" && ext != ".cpp") continue;
    ++files;
    std::ifstream in(entry.path());
    for (std::string line; std::getline(in, line);) {
      std::smatch m;
      if (!std::regex_search(line, m, include)) continue;
      const std::string header = m[1];
      EXPECT_TRUE(std::regex_search(header, allowed)) << entry.path() << " includes " << header;
      for (const char* banned : {"lut/physics", "lut/io", "lut/bake", "lut/fit", "host/", "tools/",
                                 "Eigen", "opencv", "gdal", "toml", "yaml"})
        EXPECT_EQ(header.find(banned), std::string::npos) << entry.path() << " includes " << header;
    }
  }
  return files;
}

TEST(Layering, TheFirmwareIncludesOnlyTheRuntimeTheFormatAndItself) {
  // DESIGN.md section 9 / STYLE.md item 14: firmware/ links lut/format, lut/runtime, lut/site
  // and the per-line correction lut/line only.
  const std::regex allowed(
      "^(firmware/|lut/format/|lut/runtime/|lut/site/|lut/line/|gpiod\\.hpp$|linux/|sys/|"
      "arpa/|netinet/|[a-z_]+\\.h$|[a-z_]+$)");
  EXPECT_GT(check_includes("firmware", allowed), 30);
}

TEST(Layering, TheLineCorrectionIncludesOnlyTheRuntimeTheFormatAndTheSite) {
  // lut/line is linked by the firmware: the standard library, lut/runtime, lut/format and
  // lut/site only (never firmware/ either: the host links it without the board's drivers).
  const std::regex allowed("^(lut/format/|lut/runtime/|lut/site/|lut/line/|[a-z_]+$)");
  EXPECT_GE(check_includes("lut/line", allowed), 2);
}

}  // namespace
}  // namespace brdf::fw
