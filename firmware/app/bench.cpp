#include "firmware/app/bench.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>

#include "firmware/app/simulation.h"
#include "firmware/drivers/fake_file_io.h"

namespace brdf::fw {
namespace {

struct Measured {
  bool ok = false;
  std::string error;
  std::uint64_t lines = 0, gap_lines = 0, driver_drops = 0, backpressure_waits = 0;
  std::size_t queue_high_water = 0;
  bool stalled = false;
  double lines_per_s = 0, p50_ms = 0, p99_ms = 0, elapsed_s = 0;
  std::int64_t sync_ns_max = 0, header_rewrite_ns_max = 0;
  double header_rewrite_us_mean = 0;
};

Measured measure(const BenchConfig& b, bool threaded, double paced_hz, double stall_s = 0) {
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
  ThrottleConfig tc;
  tc.bytes_per_s = b.disk_mb_s * 1e6;
  if (stall_s > 0) {
    tc.stall_at_s = 1.0;
    tc.stall_s = stall_s;
  }
  ThrottledFileIo throttled(posix_file_io(), tc);
  c.file_io = &throttled;
  {
    SimulatedFlight flight(c, b.lut_path, tmpl, b.material);
    if (!flight.ok()) {
      m.error = flight.error();
    } else {
      PipelineConfig pc;
      pc.threaded = threaded;
      pc.slots = b.slots;
      if (b.products != 0) pc.products = b.products;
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
      m.backpressure_waits = k.backpressure_waits.load();
      m.queue_high_water = flight.pipeline()->queue_high_water();
      m.stalled = throttled.stalled();
      const EnviSinkStats& st = flight.sink().stats();
      m.sync_ns_max = st.sync_ns_max;
      m.header_rewrite_ns_max = st.header_rewrite_ns_max;
      m.header_rewrite_us_mean = st.header_rewrites > 0
                                     ? static_cast<double>(st.header_rewrite_ns_total) /
                                           static_cast<double>(st.header_rewrites) / 1e3
                                     : 0.0;
    }
  }
  std::error_code ec;
  std::filesystem::remove_all(tmpl, ec);
  return m;
}

std::string json_of(const Measured& m, std::uint64_t samples_per_line) {
  char buf[1024];
  std::snprintf(buf, sizeof buf,
                "{\"lines_written\":%llu,\"gap_lines\":%llu,\"driver_drops\":%llu,"
                "\"elapsed_s\":%.3f,\"lines_per_s\":%.1f,\"pixel_band_samples_per_s\":%.4g,"
                "\"p50_latency_ms\":%.4f,\"p99_latency_ms\":%.4f,\"backpressure_waits\":%llu,"
                "\"queue_high_water\":%zu,\"sync_ms_max\":%.3f,\"header_rewrite_us_max\":%.1f,"
                "\"header_rewrite_us_mean\":%.1f}",
                static_cast<unsigned long long>(m.lines),
                static_cast<unsigned long long>(m.gap_lines),
                static_cast<unsigned long long>(m.driver_drops), m.elapsed_s, m.lines_per_s,
                m.lines_per_s * static_cast<double>(samples_per_line), m.p50_ms, m.p99_ms,
                static_cast<unsigned long long>(m.backpressure_waits), m.queue_high_water,
                static_cast<double>(m.sync_ns_max) / 1e6,
                static_cast<double>(m.header_rewrite_ns_max) / 1e3, m.header_rewrite_us_mean);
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
  std::string products;
  const std::uint32_t mask = b.products != 0 ? b.products : kAllProducts;
  for (std::uint32_t p = 0; p < kProductCount; ++p)
    if (mask & (1u << p))
      products += (products.empty() ? "" : ",") + std::string(product_name(Product(p)));
  char head[768];
  std::snprintf(head, sizeof head,
                "{\"status\":\"ok\",\"sensor\":\"%ux%u\",\"lut\":\"%s\",\"material\":\"%s\","
                "\"products\":\"%s\",\"sink\":\"%s\",\"disk_mb_s\":%g,\"slots\":%u,"
                "\"paced_rate_hz\":%.0f,",
                b.pixels, bands, b.lut_path.c_str(), probe.current()->material_name.c_str(),
                products.c_str(), b.directory.c_str(), b.disk_mb_s, b.slots, b.paced_rate_hz);
  std::string out = std::string(head) + "\"one_core\":" + json_of(one, samples) +
                    ",\"threaded\":" + json_of(three, samples) +
                    ",\"paced\":" + json_of(paced, samples);
  if (b.stall_s > 0) {
    BenchConfig stall_config = b;
    stall_config.lines = static_cast<std::uint64_t>((b.stall_s + 4.0) * b.nominal_rate_hz);
    const Measured st = measure(stall_config, true, b.nominal_rate_hz, b.stall_s);
    char extra[256];
    std::snprintf(extra, sizeof extra,
                  ",\"stall\":{\"stall_s\":%g,\"rate_hz\":%.0f,\"stalled\":%s,"
                  "\"nothing_lost\":%s,\"measured\":",
                  b.stall_s, b.nominal_rate_hz, st.stalled ? "true" : "false",
                  st.ok && st.gap_lines == 0 && st.driver_drops == 0 ? "true" : "false");
    out += extra + json_of(st, samples) + "}";
  }
  return out + "}";
}

}  // namespace brdf::fw
