#include "firmware/app/sensor_app.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <memory>
#include <optional>

#include "firmware/app/bench.h"
#include "firmware/app/options.h"
#include "firmware/app/signals.h"
#include "firmware/app/simulation.h"
#include "firmware/drivers/envi_sink.h"
#include "firmware/drivers/gpiod_sync_lines.h"
#include "firmware/drivers/nav_transports.h"
#include "firmware/drivers/v4l2_frame_source.h"
#include "firmware/version.h"
#include "lut/format/lut_file.h"
#include "lut/format/signature.h"

namespace brdf::fw {
namespace {

std::uint32_t fourcc_of(const std::string& s) {
  if (s.size() != 4) throw UsageError("--fourcc: '" + s + "' is not 4 characters");
  return static_cast<std::uint32_t>(static_cast<unsigned char>(s[0])) |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[1])) << 8 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[2])) << 16 |
         static_cast<std::uint32_t>(static_cast<unsigned char>(s[3])) << 24;
}

SensorModelConfig sensor_model(const Options& o, std::uint32_t pixels) {
  SensorModelConfig s;
  s.pixels = pixels;
  s.fov_deg = o.real("fov-deg", 0.1, 169.9);
  s.boresight_roll_deg = o.real("boresight-roll-deg", -10, 10);
  s.boresight_pitch_deg = o.real("boresight-pitch-deg", -10, 10);
  s.boresight_yaw_deg = o.real("boresight-yaw-deg", -10, 10);
  s.flip_across_track = o.on("flip-across-track");
  s.slope_deg = o.real("slope-deg", 0, 89.9);
  s.aspect_deg = o.real("aspect-deg", -360, 360);
  return s;
}

PipelineConfig pipeline_config(const Options& o) {
  PipelineConfig p;
  const long long threads = o.integer("threads", 1, 3);
  if (threads != 1 && threads != 3) throw UsageError("--threads: 1 or 3");
  p.threaded = threads == 3;
  // Line buffers: --queue-seconds of lines at the nominal rate unless --slots says.
  const long long slots = o.integer("slots", 0, 1 << 20);
  const double line_rate_hz = o.real("line-rate-hz", 1, 100000);
  const double queue_s = o.real("queue-seconds", 0, 3600);
  p.slots = slots > 0 ? static_cast<std::uint32_t>(slots)
                      : static_cast<std::uint32_t>(
                            std::max(8.0, std::min(1048576.0, std::ceil(queue_s * line_rate_hz))));
  if (p.slots < 2) throw UsageError("--slots: at least 2");
  p.dequeue_timeout = std::chrono::milliseconds(o.integer("dequeue-timeout-ms", 1, 60000));
  p.watchdog_timeouts = static_cast<int>(o.integer("watchdog-timeouts", 1, 1000));
  p.watchdog_errors = static_cast<int>(o.integer("watchdog-errors", 1, 1000));
  std::string bad;
  p.products = parse_products(o.text("products"), bad);
  if (p.products == 0) throw UsageError("--products: unknown product '" + bad + "'");
  p.delta_t_s = o.real("delta-t-s", -1, 1000);
  p.nav_rate_hz = o.real("nav-rate-hz", 1, 10000);
  p.nav_max_latency_s = o.real("nav-latency-ms", 0, 10000) * 1e-3;
  p.nav_extrapolation_limit_s = o.real("nav-extrapolation-limit-ms", 0, 10000) * 1e-3;
  p.nav_max_extrapolation_s = o.real("nav-max-extrapolation-ms", 0, 10000) * 1e-3;
  if (p.nav_extrapolation_limit_s > p.nav_max_extrapolation_s)
    throw UsageError("--nav-extrapolation-limit-ms: above --nav-max-extrapolation-ms");
  p.nav_max_gap_s = o.real("nav-max-gap-ms", 0, 60000) * 1e-3;
  const long long period = o.integer("status-period-ms", 0, 3600000);
  p.status_stream = period > 0 ? stderr : nullptr;
  p.status_period = std::chrono::milliseconds(period > 0 ? period : 1000);
  p.log_stream = stderr;
  return p;
}

// --trust-key: the key, or nullopt when not given. SignatureError (a table failure, exit 1)
// when the key file cannot be used.
std::optional<lut::PublicKey> trust_key(const Options& o) {
  if (!o.given("trust-key")) return std::nullopt;
  return lut::PublicKey::read(o.text("trust-key"));
}

// --simulate and --bench run their own table holders: with --trust-key the table they are
// given is verified here first, the same check the board's holder applies to every load.
bool verify_offline(const Options& o) {
  const std::optional<lut::PublicKey> key = trust_key(o);
  if (!key) return true;
  try {
    lut::verify_signature(lut::LutFile::read(o.text("lut")), *key);
  } catch (const lut::FormatError& e) {
    std::fprintf(stderr, "brdf-sensor: table refused: %s\n", e.what());
    return false;
  }
  return true;
}

