#include "firmware/app/simulation.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <thread>

#include "firmware/drivers/envi_sink.h"
#include "firmware/drivers/fake_sync_lines.h"
#include "firmware/drivers/v4l2_frame_source.h"
#include "firmware/geometry/solar_ephemeris.h"

namespace brdf::fw {

namespace {

// The frame faults of a plan: `rate` per frame of make_fault_plan's kinds, and (drawn first,
// only when long_stall_rate > 0, so plans without them are unchanged) stalls long enough for
// `watchdog_timeouts` consecutive timeouts.
void draw_frame_faults(std::mt19937_64& rng, const SimulationConfig& c, double rate,
                       double long_stall_rate, std::chrono::milliseconds dequeue_timeout,
                       int watchdog_timeouts, FaultPlan& plan) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 6), drop_count(1, 3);
  const std::int64_t timeout_ns =
      static_cast<std::int64_t>(dequeue_timeout.count()) * kNsPerMillisecond;
  const auto stall = static_cast<std::uint32_t>(timeout_ns / c.frame_period_ns + 2);
  const auto watchdog_frames = static_cast<std::uint32_t>(
      timeout_ns * std::max(watchdog_timeouts, 1) / c.frame_period_ns + 2);
  std::uniform_int_distribution<std::uint32_t> long_count(watchdog_frames, 2 * watchdog_frames + 5);
  for (std::uint64_t k = 1; k + 3 < c.lines; ++k) {
    const bool long_stall = long_stall_rate > 0 && u(rng) < long_stall_rate;
    if (!long_stall && !(u(rng) < rate)) continue;
    ScriptedFault f;
    f.frame = k;
    switch (long_stall ? 1 : kind(rng)) {
      case 0:
        f.fault = FrameFault::kDrop;
        f.count = static_cast<std::uint32_t>(drop_count(rng));
        break;
      case 1:
        f.fault = FrameFault::kStall;
        f.count = stall;
        break;
      case 2: f.fault = FrameFault::kDqbufError; break;
      case 3: f.fault = FrameFault::kErrorFlag; break;
      case 4: f.fault = FrameFault::kShortBuffer; break;
      case 5: f.fault = FrameFault::kInterruptPoll; break;
      default: plan.saturated_frames.push_back(k); continue;
    }
    if (long_stall) f.count = long_count(rng);
    if (k + f.count + 3 >= c.lines) continue;  // keep the last frames clean
    switch (f.fault) {
      case FrameFault::kDrop:
        plan.lost_frames += f.count;
        ++plan.expected_gaps;
        break;
      case FrameFault::kStall: {
        plan.lost_frames += f.count;
        ++plan.expected_gaps;
        // The last good frame came one period before frame k; the next arrives count + 1
        // periods after it: every full timeout in that interval expires once, and every
        // watchdog_timeouts-th consecutive one restarts the stream (which takes no time).
        const std::int64_t wait = static_cast<std::int64_t>(f.count + 1) * c.frame_period_ns;
        const auto timeouts = static_cast<std::uint64_t>((wait + timeout_ns - 1) / timeout_ns - 1);
        plan.expected_timeouts += timeouts;
        plan.expected_restarts +=
            timeouts / static_cast<std::uint64_t>(std::max(watchdog_timeouts, 1));
        break;
      }
      case FrameFault::kDqbufError:
        ++plan.lost_frames;
        ++plan.expected_gaps;
        ++plan.expected_dqbuf_errors;
        break;
      case FrameFault::kErrorFlag:
      case FrameFault::kShortBuffer:
        ++plan.lost_frames;
        ++plan.expected_gaps;
        ++plan.expected_corrupt;
        break;
      default: break;
    }
    plan.frame_faults.push_back(f);
    k += f.count;  // at least one good frame between faults: each loss is its own gap
  }
}

}  // namespace

