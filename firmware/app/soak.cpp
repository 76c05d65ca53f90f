#include "firmware/app/soak.h"

#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>

#include "firmware/app/simulation.h"

namespace brdf::fw {
namespace {

std::uint64_t rss_kb() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t size = 0, resident = 0;
  statm >> size >> resident;
  return resident * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE)) / 1024;
}

// The high-water mark of the resident set: getrusage's (kilobytes on Linux), or a larger
// sample of /proc/self/statm (which counts shared file pages too).
std::uint64_t peak_rss_kb(std::uint64_t sampled_kb) {
  rusage u{};
  ::getrusage(RUSAGE_SELF, &u);
  return std::max(static_cast<std::uint64_t>(u.ru_maxrss), sampled_kb);
}

std::string escaped(const std::string& s) {
  std::string out;
  for (const char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c == '\n' ? ' ' : c;
  }
  return out;
}

struct Totals {
  std::uint64_t frames = 0, captured = 0, written = 0, unwritten = 0, gaps = 0, gap_lines = 0,
                write_gaps = 0, timeouts = 0, corrupt = 0, dqbuf = 0, restarts = 0, pps_lost = 0,
                pps_missed = 0, nav_corrupt = 0, nav_degraded = 0, saturated = 0, masked = 0,
                lut_swaps = 0, lut_rejected = 0, disk_full_spells = 0, markers = 0;
};

// Record index of the nav record at (or just before) t_utc_s: records are sent at
// start - history + i / rate (FakeNavSource; SimulatedFlight's default history is 1 s).
std::uint64_t nav_record_at(const SimulationConfig& c, double t_utc_s) {
  const double history_s = c.nav.history_s > 0 ? c.nav.history_s : 1.0;
  return static_cast<std::uint64_t>(
      std::floor((t_utc_s - (c.nav.start_utc_s - history_s)) * c.nav.rate_hz));
}

void add_nav_inside_outage(const SimulationConfig& c, FaultSchedule& s) {
  const auto first_second = static_cast<std::int64_t>(std::floor(c.nav.start_utc_s));
  // PPS seconds first+3 .. first+5 missing; the nav outage from 3.4 s to 4.9 s after the
  // first second's edge.
  s.plan.pps_outages = {{first_second + 3, first_second + 6}};
  s.pps_missed_seconds = 3;
  const double from = static_cast<double>(first_second) + 3.4, to = from + 1.5;
  s.nav_outages = {{from, to}};
  const std::uint64_t before = nav_record_at(c, from) - 1;  // the last record sent before
  const std::uint64_t after = nav_record_at(c, to) + 1;     // the first record sent after
  const std::uint64_t in_pps = nav_record_at(c, static_cast<double>(first_second) + 3.2);
  s.plan.corrupt_nav_records = {in_pps, in_pps + 1, before - 1, before, after, after + 1};
}

void add_table_burst(const SimulationConfig& c, FaultSchedule& s) {
  const std::uint64_t k = c.lines * 40 / 100, late = c.lines * 85 / 100 - 2;
  s.lut_events = {{k, 0},     {k + 1, 1}, {k + 2, 0}, {k + 3, 2},
                  {k + 4, 3}, {k + 5, 0}, {late, 0},  {late + 1, 1}};
  s.good_lut_events = 4;
  s.corrupt_lut_events = 4;
}

std::uint64_t add_disk_full_at_end(const SimulationConfig& c, FaultSchedule& s) {
  // Write calls: at least one per captured line; 10 calls from 15 calls before the last
  // captured line's lower bound.
  const std::uint64_t captured = c.lines - std::min(c.lines, s.plan.lost_frames);
  s.sink_full = {{captured - 15, 10}};
  return 10;
}

}  // namespace

std::vector<OverlapSchedule> overlapping_fault_schedules(const SimulationConfig& c,
                                                         double frame_rate,
                                                         std::chrono::milliseconds dequeue_timeout,
                                                         int watchdog_timeouts) {
  if (c.lines < 1000) return {};
  FaultRates frames;
  frames.frame = frame_rate;
  const FaultSchedule base = make_fault_schedule(c, frames, dequeue_timeout, watchdog_timeouts);
  std::vector<OverlapSchedule> out(4);
  out[0].name = "nav_inside_outage";
  out[0].schedule = base;
  add_nav_inside_outage(c, out[0].schedule);
  out[1].name = "disk_full_at_end";
  out[1].schedule = base;
  out[1].disk_full_calls = add_disk_full_at_end(c, out[1].schedule);
  out[2].name = "table_burst";
  out[2].schedule = base;
  add_table_burst(c, out[2].schedule);
  out[3].name = "everything";
  out[3].schedule = base;
  add_nav_inside_outage(c, out[3].schedule);
  out[3].disk_full_calls = add_disk_full_at_end(c, out[3].schedule);
  add_table_burst(c, out[3].schedule);
  return out;
}