int run_simulate(const Options& o) {
  if (!verify_offline(o)) return 1;
  SimulationConfig c;
  c.lines = static_cast<std::uint64_t>(o.integer("simulate", 1, 100'000'000));
  c.fault_rate = o.real("fault-rate", 0, 0.5);
  c.seed = static_cast<std::uint64_t>(o.integer("seed", 0, 1LL << 62));
  c.sensor = sensor_model(o, static_cast<std::uint32_t>(o.integer("sim-pixels", 1, 8192)));
  c.frame_period_ns = static_cast<std::int64_t>(1e9 / o.real("line-rate-hz", 1, 100000));
  c.nav.start_utc_s = o.real("sim-start-utc-s", 0, 4e9);
  c.nav.lat_deg = o.real("sim-lat-deg", -89, 89);
  c.nav.lon_deg = o.real("sim-lon-deg", -180, 180);
  c.nav.height_m = o.real("sim-height-m", 1, 30000);
  c.nav.heading_deg = o.real("sim-heading-deg", -360, 360);
  c.nav.speed_m_s = o.real("sim-speed-m-s", 0, 1000);
  c.surface_temperature_K = o.real("sim-temperature-k", 200, 400);
  c.delta_t_s = o.real("delta-t-s", -1, 1000);
  c.sync_seconds = o.real("sync-seconds", 0.01, 3600);
  c.low_space_bytes = static_cast<std::uint64_t>(o.integer("low-space-mb", 0, 1LL << 30)) << 20;
  PipelineConfig p = pipeline_config(o);
  p.status_stream = nullptr;  // the simulation runs faster than real time
  const SimulationResult r = run_simulation(c, o.text("lut"), o.text("out"), p, o.text("material"));
  std::printf("%s\n", r.json.c_str());
  return r.pipeline.status == Status::kOk ? 0 : 1;
}

int run_bench(const Options& o) {
  if (!verify_offline(o)) return 1;
  BenchConfig b;
  b.lut_path = o.text("lut");
  b.material = o.text("material");
  b.directory = o.text("bench-dir");
  b.pixels = static_cast<std::uint32_t>(o.integer("width", 1, 8192));
  b.lines = static_cast<std::uint64_t>(o.integer("bench-lines", 10, 10'000'000));
  const PipelineConfig pc = pipeline_config(o);
  b.products = pc.products;
  b.slots = pc.slots;
  b.nominal_rate_hz = o.real("line-rate-hz", 1, 100000);
  b.disk_mb_s = o.real("bench-disk-mb-s", 0, 1e5);
  b.stall_s = o.real("bench-stall-s", 0, 600);
  const std::string json = run_benchmark(b);
  std::printf("%s\n", json.c_str());
  return json.find("\"status\":\"ok\"") != std::string::npos ? 0 : 1;
}