FaultPlan make_fault_plan(const SimulationConfig& c, std::chrono::milliseconds dequeue_timeout) {
  FaultPlan plan;
  if (!(c.fault_rate > 0) || c.lines < 8) return plan;
  std::mt19937_64 rng(c.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  // The default watchdog (PipelineConfig) never trips on make_fault_plan's short stalls.
  draw_frame_faults(rng, c, c.fault_rate, 0.0, dequeue_timeout, PipelineConfig{}.watchdog_timeouts,
                    plan);
  const double start = c.nav.start_utc_s;
  const double duration =
      static_cast<double>(c.lines) * static_cast<double>(c.frame_period_ns) / 1e9;
  if (duration > 8.0) {
    const auto s0 = static_cast<std::int64_t>(std::floor(start)) + 3;
    plan.pps_outages.push_back({s0, s0 + 3});
  }
  const auto records = static_cast<std::uint64_t>(duration * c.nav.rate_hz);
  for (std::uint64_t i = 1; i < records; ++i)
    if (u(rng) < c.fault_rate) plan.corrupt_nav_records.push_back(i);
  return plan;
}

FaultRates FaultRates::all(double r) {
  FaultRates f;
  f.frame = r;
  f.long_stall = r / 20;
  f.pps_outage = std::min(1.0, 2 * r);
  f.nav_outage = std::min(1.0, 2 * r);
  f.nav_corrupt = r;
  f.disk_full = r / 4;
  f.lut_swap = r / 4;
  f.lut_corrupt = r / 4;
  return f;
}

FaultSchedule make_fault_schedule(const SimulationConfig& c, const FaultRates& rates,
                                  std::chrono::milliseconds dequeue_timeout,
                                  int watchdog_timeouts) {
  FaultSchedule s;
  if (c.lines < 8) return s;
  std::mt19937_64 rng(c.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  draw_frame_faults(rng, c, rates.frame, rates.long_stall, dequeue_timeout, watchdog_timeouts,
                    s.plan);
  const double period_s = static_cast<double>(c.frame_period_ns) / 1e9;
  const double start = c.nav.start_utc_s;
  const double duration = static_cast<double>(c.lines) * period_s;
  const auto first_second = static_cast<std::int64_t>(std::floor(start));
  // PPS: outages of 2-4 s (so that lock is lost for longer than a watchdog stall) from 3 s after the start to 4 s before the end, 3 good seconds apart
  // (lock is regained on the second edge after an outage).
  std::uniform_int_distribution<std::int64_t> pps_len(2, 4);
  for (std::int64_t sec = first_second + 3;
       sec + 7 < first_second + static_cast<std::int64_t>(duration); ++sec) {
    if (!(u(rng) < rates.pps_outage)) continue;
    const std::int64_t n = pps_len(rng);
    s.plan.pps_outages.push_back({sec, sec + n});
    s.pps_missed_seconds += static_cast<std::uint64_t>(n);
    sec += n + 3;
  }
  // Nav: outages of 0.2-2.5 s, 2 s apart.
  std::uniform_real_distribution<double> nav_len(0.2, 2.5);
  for (double t = start + 1.0; t + 4.0 < start + duration; t += 1.0) {
    if (!(u(rng) < rates.nav_outage)) continue;
    const double from = t + u(rng);
    const double len = nav_len(rng);
    s.nav_outages.push_back({from, from + len});
    t = from + len + 2.0;
  }
  // Corrupt records: outside the outages (those records never come) and not in the last 1.5 s
  // (the run may end before reading them).
  const double rate_hz = c.nav.rate_hz;
  const double history_s = c.nav.history_s > 0 ? c.nav.history_s : 1.0;  // as SimulatedFlight
  const auto records =
      static_cast<std::uint64_t>(std::max(0.0, (history_s + duration - 1.5) * rate_hz));
  for (std::uint64_t i = 1; i < records; ++i) {
    if (!(u(rng) < rates.nav_corrupt)) continue;
    const double t = start - history_s + static_cast<double>(i) / rate_hz;
    bool in_outage = false;
    for (const auto& o : s.nav_outages) in_outage |= t >= o.from_utc_s && t < o.to_utc_s;
    if (!in_outage) s.plan.corrupt_nav_records.push_back(i);
  }
  // Disk full: windows of 1-30 write calls, at least 20 calls apart, ending before 90 % of the
  // captured lines (a lower bound of the calls the run makes) so the last spell is over
  // before the end.
  std::uniform_int_distribution<std::uint64_t> full_len(1, 30);
  const std::uint64_t calls_end = (c.lines - std::min(c.lines, s.plan.lost_frames)) * 9 / 10;
  for (std::uint64_t call = 5; call < calls_end; ++call) {
    if (!(u(rng) < rates.disk_full)) continue;
    const std::uint64_t n = std::min(full_len(rng), calls_end - call);
    s.sink_full.push_back({call, n});
    call += n + 20;
  }
  // Table events: between lines 5 and 85 % of the line, 3 lines apart; corrupt kinds in turn.
  std::uniform_int_distribution<int> corrupt_kind(1, 3);
  for (std::uint64_t k = 5; k < c.lines * 85 / 100; ++k) {
    const double x = u(rng);
    if (x < rates.lut_swap) {
      s.lut_events.push_back({k, 0});
      ++s.good_lut_events;
    } else if (x < rates.lut_swap + rates.lut_corrupt) {
      s.lut_events.push_back({k, corrupt_kind(rng)});
      ++s.corrupt_lut_events;
    } else {
      continue;
    }
    k += 2;
  }
  return s;
}

SimulatedResponse simulated_response(const rt::CorrectionTable& table, std::uint32_t pixels) {
  const std::uint32_t bands = table.bands();
  SimulatedResponse r;
  const std::size_t n = std::size_t{pixels} * bands;
  r.gain.resize(n);
  r.offset.resize(n);
  r.dead.assign(n, 0);
  std::vector<float> cold(n), hot(n);
  std::vector<double> l_cold(bands), l_hot(bands);
  const double t_top = std::min(table.bt.t_hi_K - 1.0, 400.0);
  for (std::uint32_t b = 0; b < bands; ++b) {
    l_cold[b] = radiance_for_temperature(table, b, 283.15);
    l_hot[b] = radiance_for_temperature(table, b, 323.15);
    const double l_top = radiance_for_temperature(table, b, t_top);
    // 1000 counts of dark level, full scale at the top temperature.
    const double g0 = l_top / 60000.0;
    for (std::uint32_t x = 0; x < pixels; ++x) {
      const std::size_t i = std::size_t{b} * pixels + x;
      const double g = g0 * (1.0 + 0.02 * std::sin(0.37 * x + 0.11 * b));
      const double o = -1000.0 * g * (1.0 + 0.05 * std::cos(0.23 * x));
      r.gain[i] = static_cast<float>(g);
      r.offset[i] = static_cast<float>(o);
      cold[i] = static_cast<float>((l_cold[b] - o) / g);
      hot[i] = static_cast<float>((l_hot[b] - o) / g);
    }
  }
  // Two dead detector elements: no response to the hot view.
  for (const auto& [b, x] : {std::pair<std::uint32_t, std::uint32_t>{7, 17}, {40, 200}}) {
    if (b >= bands || x >= pixels) continue;
    const std::size_t i = std::size_t{b} * pixels + x;
    r.dead[i] = 1;
    hot[i] = cold[i];
  }
  r.calibration = Calibration::from_two_views(pixels, bands, cold, hot, l_cold, l_hot);
  return r;
}

SceneSimulator::SceneSimulator(const LoadedLut& lut, const SimulatedResponse& response,
                               const SensorModel& sensor, const FakeNavSource& nav,
                               const FakeClock& clock, const SimulationConfig& config)
    : lut_(lut),
      response_(response),
      sensor_(sensor),
      nav_(nav),
      clock_(clock),
      config_(config),
      width_(sensor.pixels()),
      bands_(lut.table.bands()) {
  view_.resize(std::size_t{3} * width_);
  ls_.resize(bands_);
  eps_.resize(bands_);
  if (config_.precomputed_lines > 0) {
    const std::size_t line = std::size_t{width_} * bands_;
    cache_.resize(line * config_.precomputed_lines);
    for (std::uint32_t k = 0; k < config_.precomputed_lines; ++k)
      render_scene(k, cache_.data() + line * k, width_);
  }
}

double SceneSimulator::frame_utc_s(std::uint64_t frame) const {
  const std::int64_t mono = clock_.start_monotonic_ns() +
                            static_cast<std::int64_t>(frame + 1) * config_.frame_period_ns -
                            config_.trigger_lead_ns;
  return static_cast<double>(clock_.true_utc_ns_at(mono)) / 1e9;
}

double SceneSimulator::surface_temperature(std::uint64_t frame, std::uint32_t x) const {
  const double k = static_cast<double>(frame);
  return config_.surface_temperature_K +
         config_.temperature_amplitude_K * std::sin(0.061 * x + 0.3) * std::cos(0.017 * k);
}

void SceneSimulator::render(std::uint64_t frame, std::uint16_t* pixels, std::uint32_t stride) {
  if (!cache_.empty()) {
    const std::size_t line = std::size_t{width_} * bands_;
    const std::uint16_t* src = cache_.data() + line * (frame % config_.precomputed_lines);
    for (std::uint32_t b = 0; b < bands_; ++b)
      std::copy_n(src + std::size_t{b} * width_, width_, pixels + std::size_t{b} * stride);
  } else {
    render_scene(frame, pixels, stride);
  }
  if (std::binary_search(saturated_.begin(), saturated_.end(), frame)) {
    // A hot spot: three pixels saturate in every band.
    for (std::uint32_t b = 0; b < bands_; ++b)
      for (std::uint32_t x = 50; x < 53 && x < width_; ++x)
        pixels[std::size_t{b} * stride + x] = 0xFFFF;
  }
}

void SceneSimulator::render_scene(std::uint64_t frame, std::uint16_t* pixels,
                                  std::uint32_t stride) {
  const rt::CorrectionTable& t = lut_.table;
  const rt::Corrector& k = *lut_.corrector;
  const double utc = frame_utc_s(frame);
  const NavRecord n = nav_.truth(utc);
  const SunAngles sun = sun_angles(utc, n.lat_deg, n.lon_deg, n.height_m, config_.delta_t_s);
  const Vec3d wi = sensor_.to_surface({sun.east, sun.north, sun.up});
  sensor_.view_vectors({n.roll_deg, n.pitch_deg, n.yaw_deg}, view_.data());
  for (std::uint32_t x = 0; x < width_; ++x) {
    const rt::PixelGeometry g = rt::prepare_geometry(wi.data(), view_.data() + 3 * x);
    k.solar_radiance(g, lut_.material, ls_);
    k.emissivity(g, lut_.material, eps_);
    const double temp = surface_temperature(frame, x);
    for (std::uint32_t b = 0; b < bands_; ++b) {
      const double tau = t.atmosphere.value(b, rt::kColTransmission);
      const double path = t.atmosphere.value(b, rt::kColPathRadiance);
      const double down = t.atmosphere.value(b, rt::kColDownwelling);
      const double eps = static_cast<double>(eps_[b]);
      // eqs 2-3 forward: what the sensor sees.
      const double lp = tau * (static_cast<double>(ls_[b]) +
                               eps * radiance_for_temperature(t, b, temp) + (1.0 - eps) * down) +
                        path;
      const std::size_t i = std::size_t{b} * width_ + x;
      const double c =
          (lp - static_cast<double>(response_.offset[i])) / static_cast<double>(response_.gain[i]);
      const double counts = response_.dead[i] ? 1000.0 : std::clamp(std::round(c), 0.0, 65534.0);
      pixels[std::size_t{b} * stride + x] = static_cast<std::uint16_t>(counts);
    }
  }
}

SimulatedFlight::SimulatedFlight(const SimulationConfig& config, const std::string& lut_path,
                                 const std::string& out_dir, const std::string& material,
                                 std::vector<PpsOutage> pps_outages,
                                 std::vector<std::uint64_t> corrupt_nav_records)
    : config_(config), out_dir_(out_dir) {
  LutRequirements req;
  req.material = material;
  std::string message;
  // The scene is rendered from the first table, held apart from the pipeline's holder (whose
  // tables are retired and freed as others are swapped in). The sensor's bands are that
  // table's: later tables must match them, as on the board, where the band count is
  // configured, or a swap would change the layout of a line.
  scene_table_ = std::make_unique<LutHolder>(req);
  if (!scene_table_->load(lut_path, message)) {
    error_ = message;
    return;
  }
  req.bands = scene_table_->current()->table.bands();
  req.center_um = scene_table_->current()->table.center_um;
  holder_ = std::make_unique<LutHolder>(req);
  if (!holder_->load(lut_path, message)) {
    error_ = message;
    return;
  }
  const LoadedLut& lut = *scene_table_->current();
  if (config_.sensor.pixels == 0) config_.sensor.pixels = 384;
  const SimulationConfig& c = config_;
  const std::uint32_t bands = lut.table.bands();
  response_ = std::make_unique<SimulatedResponse>(simulated_response(lut.table, c.sensor.pixels));

  FakeNavConfig nav_config = c.nav;
  nav_config.corrupt_records = std::move(corrupt_nav_records);
  if (nav_config.history_s <= 0) nav_config.history_s = 1.0;
  clock_ = std::make_unique<FakeClock>(
      1000 * kNsPerSecond, static_cast<std::int64_t>(std::llround(c.nav.start_utc_s * 1e9)));
  nav_ = std::make_unique<FakeNavSource>(*clock_, nav_config);
  FakeSyncConfig sync_config;
  sync_config.first_trigger_ns = clock_->monotonic_ns() + c.frame_period_ns - c.trigger_lead_ns;
  sync_config.trigger_period_ns = c.frame_period_ns;
  sync_config.pps_outages = std::move(pps_outages);
  sync_config.pps_history_s = 2;  // the receiver was locked before the line began
  sync_config.missing_triggers = c.missing_triggers;
  sync_config.pps_jitter_ns = c.pps_jitter_ns;
  sync_ = std::make_unique<FakeSyncLines>(*clock_, sync_config);
  sensor_ = std::make_unique<SensorModel>(c.sensor);
  scene_ = std::make_unique<SceneSimulator>(lut, *response_, *sensor_, *nav_, *clock_, c);

  FakeV4l2Config dev_config;
  dev_config.width = c.sensor.pixels;
  dev_config.height = bands;
  dev_config.frame_period_ns = c.frame_period_ns;
  dev_config.frame_limit = c.lines;
  dev_config.sequence_mode = c.sequence_mode;
  dev_config.timestamp_soe = c.timestamp_soe;
  dev_config.soe_lead_ns = c.trigger_lead_ns;
  dev_config.monotonic_timestamps = c.driver_timestamps;
  SceneSimulator* scene = scene_.get();
  device_ = std::make_unique<FakeV4l2Device>(
      *clock_, dev_config,
      [scene](std::uint64_t k, std::uint16_t* p, std::uint32_t s) { scene->render(k, p, s); });
  V4l2Config v4l2;
  v4l2.device = "fake:/dev/video0";
  v4l2.width = c.sensor.pixels;
  v4l2.height = bands;
  v4l2.frame_period_ns = c.frame_period_ns;
  source_ = std::make_unique<V4l2FrameSource>(*device_, *clock_, v4l2);
  EnviSinkConfig sink_config;
  sink_config.directory = out_dir;
  sink_config.prefix = "sim";
  sink_config.sync_seconds = c.sync_seconds;
  sink_config.low_space_bytes = c.low_space_bytes;
  sink_config.io = c.file_io;
  sink_ = std::make_unique<EnviSink>(sink_config);
  // The calibration beside the products (named in every header), so that a replay of the raw
  // counts applies the very gains and offsets the board applied; an earlier recording's copy
  // is never replaced (place_calibration_copy).
  const std::string tmp = out_dir + "/.sim_calibration.tmp";
  try {
    std::filesystem::create_directories(out_dir);
    response_->calibration.write(tmp);
    calibration_name_ = place_calibration_copy(out_dir, "sim", tmp);
    std::filesystem::remove(tmp);
  } catch (const std::exception& e) { error_ = out_dir + "/sim_calibration.cal: " + e.what(); }
}

std::string place_calibration_copy(const std::string& dir, const std::string& prefix,
                                   const std::string& source) {
  const auto file_bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>((std::istreambuf_iterator<char>(in)),
                             std::istreambuf_iterator<char>());
  };
  const std::vector<char> bytes = file_bytes(source);
  for (int k = 0; k < 10000; ++k) {
    const std::string name =
        prefix + "_calibration" + (k == 0 ? std::string() : "_" + std::to_string(k)) + ".cal";
    const std::string path = dir + "/" + name;
    std::error_code ec;
    if (std::filesystem::exists(path, ec)) {
      if (std::filesystem::equivalent(source, path, ec) || file_bytes(path) == bytes) return name;
      continue;  // another calibration, named by an earlier recording: keep it
    }
    std::ofstream out(path, std::ios::binary);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    out.close();
    if (!out) throw std::runtime_error("cannot write " + path);
    return name;
  }
  throw std::runtime_error(dir + ": no free calibration copy name for " + prefix);
}

SimulatedFlight::~SimulatedFlight() = default;

PipelineConfig SimulatedFlight::pipeline_config(PipelineConfig pc) const {
  pc.sensor = config_.sensor;
  pc.delta_t_s = config_.delta_t_s;
  pc.expected_frames = config_.lines;
  pc.header_fields.emplace_back("calibration file", "{" + calibration_name_ + "}");
  pc.time.trigger_window_ns = config_.frame_period_ns / 4;
  pc.time.trigger_eof_delay_ns = config_.trigger_lead_ns;
  pc.time.trigger_soe_delay_ns = 0;
  pc.time.integration_ns = config_.integration_ns;
  pc.frame_period_ns = config_.frame_period_ns;
  FakeV4l2Device* device = device_.get();
  pc.end_of_input = [device] { return device->exhausted(); };
  return pc;
}

PipelineResult SimulatedFlight::run(PipelineConfig pc,
                                    const std::function<void(Pipeline&)>& configure) {
  if (!ok()) return PipelineResult{Status::kInvalid, error_, 0.0};
  pipeline_ = std::make_unique<Pipeline>(
      pipeline_config(std::move(pc)),
      PipelineDevices{*source_, sync_.get(), nav_.get(),
                      sink_override_ != nullptr ? *sink_override_ : *sink_, *clock_},
      response_->calibration, *holder_);
  if (configure) configure(*pipeline_);
  return pipeline_->run();
}

namespace {

// Offers `path` through the pipeline's reload request. Threaded: waits (bounded) for the
// control thread to act, so the event lands on the line being corrected; one thread: the
// control step runs before the next line.
void offer_table(Pipeline& pipeline, LutHolder& holder, const std::string& path, bool threaded) {
  const std::uint64_t before = holder.swaps() + holder.rejected();
  pipeline.request_lut_reload(path);
  if (!threaded) return;
  for (int i = 0; i < 1000 && holder.swaps() + holder.rejected() == before; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

std::vector<char> file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::vector<char>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_bytes(const std::string& path, const char* data, std::size_t n) {
  std::ofstream(path, std::ios::binary).write(data, static_cast<std::streamsize>(n));
}

}  // namespace

FaultedFlight::FaultedFlight(const SimulationConfig& config, const FaultRates& rates,
                             const std::string& lut_path, const std::string& out_dir,
                             const std::string& material, PipelineConfig pipeline, bool write_envi)
    : FaultedFlight(
          config,
          make_fault_schedule(config, rates, pipeline.dequeue_timeout, pipeline.watchdog_timeouts),
          lut_path, out_dir, material, pipeline, write_envi) {}

FaultedFlight::FaultedFlight(const SimulationConfig& config, FaultSchedule schedule,
                             const std::string& lut_path, const std::string& out_dir,
                             const std::string& material, PipelineConfig pipeline, bool write_envi)
    : config_(config),
      pipeline_config_(std::move(pipeline)),
      lut_path_(lut_path),
      out_dir_(out_dir),
      schedule_(std::move(schedule)) {
  SimulationConfig fc = config_;
  fc.nav.outages = schedule_.nav_outages;
  flight_ =
      std::make_unique<SimulatedFlight>(fc, lut_path, out_dir, material, schedule_.plan.pps_outages,
                                        schedule_.plan.corrupt_nav_records);
  if (!flight_->ok()) return;
  for (const ScriptedFault& f : schedule_.plan.frame_faults) flight_->device().script(f);
  flight_->scene().set_saturated_frames(schedule_.plan.saturated_frames);
  const std::uint32_t width = flight_->sensor().pixels();
  saturated_per_frame_ = width > 50 ? std::min<std::uint32_t>(3, width - 50) : 0;
  const Calibration& cal = flight_->response().calibration;
  bad_mask_.resize(std::size_t{cal.bands()} * cal.pixels());
  for (std::uint32_t b = 0; b < cal.bands(); ++b)
    for (std::uint32_t x = 0; x < cal.pixels(); ++x)
      bad_mask_[std::size_t{b} * cal.pixels() + x] = cal.bad(b, x);
  fake_sink_ =
      std::make_unique<FakeSink>(write_envi ? &flight_->sink() : nullptr, bad_mask_.data());
  for (const SinkFullWindow& w : schedule_.sink_full) fake_sink_->add_full_window(w);
  // The evidence lists of a short flight; a soak run keeps only the O(1) checks.
  const std::size_t keep = config_.lines <= 200'000 ? static_cast<std::size_t>(config_.lines) : 0;
  fake_sink_->reserve(keep, keep);
  flight_->use_sink(*fake_sink_);
  // The offered tables: a good copy, and the corrupt kinds of LutEvent.
  const std::vector<char> bytes = file_bytes(lut_path);
  lut_paths_ = {out_dir + "/.offered-good.lut", out_dir + "/.offered-flipped.lut",
                out_dir + "/.offered-truncated.lut", out_dir + "/.offered-empty.lut"};
  if (!schedule_.lut_events.empty()) {
    std::vector<char> flipped = bytes;
    if (flipped.size() > 200)
      flipped[flipped.size() / 2] = static_cast<char>(flipped[flipped.size() / 2] ^ 0x5A);
    write_bytes(lut_paths_[0], bytes.data(), bytes.size());
    write_bytes(lut_paths_[1], flipped.data(), flipped.size());
    write_bytes(lut_paths_[2], bytes.data(), bytes.size() / 2);
    write_bytes(lut_paths_[3], bytes.data(), 0);
  }
}

FaultedFlight::~FaultedFlight() {
  for (const std::string& p : lut_paths_) std::remove(p.c_str());
}

PipelineResult FaultedFlight::run() {
  if (!ok()) return PipelineResult{Status::kInvalid, error(), 0.0};
  PipelineConfig pc = pipeline_config_;
  Pipeline* self = nullptr;
  std::size_t next_event = 0;
  const bool threaded = pc.threaded;
  LutHolder& holder = flight_->holder();
  auto previous = pc.before_line;
  pc.before_line = [&, threaded, previous](std::uint64_t seq) {
    if (previous) previous(seq);
    // At most one table event per line, so each is its own swap or refusal marker.
    if (self == nullptr || next_event >= schedule_.lut_events.size() ||
        schedule_.lut_events[next_event].sequence > seq)
      return;
    const LutEvent& e = schedule_.lut_events[next_event++];
    offer_table(*self, holder, lut_paths_[static_cast<std::size_t>(e.corrupt)], threaded);
  };
  result_ = flight_->run(pc, [&](Pipeline& p) { self = &p; });
  return result_;
}

std::vector<std::string> FaultedFlight::check() const {
  std::vector<std::string> broken;
  auto expect_eq = [&](const char* what, std::uint64_t got, std::uint64_t want) {
    if (got != want)
      broken.push_back(std::string(what) + ": " + std::to_string(got) + ", expected " +
                       std::to_string(want));
  };
  if (!ok()) {
    broken.push_back("flight not built: " + error());
    return broken;
  }
  SimulatedFlight& flight = *flight_;
  const Pipeline* p = flight.pipeline();
  if (p == nullptr) {
    broken.push_back("not run");
    return broken;
  }
  if (result_.status != Status::kOk)
    broken.push_back(std::string("run status ") + status_name(result_.status) + ": " +
                     result_.message);
  const Counters& c = p->counters();
  const FakeSink& sink = *fake_sink_;
  const FaultPlan& plan = schedule_.plan;
  const std::uint64_t frames = config_.lines;
  auto n = [](const std::atomic<std::uint64_t>& a) { return a.load(std::memory_order_relaxed); };

  // Coverage.
  expect_eq("frames accounted (covered_until)", sink.covered_until(), frames);
  if (sink.holes() != 0)
    broken.push_back(std::to_string(sink.holes()) + " holes (" +
                     std::to_string(sink.hole_frames()) + " frames), first: " + sink.first_hole());
  expect_eq("duplicate or out-of-order lines", sink.duplicates(), 0);

  // Accounting.
  expect_eq("lines_captured + gap_lines", n(c.lines_captured) + n(c.gap_lines), frames);
  expect_eq("lines_written + lines_unwritten", n(c.lines_written) + n(c.lines_unwritten),
            n(c.lines_captured));
  expect_eq("lines_corrected", n(c.lines_corrected), n(c.lines_captured));
  expect_eq("lines the sink took", sink.lines_accepted(), n(c.lines_written));
  expect_eq("lines the sink refused", sink.failed_lines().size(), n(c.lines_unwritten));
  expect_eq("markers the sink took", sink.markers_accepted(), n(c.markers_written));
  expect_eq("write_errors", n(c.write_errors), sink.failed_lines().size() + sink.failed_markers());
  expect_eq("markers_lost", n(c.markers_lost), 0);
  expect_eq("gap_lines (frames lost in capture)", n(c.gap_lines), plan.lost_frames);
  expect_eq("gaps", n(c.gaps), plan.expected_gaps);
  // Timeouts and restarts: as the fake driver counted them, and never more than the schedule
  // gives when every poll starts at the last good frame (a line's navigation join, which waits
  // for the record after the line time, may start the poll later inside a stall).
  const FakeV4l2Device::Stats& dev = flight_->device().stats();
  expect_eq("timeouts (the driver's poll timeouts)", n(c.timeouts), dev.poll_timeouts);
  expect_eq("timeouts above the schedule's", n(c.timeouts) > plan.expected_timeouts, 0);
  expect_eq("stream_restarts (the driver's STREAMONs after the first)", n(c.stream_restarts),
            dev.streamon > 0 ? dev.streamon - 1 : 0);
  expect_eq("stream_restarts above the schedule's", n(c.stream_restarts) > plan.expected_restarts,
            0);
  expect_eq("corrupt_buffers", n(c.corrupt_buffers), plan.expected_corrupt);
  expect_eq("dqbuf_errors", n(c.dqbuf_errors), plan.expected_dqbuf_errors);
  expect_eq("sequence_errors", n(c.sequence_errors), 0);
  expect_eq(
      "saturated_samples", n(c.saturated_samples),
      plan.saturated_frames.size() * saturated_per_frame_ * flight.response().calibration.bands());
  expect_eq("nav_corrupt", n(c.nav_corrupt), plan.corrupt_nav_records.size());
  expect_eq("pps_lost", n(c.pps_lost), plan.pps_outages.size());
  expect_eq("pps_missed_seconds", n(c.pps_missed_seconds), schedule_.pps_missed_seconds);
  expect_eq("lut_swaps", flight_->holder().swaps(), schedule_.good_lut_events);
  expect_eq("lut_rejected", flight_->holder().rejected(), schedule_.corrupt_lut_events);
  expect_eq("lut_generation", flight_->holder().generation(), 1 + schedule_.good_lut_events);
  expect_eq("lines_not_pps_locked", n(c.lines_not_pps_locked), sink.offered_not_locked());
  expect_eq("lines_nav_degraded", n(c.lines_nav_degraded), sink.offered_nav_degraded());
  // The markers written say the same as the counters.
  std::uint64_t timeouts = 0, restarts = 0, capture_gap_frames = 0, write_gaps = 0, pps_lost = 0,
                pps_regained = 0, regained_seconds = 0, swaps = 0, refusals = 0;
  bool capture_gaps_whole = true;
  for (const Marker& m : sink.markers()) {
    switch (m.kind) {
      case MarkerKind::kGap:
        if (m.reasons & kGapWriteError)
          ++write_gaps;
        else
          capture_gap_frames += m.count;
        break;
      case MarkerKind::kTimeout: timeouts += m.count; break;
      case MarkerKind::kStreamRestart: restarts += m.count; break;
      case MarkerKind::kPpsLost: ++pps_lost; break;
      case MarkerKind::kPpsRegained:
        ++pps_regained;
        regained_seconds += m.count;
        break;
      case MarkerKind::kLutSwap: ++swaps; break;
      case MarkerKind::kLutRejected: ++refusals; break;
      case MarkerKind::kLowSpace: break;
    }
  }
  capture_gaps_whole =
      n(c.write_gaps) == 0;  // a write gap may take the place of a refused gap marker
  expect_eq("write-gap markers", write_gaps, n(c.write_gaps));
  if (capture_gaps_whole) expect_eq("frames in gap markers", capture_gap_frames, n(c.gap_lines));
  expect_eq("timeout markers (sum of counts)", timeouts, n(c.timeouts));
  expect_eq("stream-restart markers (sum of counts)", restarts, n(c.stream_restarts));
  expect_eq("pps_lost markers", pps_lost, n(c.pps_lost));
  expect_eq("pps_regained markers", pps_regained, plan.pps_outages.size());
  expect_eq("seconds in pps_regained markers", regained_seconds, schedule_.pps_missed_seconds);
  expect_eq("lut_swap markers", swaps, flight_->holder().swaps());
  expect_eq("lut_rejected markers", refusals, flight_->holder().rejected());

  // Masking.
  if (sink.masked_violations() != 0)
    broken.push_back(
        std::to_string(sink.masked_violations()) +
        " product samples computed from a masked input; first: " + sink.first_violation());
  std::uint64_t stale_unflagged = 0;
  std::uint32_t generation = 0;
  for (const FakeSinkLine& l : sink.lines()) {
    stale_unflagged += l.nav_stale_flag_missing;
    if (l.lut_generation < generation)
      broken.push_back("line " + std::to_string(l.sequence) + ": table generation went back to " +
                       std::to_string(l.lut_generation));
    generation = std::max(generation, l.lut_generation);
  }
  expect_eq("stale-nav pixels without the flag", stale_unflagged, 0);

  // Bounds.
  if (p->queue_high_water() > p->queue_capacity())
    broken.push_back("a queue held " + std::to_string(p->queue_high_water()) + " slots, capacity " +
                     std::to_string(p->queue_capacity()));
  if (p->log_lines().size() > 201) broken.push_back("log above its bound");
  expect_eq("evidence overflow", sink.overflow(), 0);
  return broken;
}

SimulationResult run_simulation(const SimulationConfig& config, const std::string& lut_path,
                                const std::string& out_dir, PipelineConfig pc,
                                const std::string& material) {
  SimulationResult result;
  result.plan = make_fault_plan(config, pc.dequeue_timeout);
  const FaultPlan& plan = result.plan;
  SimulatedFlight flight(config, lut_path, out_dir, material, plan.pps_outages,
                         plan.corrupt_nav_records);
  if (!flight.ok()) {
    result.pipeline.status = Status::kInvalid;
    result.pipeline.message = flight.error();
    std::string escaped;
    for (const char ch : flight.error()) {
      if (ch == '"' || ch == '\\') escaped += '\\';
      escaped += ch;
    }
    result.json = "{\"status\":\"invalid\",\"error\":\"" + escaped + "\"}";
    return result;
  }
  for (const ScriptedFault& f : plan.frame_faults) flight.device().script(f);
  flight.scene().set_saturated_frames(plan.saturated_frames);
  const SimulationConfig& c = flight.config();
  pc.header_fields.emplace_back("simulation", "{brdf-sensor --simulate, seed " +
                                                  std::to_string(c.seed) + ", fault rate " +
                                                  std::to_string(c.fault_rate) + "}");

  // The table events of a faulty run: a reload at one third, a corrupt table at two thirds.
  const std::string corrupt_path = out_dir + "/.offered-corrupt.lut";
  const bool table_events = c.fault_rate > 0 && c.lines >= 30;
  if (table_events) {
    std::vector<char> bytes = file_bytes(lut_path);
    if (bytes.size() > 200)
      bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x5A);
    write_bytes(corrupt_path, bytes.data(), bytes.size());
  }
  LutHolder& holder = flight.holder();
  Pipeline* self = nullptr;
  const bool threaded = pc.threaded;
  std::uint64_t swap_at = c.lines / 3, corrupt_at = 2 * c.lines / 3;
  pc.before_line = [&, table_events, threaded](std::uint64_t seq) {
    if (!table_events || self == nullptr) return;
    if (seq >= swap_at) {
      swap_at = ~std::uint64_t{0};
      offer_table(*self, holder, lut_path, threaded);
    } else if (seq >= corrupt_at) {
      corrupt_at = ~std::uint64_t{0};
      offer_table(*self, holder, corrupt_path, threaded);
    }
  };
  result.pipeline = flight.run(pc, [&](Pipeline& p) { self = &p; });
  if (table_events) std::remove(corrupt_path.c_str());
  const std::vector<std::string> lines = flight.pipeline()->log_lines();
  result.log.insert(result.log.end(), lines.begin(), lines.end());
  std::string json = flight.pipeline()->summary_json(result.pipeline);
  char extra[512];
  std::snprintf(extra, sizeof extra,
                ",\"simulated_lines\":%llu,\"fault_rate\":%g,\"seed\":%llu,"
                "\"scripted_lost_frames\":%llu,\"scripted_gaps\":%llu,\"scripted_timeouts\":%llu}",
                static_cast<unsigned long long>(c.lines), c.fault_rate,
                static_cast<unsigned long long>(c.seed),
                static_cast<unsigned long long>(plan.lost_frames),
                static_cast<unsigned long long>(plan.expected_gaps),
                static_cast<unsigned long long>(plan.expected_timeouts));
  json.pop_back();
  result.json = json + extra;
  return result;
}

}  // namespace brdf::fw
