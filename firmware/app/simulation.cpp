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

FaultPlan make_fault_plan(const SimulationConfig& c, std::chrono::milliseconds dequeue_timeout) {
  FaultPlan plan;
  if (!(c.fault_rate > 0) || c.lines < 8) return plan;
  std::mt19937_64 rng(c.seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  std::uniform_int_distribution<int> kind(0, 6), drop_count(1, 3);
  const std::int64_t timeout_ns = static_cast<std::int64_t>(dequeue_timeout.count()) * kNsPerMillisecond;
  const auto stall = static_cast<std::uint32_t>(timeout_ns / c.frame_period_ns + 2);
  for (std::uint64_t k = 1; k + 3 < c.lines; ++k) {
    if (!(u(rng) < c.fault_rate)) continue;
    ScriptedFault f;
    f.frame = k;
    switch (kind(rng)) {
      case 0: f.fault = FrameFault::kDrop; f.count = static_cast<std::uint32_t>(drop_count(rng)); break;
      case 1: f.fault = FrameFault::kStall; f.count = stall; break;
      case 2: f.fault = FrameFault::kDqbufError; break;
      case 3: f.fault = FrameFault::kErrorFlag; break;
      case 4: f.fault = FrameFault::kShortBuffer; break;
      case 5: f.fault = FrameFault::kInterruptPoll; break;
      default: plan.saturated_frames.push_back(k); continue;
    }
    if (k + f.count + 3 >= c.lines) continue;  // keep the last frames clean
    switch (f.fault) {
      case FrameFault::kDrop: plan.lost_frames += f.count; ++plan.expected_gaps; break;
      case FrameFault::kStall: {
        plan.lost_frames += f.count;
        ++plan.expected_gaps;
        // The last good frame came one period before frame k; the next arrives count + 1
        // periods after it: every full timeout in that interval expires once.
        const std::int64_t wait = static_cast<std::int64_t>(f.count + 1) * c.frame_period_ns;
        plan.expected_timeouts += static_cast<std::uint64_t>((wait + timeout_ns - 1) / timeout_ns - 1);
        break;
      }
      case FrameFault::kDqbufError: ++plan.lost_frames; ++plan.expected_gaps; ++plan.expected_dqbuf_errors; break;
      case FrameFault::kErrorFlag:
      case FrameFault::kShortBuffer: ++plan.lost_frames; ++plan.expected_gaps; ++plan.expected_corrupt; break;
      default: break;
    }
    plan.frame_faults.push_back(f);
    k += f.count;  // at least one good frame between faults: each loss is its own gap
  }
  const double start = c.nav.start_utc_s;
  const double duration = static_cast<double>(c.lines) * static_cast<double>(c.frame_period_ns) / 1e9;
  if (duration > 8.0) {
    const auto s0 = static_cast<std::int64_t>(std::floor(start)) + 3;
    plan.pps_outages.push_back({s0, s0 + 3});
  }
  const auto records = static_cast<std::uint64_t>(duration * c.nav.rate_hz);
  for (std::uint64_t i = 1; i < records; ++i)
    if (u(rng) < c.fault_rate) plan.corrupt_nav_records.push_back(i);
  return plan;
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
    : lut_(lut), response_(response), sensor_(sensor), nav_(nav), clock_(clock), config_(config),
      width_(sensor.pixels()), bands_(lut.table.bands()) {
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
      for (std::uint32_t x = 50; x < 53 && x < width_; ++x) pixels[std::size_t{b} * stride + x] = 0xFFFF;
  }
}

void SceneSimulator::render_scene(std::uint64_t frame, std::uint16_t* pixels, std::uint32_t stride) {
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
      const double lp =
          tau * (static_cast<double>(ls_[b]) + eps * radiance_for_temperature(t, b, temp) + (1.0 - eps) * down) + path;
      const std::size_t i = std::size_t{b} * width_ + x;
      const double c = (lp - static_cast<double>(response_.offset[i])) / static_cast<double>(response_.gain[i]);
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
  holder_ = std::make_unique<LutHolder>(req);
  std::string message;
  if (!holder_->load(lut_path, message)) {
    error_ = message;
    return;
  }
  const LoadedLut& lut = *holder_->current();
  if (config_.sensor.pixels == 0) config_.sensor.pixels = 384;
  const SimulationConfig& c = config_;
  const std::uint32_t bands = lut.table.bands();
  response_ = std::make_unique<SimulatedResponse>(simulated_response(lut.table, c.sensor.pixels));

  FakeNavConfig nav_config = c.nav;
  nav_config.corrupt_records = std::move(corrupt_nav_records);
  if (nav_config.history_s <= 0) nav_config.history_s = 1.0;
  clock_ = std::make_unique<FakeClock>(1000 * kNsPerSecond,
                                       static_cast<std::int64_t>(std::llround(c.nav.start_utc_s * 1e9)));
  nav_ = std::make_unique<FakeNavSource>(*clock_, nav_config);
  FakeSyncConfig sync_config;
  sync_config.first_trigger_ns = clock_->monotonic_ns() + c.frame_period_ns - c.trigger_lead_ns;
  sync_config.trigger_period_ns = c.frame_period_ns;
  sync_config.pps_outages = std::move(pps_outages);
  sync_config.pps_history_s = 2;  // the receiver was locked before the line began
  sync_ = std::make_unique<FakeSyncLines>(*clock_, sync_config);
  sensor_ = std::make_unique<SensorModel>(c.sensor);
  scene_ = std::make_unique<SceneSimulator>(lut, *response_, *sensor_, *nav_, *clock_, c);

  FakeV4l2Config dev_config;
  dev_config.width = c.sensor.pixels;
  dev_config.height = bands;
  dev_config.frame_period_ns = c.frame_period_ns;
  dev_config.frame_limit = c.lines;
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
  sink_ = std::make_unique<EnviSink>(sink_config);
  // The calibration beside the products (named in every header), so that a replay of the raw
  // counts applies the very gains and offsets the board applied.
  try {
    std::filesystem::create_directories(out_dir);
    response_->calibration.write(out_dir + "/sim_calibration.cal");
  } catch (const std::exception& e) {
    error_ = out_dir + "/sim_calibration.cal: " + e.what();
  }
}

SimulatedFlight::~SimulatedFlight() = default;

PipelineConfig SimulatedFlight::pipeline_config(PipelineConfig pc) const {
  pc.sensor = config_.sensor;
  pc.delta_t_s = config_.delta_t_s;
  pc.expected_frames = config_.lines;
  pc.header_fields.emplace_back("calibration file", "{sim_calibration.cal}");
  pc.time.trigger_window_ns = 2 * config_.frame_period_ns;
  FakeV4l2Device* device = device_.get();
  pc.end_of_input = [device] { return device->exhausted(); };
  return pc;
}

PipelineResult SimulatedFlight::run(PipelineConfig pc, const std::function<void(Pipeline&)>& configure) {
  if (!ok()) return PipelineResult{Status::kInvalid, error_, 0.0};
  pipeline_ = std::make_unique<Pipeline>(pipeline_config(std::move(pc)),
                                         PipelineDevices{*source_, sync_.get(), nav_.get(), *sink_, *clock_},
                                         response_->calibration, *holder_);
  if (configure) configure(*pipeline_);
  return pipeline_->run();
}

SimulationResult run_simulation(const SimulationConfig& config, const std::string& lut_path,
                                const std::string& out_dir, PipelineConfig pc,
                                const std::string& material) {
  SimulationResult result;
  result.plan = make_fault_plan(config, pc.dequeue_timeout);
  const FaultPlan& plan = result.plan;
  SimulatedFlight flight(config, lut_path, out_dir, material, plan.pps_outages, plan.corrupt_nav_records);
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
  pc.header_fields.emplace_back("simulation", "{brdf-sensor --simulate, seed " + std::to_string(c.seed) +
                                                  ", fault rate " + std::to_string(c.fault_rate) + "}");

  // The table events of a faulty run: a reload at one third, a corrupt table at two thirds.
  const std::string corrupt_path = out_dir + "/.offered-corrupt.lut";
  const bool table_events = c.fault_rate > 0 && c.lines >= 30;
  if (table_events) {
    std::ifstream in(lut_path, std::ios::binary);
    std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (bytes.size() > 200) bytes[bytes.size() / 2] = static_cast<char>(bytes[bytes.size() / 2] ^ 0x5A);
    std::ofstream(corrupt_path, std::ios::binary).write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  LutHolder& holder = flight.holder();
  Pipeline* self = nullptr;
  const bool threaded = pc.threaded;
  std::uint64_t swap_at = c.lines / 3, corrupt_at = 2 * c.lines / 3;
  pc.before_line = [&, table_events, threaded](std::uint64_t seq) {
    if (!table_events || self == nullptr) return;
    auto request = [&](const std::string& path, auto done) {
      self->request_lut_reload(path);
      // Threaded: wait (bounded) for the control thread to act, so the event lands on this
      // line; one thread: the control step runs before the next line.
      if (!threaded) return;
      for (int i = 0; i < 1000 && !done(); ++i) std::this_thread::sleep_for(std::chrono::milliseconds(1));
    };
    if (seq >= swap_at) {
      swap_at = ~std::uint64_t{0};
      const std::uint64_t before = holder.swaps();
      request(lut_path, [&] { return holder.swaps() > before; });
    } else if (seq >= corrupt_at) {
      corrupt_at = ~std::uint64_t{0};
      const std::uint64_t before = holder.rejected();
      request(corrupt_path, [&] { return holder.rejected() > before; });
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