int run_board(const Options& o) {
  SystemClock clock;
  LinuxV4l2Api api;
  V4l2Config v;
  v.device = o.text("video");
  v.width = static_cast<std::uint32_t>(o.integer("width", 1, 8192));
  v.height = static_cast<std::uint32_t>(o.integer("height", 1, 1024));
  v.fourcc = fourcc_of(o.text("fourcc"));
  v.buffer_count = static_cast<std::uint32_t>(o.integer("buffers", 3, 64));
  v.frame_period_ns = static_cast<std::int64_t>(1e9 / o.real("line-rate-hz", 1, 100000));
  const std::string cal_path = o.text("calibration");
  const std::string lut_path = o.text("lut");
  PipelineConfig pc = pipeline_config(o);
  pc.sensor = sensor_model(o, v.width);
  const double window_us = o.real("trigger-window-us", 0, 1e7);
  pc.time.trigger_window_ns =
      window_us > 0 ? static_cast<std::int64_t>(window_us * 1e3) : v.frame_period_ns / 4;
  if (2 * pc.time.trigger_window_ns >= v.frame_period_ns)
    throw UsageError("--trigger-window-us: must be under half the line period (" +
                     std::to_string(v.frame_period_ns / 2000) + " us)");
  pc.time.trigger_eof_delay_ns =
      static_cast<std::int64_t>(o.real("trigger-eof-delay-us", 0, 1e7) * 1e3);
  pc.time.trigger_soe_delay_ns =
      static_cast<std::int64_t>(o.real("trigger-soe-delay-us", -1e7, 1e7) * 1e3);
  pc.time.integration_ns = static_cast<std::int64_t>(o.real("integration-us", 0, 1e7) * 1e3);
  pc.frame_period_ns = v.frame_period_ns;

  std::unique_ptr<Calibration> cal;
  try {
    cal = std::make_unique<Calibration>(Calibration::read(cal_path));
  } catch (const std::exception& e) {
    std::fprintf(stderr, "brdf-sensor: %s\n", e.what());
    return 1;
  }
  if (cal->pixels() != v.width || cal->bands() != v.height) {
    std::fprintf(stderr, "brdf-sensor: %s is for %u x %u, the sensor is %u x %u\n",
                 cal_path.c_str(), cal->pixels(), cal->bands(), v.width, v.height);
    return 1;
  }
  LutHolder holder(LutRequirements{v.height, {}, 1e-3, o.text("material")}, trust_key(o));
  std::string message;
  if (!holder.load(lut_path, message)) {
    std::fprintf(stderr, "brdf-sensor: %s\n", message.c_str());
    return 1;
  }
  std::fprintf(stderr, "brdf-sensor: %s\n", message.c_str());

  std::unique_ptr<GpiodSyncLines> gpio;
  if (o.on("gpio")) {
    GpioConfig g;
    g.chip = o.text("gpio-chip");
    g.trigger_line = static_cast<unsigned>(o.integer("trigger-line", 0, 4095));
    g.pps_line = static_cast<unsigned>(o.integer("pps-line", 0, 4095));
    g.healthy_line = static_cast<unsigned>(o.integer("healthy-line", 0, 4095));
    gpio = std::make_unique<GpiodSyncLines>(clock, g);
    if (const Status s = gpio->open(); s != Status::kOk) {
      std::fprintf(stderr, "brdf-sensor: %s (%s; --gpio off runs without PPS)\n",
                   gpio->last_error(), status_name(s));
      return 1;
    }
  }
  std::unique_ptr<NavSource> nav;
  const std::string nav_spec = o.text("nav");
  if (nav_spec == "-" || nav_spec.rfind("file:", 0) == 0) {
    auto s = std::make_unique<StreamNavSource>(nav_spec == "-" ? "-" : nav_spec.substr(5));
    if (s->open() != Status::kOk) {
      std::fprintf(stderr, "brdf-sensor: %s\n", s->last_error());
      return 1;
    }
    nav = std::move(s);
  } else if (nav_spec.rfind("udp:", 0) == 0) {
    long long p = 0;
    try {
      p = std::stoll(nav_spec.substr(4));
    } catch (const std::exception&) { p = -1; }
    if (p < 1 || p > 65535) throw UsageError("--nav: '" + nav_spec + "' needs a port 1-65535");
    auto s = std::make_unique<UdpNavSource>(static_cast<std::uint16_t>(p));
    if (s->open() != Status::kOk) {
      std::fprintf(stderr, "brdf-sensor: %s\n", s->last_error());
      return 1;
    }
    nav = std::move(s);
  } else if (nav_spec != "none") {
    throw UsageError("--nav: '" + nav_spec + "' is not file:PATH, udp:PORT, - or none");
  }
  V4l2FrameSource source(api, clock, v);
  EnviSinkConfig sc;
  sc.directory = o.text("out");
  sc.prefix = o.text("prefix");
  sc.rotate_bytes = static_cast<std::uint64_t>(o.integer("rotate-mb", 1, 1 << 22)) << 20;
  sc.rotate_seconds = o.real("rotate-seconds", 1, 1e6);
  sc.sync_seconds = o.real("sync-seconds", 0.01, 3600);
  sc.low_space_bytes = static_cast<std::uint64_t>(o.integer("low-space-mb", 0, 1LL << 30)) << 20;
  // The calibration beside the products (named in every header): a replay of the raw counts
  // then applies the very gains the board applied. An earlier recording's copy is never
  // replaced (place_calibration_copy).
  std::error_code ec;
  std::filesystem::create_directories(sc.directory, ec);
  std::string cal_copy;
  try {
    cal_copy = place_calibration_copy(sc.directory, sc.prefix, cal_path);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "brdf-sensor: copying %s to %s: %s\n", cal_path.c_str(),
                 sc.directory.c_str(), e.what());
    return 1;
  }
  pc.header_fields.emplace_back("calibration file", "{" + cal_copy + "}");
  EnviSink sink(sc);
  Pipeline pipeline(pc, PipelineDevices{source, gpio.get(), nav.get(), sink, clock}, *cal, holder);
  const SignalScope signals(pipeline);
  const PipelineResult r = pipeline.run();
  if (!sink.recovery_note().empty())
    std::fprintf(stderr, "brdf-sensor: recovered: %s\n", sink.recovery_note().c_str());
  if (r.status != Status::kOk)
    std::fprintf(stderr, "brdf-sensor: %s (%s)\n", r.message.c_str(), status_name(r.status));
  std::printf("%s\n", pipeline.summary_json(r).c_str());
  return r.status == Status::kOk ? 0 : 1;
}

}  // namespace

int run_sensor_app(int argc, char** argv) {
  Options o;
  try {
    o.parse(argc, argv);
    if (o.on("help")) {
      std::fputs(Options::help_text().c_str(), stdout);
      return 0;
    }
    if (o.on("version")) {
      std::printf("%s\n", firmware_version());
      return 0;
    }
    if (o.given("simulate")) return run_simulate(o);
    if (o.on("bench")) return run_bench(o);
    return run_board(o);
  } catch (const UsageError& e) {
    std::fprintf(stderr, "brdf-sensor: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "brdf-sensor: %s\n", e.what());
    return 1;
  }
}

}  // namespace brdf::fw
