#include "firmware/app/bench.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "firmware/app/simulation.h"

namespace brdf::fw {
namespace {

struct Measured {
  bool ok = false;
  std::string error;
  std::uint64_t lines = 0, gap_lines = 0, driver_drops = 0;
  double lines_per_s = 0, p50_ms = 0, p99_ms = 0, elapsed_s = 0;
};

Measured measure(const BenchConfig& b, bool threaded, double paced_hz) {
  Measured m;
  std::string tmpl = b.directory + "/brdf-sensor-bench-XXXXXX";
  if (::mkdtemp(tmpl.data()) == nullptr) {
    m.error = "cannot create a directory in " + b.directory;
    return m;
  }
  SimulationConfig c;
  c.lines = b.lines;
  c.sensor.pixels = b.pixels;
  c.precomputed_lines = 64;
  if (paced_hz > 0) {
    c.frame_period_ns = static_cast<std::int64_t>(1e9 / paced_hz);
    c.trigger_lead_ns = c.frame_period_ns / 10;
  }
  {
    SimulatedFlight flight(c, b.lut_path, tmpl, b.material);
    if (!flight.ok()) {
      m.error = flight.error();
    } else {
      PipelineConfig pc;
      pc.threaded = threaded;
      if (paced_hz > 0) flight.clock().set_realtime_pacing(true);
      const PipelineResult r = flight.run(pc);
      const Counters& k = flight.pipeline()->counters();
      LatencyHistogram::Snapshot s;
      flight.pipeline()->latency().snapshot(s);
      m.ok = r.status == Status::kOk;
      m.error = r.message;
      m.lines = k.lines_written.load();
      m.gap_lines = k.gap_lines.load();
      m.driver_drops = flight.device().stats().driver_drops;
      m.elapsed_s = r.elapsed_s;
      m.lines_per_s = r.elapsed_s > 0 ? static_cast<double>(m.lines) / r.elapsed_s : 0.0;
      m.p50_ms = s.percentile_ms(0.5);
      m.p99_ms = s.percentile_ms(0.99);
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(tmpl, ec);
  return m;
}

std::string json_of(const Measured& m, std::uint64_t samples_per_line) {
  char buf[512];
  std::snprintf(buf, sizeof buf,
                "{\"lines_written\":%llu,\"gap_lines\":%llu,\"driver_drops\":%llu,"
                "\"elapsed_s\":%.3f,\"lines_per_s\":%.1f,\"pixel_band_samples_per_s\":%.4g,"
                "\"p50_latency_ms\":%.4f,\"p99_latency_ms\":%.4f}",
                static_cast<unsigned long long>(m.lines),
                static_cast<unsigned long long>(m.gap_lines),
                static_cast<unsigned long long>(m.driver_drops), m.elapsed_s, m.lines_per_s,
                m.lines_per_s * static_cast<double>(samples_per_line), m.p50_ms, m.p99_ms);
  return buf;
}

}  // namespace

std::string run_benchmark(const BenchConfig& b) {
  LutHolder probe(LutRequirements{0, {}, 1e-3, b.material});
  std::string message;
  if (!probe.load(b.lut_path, message))
    return "{\"status\":\"invalid\",\"error\":\"" + message + "\"}";
  const std::uint32_t bands = probe.current()->table.bands();
  const std::uint64_t samples = std::uint64_t{b.pixels} * bands;
  const Measured one = measure(b, false, 0.0);
  if (!one.ok) return "{\"status\":\"failed\",\"error\":\"" + one.error + "\"}";
  const Measured three = measure(b, true, 0.0);
  BenchConfig paced_config = b;
  paced_config.lines =
      std::max<std::uint64_t>(1000, static_cast<std::uint64_t>(2.0 * b.paced_rate_hz));
  const Measured paced = measure(paced_config, true, b.paced_rate_hz);
  char head[512];
  std::snprintf(head, sizeof head,
                "{\"status\":\"ok\",\"sensor\":\"%ux%u\",\"lut\":\"%s\",\"material\":\"%s\","
                "\"products\":\"all\",\"sink\":\"%s\",\"paced_rate_hz\":%.0f,",
                b.pixels, bands, b.lut_path.c_str(), probe.current()->material_name.c_str(),
                b.directory.c_str(), b.paced_rate_hz);
  return std::string(head) + "\"one_core\":" + json_of(one, samples) +
         ",\"threaded\":" + json_of(three, samples) + ",\"paced\":" + json_of(paced, samples) + "}";
}

}  // namespace brdf::fw