std::string run_soak(const SoakConfig& cfg, std::FILE* progress, bool& ok) {
  ok = false;
  const double total_s = cfg.hours * 3600.0;
  const auto frames_total = static_cast<std::uint64_t>(std::llround(total_s * cfg.line_rate_hz));
  const auto per_segment =
      static_cast<std::uint64_t>(std::llround(cfg.segment_s * cfg.line_rate_hz));
  if (cfg.lut_path.empty() || frames_total < 100 || per_segment < 100 || !(cfg.line_rate_hz > 0))
    return "{\"status\":\"invalid\",\"error\":\"soak: needs --lut, and at least 100 lines in the "
           "flight and in a segment\"}";
  std::string bad;
  const std::uint32_t products = parse_products(cfg.products, bad);
  if (products == 0)
    return "{\"status\":\"invalid\",\"error\":\"soak: unknown product '" + escaped(bad) + "'\"}";
  LutRequirements req;
  req.material = cfg.material;
  LutHolder probe(req);
  std::string message;
  if (!probe.load(cfg.lut_path, message))
    return "{\"status\":\"invalid\",\"error\":\"" + escaped(message) + "\"}";
  const std::uint32_t bands = probe.current()->table.bands();
  const std::string base =
      cfg.envi_directory.empty() ? std::string("/dev/shm") : cfg.envi_directory;

  Totals t;
  LatencyHistogram::Snapshot latency{};
  std::uint64_t rss_first = 0, rss_last = 0, rss_max = 0;
  std::string first_broken;
  std::uint64_t broken_segments = 0, segments = 0;
  const auto wall0 = std::chrono::steady_clock::now();
  for (std::uint64_t done = 0; done < frames_total; ++segments) {
    SimulationConfig c;
    c.lines = std::min(per_segment, frames_total - done);
    if (c.lines < 100) break;  // a remainder too short for a flight line
    c.seed = cfg.seed + segments;
    c.sensor.pixels = cfg.pixels;
    c.frame_period_ns = static_cast<std::int64_t>(std::llround(1e9 / cfg.line_rate_hz));
    c.trigger_lead_ns = c.frame_period_ns / 10;
    c.precomputed_lines = 64;  // the capture fake costs a copy, not a forward model
    // Each segment flies on from where the last one ended.
    c.nav.start_utc_s += static_cast<double>(done) / cfg.line_rate_hz;
    PipelineConfig pc;
    pc.threaded = cfg.threaded;
    // Without ENVI files every product goes to the FakeSink (pointers, no copy): the masked-
    // input check needs the raw counts and the floating-point products.
    pc.products = cfg.envi_directory.empty()
                      ? kAllProducts
                      : products | (1u << kProductRaw) | (1u << kProductFlags);
    std::string dir = base + "/brdf-soak-XXXXXX";
    if (::mkdtemp(dir.data()) == nullptr)
      return "{\"status\":\"invalid\",\"error\":\"soak: cannot create a directory in " +
             escaped(base) + "\"}";
    std::vector<std::string> broken;
    {
      FaultedFlight f(c, FaultRates::all(cfg.fault_rate), cfg.lut_path, dir, cfg.material, pc,
                      !cfg.envi_directory.empty());
      if (!f.ok()) {
        std::error_code ec;
        std::filesystem::remove_all(dir, ec);
        return "{\"status\":\"invalid\",\"error\":\"" + escaped(f.error()) + "\"}";
      }
      f.run();
      broken = f.check();
      const Pipeline& p = *f.flight().pipeline();
      const Counters& k = p.counters();
      LatencyHistogram::Snapshot s;
      p.latency().snapshot(s);
      for (std::size_t i = 0; i < s.counts.size(); ++i) latency.counts[i] += s.counts[i];
      latency.total += s.total;
      t.frames += c.lines;
      t.captured += k.lines_captured.load();
      t.written += k.lines_written.load();
      t.unwritten += k.lines_unwritten.load();
      t.gaps += k.gaps.load();
      t.gap_lines += k.gap_lines.load();
      t.write_gaps += k.write_gaps.load();
      t.timeouts += k.timeouts.load();
      t.corrupt += k.corrupt_buffers.load();
      t.dqbuf += k.dqbuf_errors.load();
      t.restarts += k.stream_restarts.load();
      t.pps_lost += k.pps_lost.load();
      t.pps_missed += k.pps_missed_seconds.load();
      t.nav_corrupt += k.nav_corrupt.load();
      t.nav_degraded += k.lines_nav_degraded.load();
      t.saturated += k.saturated_samples.load();
      t.masked += f.sink().masked_samples_seen();
      t.lut_swaps += f.flight().holder().swaps();
      t.lut_rejected += f.flight().holder().rejected();
      t.disk_full_spells += f.schedule().sink_full.size();
      t.markers += k.markers_written.load();
    }
    std::error_code ec;
    std::filesystem::remove_all(dir, ec);
    done += c.lines;
    rss_last = rss_kb();
    rss_max = std::max(rss_max, rss_last);
    if (segments == 0) rss_first = rss_last;
    if (!broken.empty()) {
      if (broken_segments++ == 0)
        first_broken = "segment " + std::to_string(segments) + " (seed " + std::to_string(c.seed) +
                       "): " + broken.front();
    }
    if (progress != nullptr) {
      const double wall =
          std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
      std::fprintf(
          progress,
          "brdf-soak: segment %llu: %llu of %llu frames, %.0f simulated s in %.1f s; so far: "
          "%llu lines, %llu gaps (%llu frames), latency p50 %.4f p99 %.4f p99.9 %.4f max %.4f ms, "
          "rss %llu kB (peak %llu); %s\n",
          static_cast<unsigned long long>(segments), static_cast<unsigned long long>(done),
          static_cast<unsigned long long>(frames_total),
          static_cast<double>(done) / cfg.line_rate_hz, wall,
          static_cast<unsigned long long>(t.captured), static_cast<unsigned long long>(t.gaps),
          static_cast<unsigned long long>(t.gap_lines), latency.percentile_ms(0.5),
          latency.percentile_ms(0.99), latency.percentile_ms(0.999), latency.percentile_ms(1.0),
          static_cast<unsigned long long>(rss_last),
          static_cast<unsigned long long>(peak_rss_kb(rss_max)),
          broken.empty() ? "invariants hold" : broken.front().c_str());
      std::fflush(progress);
    }
  }
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
  const double simulated_s = static_cast<double>(t.frames) / cfg.line_rate_hz;
  ok = broken_segments == 0;
  auto u = [](std::uint64_t v) { return static_cast<unsigned long long>(v); };
  char buf[3072];
  std::snprintf(
      buf, sizeof buf,
      "{\"status\":\"%s\",\"simulated_hours\":%.3f,\"segments\":%llu,\"sensor\":\"%ux%u\",\"line_"
      "rate_hz\":%g,"
      "\"fault_rate\":%g,\"seed\":%llu,\"threads\":%d,\"frames\":%llu,\"lines_processed\":%llu,"
      "\"lines_written\":%llu,\"lines_unwritten\":%llu,\"gaps\":%llu,\"gap_lines\":%llu,"
      "\"write_gaps\":%llu,\"disk_full_spells\":%llu,\"timeouts\":%llu,\"corrupt_buffers\":%llu,"
      "\"dqbuf_errors\":%llu,\"stream_restarts\":%llu,\"pps_lost\":%llu,\"pps_missed_seconds\":%"
      "llu,"
      "\"nav_corrupt\":%llu,\"lines_nav_degraded\":%llu,\"saturated_samples\":%llu,"
      "\"masked_samples_checked\":%llu,\"lut_swaps\":%llu,\"lut_rejected\":%llu,\"markers_"
      "written\":%llu,"
      "\"segments_with_broken_invariants\":%llu,\"first_broken\":\"%s\",\"peak_rss_kb\":%llu,"
      "\"rss_after_first_segment_kb\":%llu,\"rss_after_last_segment_kb\":%llu,"
      "\"p50_latency_ms\":%.4f,\"p99_latency_ms\":%.4f,\"p999_latency_ms\":%.4f,\"max_latency_ms\":"
      "%.4f,"
      "\"wall_s\":%.1f,\"lines_per_s\":%.0f,\"simulated_s_per_wall_s\":%.1f}",
      ok ? "ok" : "failed", simulated_s / 3600.0, u(segments), cfg.pixels, bands, cfg.line_rate_hz,
      cfg.fault_rate, u(cfg.seed), cfg.threaded ? 3 : 1, u(t.frames), u(t.captured), u(t.written),
      u(t.unwritten), u(t.gaps), u(t.gap_lines), u(t.write_gaps), u(t.disk_full_spells),
      u(t.timeouts), u(t.corrupt), u(t.dqbuf), u(t.restarts), u(t.pps_lost), u(t.pps_missed),
      u(t.nav_corrupt), u(t.nav_degraded), u(t.saturated), u(t.masked), u(t.lut_swaps),
      u(t.lut_rejected), u(t.markers), u(broken_segments), escaped(first_broken).c_str(),
      u(peak_rss_kb(rss_max)), u(rss_first), u(rss_last), latency.percentile_ms(0.5),
      latency.percentile_ms(0.99), latency.percentile_ms(0.999), latency.percentile_ms(1.0), wall_s,
      wall_s > 0 ? static_cast<double>(t.captured) / wall_s : 0.0,
      wall_s > 0 ? simulated_s / wall_s : 0.0);
  return buf;
}

}  // namespace brdf::fw
