#pragma once
// `brdf-sensor --simulate`: the whole program on the fake drivers.
//
// The simulated flight: FakeNavSource flies a straight line (fake_nav config); FakeSyncLines
// gives one PPS edge per UTC second and one trigger edge per frame, trigger_lead_ns before the
// frame's buffer timestamp; FakeV4l2Device delivers one frame per frame period, rendered by
// SceneSimulator from the table itself (the forward model of eqs 2-3 the kernel inverts):
//   L_p,b = tau_b (L_S,b + eps_b L_B,b(T) + (1 - eps_b) L_down,b) + L_path,b
// with L_S and eps from the table's solar and emissivity terms at the pixel's true geometry,
// L_B from the table's brightness-temperature nodes, and T a smooth surface temperature field;
// counts = round((L_p - offset) / gain) of the sensor's true response, which the calibration
// recovers from two simulated blackbody views (283.15 K and 323.15 K).
//
// Faults at rate R (per frame, seeded): dropped frames, stalls longer than the dequeue timeout,
// EIO from DQBUF, V4L2_BUF_FLAG_ERROR, short buffers, EINTR, saturated pixels; plus, when R > 0,
// one 3 s PPS outage, malformed navigation records at rate R, a table reload (a swap) at one
// third of the line and a corrupt table offered at two thirds (refused; the old one stays).
#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "firmware/drivers/clock.h"
#include "firmware/drivers/envi_sink.h"
#include "firmware/drivers/fake_sink.h"
#include "firmware/drivers/fake_sync_lines.h"
#include "firmware/drivers/fake_v4l2_device.h"
#include "firmware/drivers/nav_transports.h"
#include "firmware/drivers/v4l2_frame_source.h"
#include "firmware/geometry/sensor_model.h"
#include "firmware/pipeline/calibration.h"
#include "firmware/pipeline/lut_holder.h"
#include "firmware/pipeline/pipeline.h"

namespace brdf::fw {

struct SimulationConfig {
  std::uint64_t lines = 1000;
  double fault_rate = 0.0;
  std::uint64_t seed = 1;
  std::int64_t frame_period_ns = 10'000'000;
  std::int64_t trigger_lead_ns = 1'000'000;
  std::uint32_t bands = 0;  // 0: the table's
  double surface_temperature_K = 300.0;
  double temperature_amplitude_K = 10.0;
  // 0: every frame rendered from the scene; K > 0: K lines rendered once and repeated (the
  // benchmark's capture fake costs a copy, not a forward model).
  std::uint32_t precomputed_lines = 0;
  FakeNavConfig nav;
  SensorModelConfig sensor;
  double delta_t_s = -1.0;
  // Driver habits of the fake capture device and the trigger line (tests of the witnesses):
  // how the buffer's sequence is counted, end-of-frame or start-of-exposure stamps (an SOE
  // stamp is the trigger edge itself: soe_lead_ns = trigger_lead_ns), trigger edges missing,
  // and the integration time (the line time is its middle).
  SequenceMode sequence_mode = SequenceMode::kCounter;
  bool timestamp_soe = false;
  bool driver_timestamps = true;
  std::vector<std::int64_t> missing_triggers;
  std::int64_t integration_ns = 0;
  std::int64_t pps_jitter_ns = 0;  // FakeSyncConfig::pps_jitter_ns
  // The recording (EnviSinkConfig): sync cadence, low-space alarm, file layer (nullptr: POSIX).
  double sync_seconds = 1.0;
  std::uint64_t low_space_bytes = std::uint64_t{512} << 20;
  FileIo* file_io = nullptr;
};

// Copies the calibration file `source` beside the products as PREFIX_calibration.cal, or, when
// that name holds another calibration (an earlier recording's), PREFIX_calibration_K.cal for the
// first free K; the copy of an identical file is reused. Returns the name (no directory).
// Throws std::runtime_error when it cannot write.
std::string place_calibration_copy(const std::string& dir, const std::string& prefix,
                                   const std::string& source);

// What the fault script will make the pipeline see (the simulation's own bookkeeping).
struct FaultPlan {
  std::vector<ScriptedFault> frame_faults;
  std::vector<std::uint64_t> saturated_frames;  // frames with saturated pixels
  std::vector<PpsOutage> pps_outages;
  std::vector<std::uint64_t> corrupt_nav_records;
  std::uint64_t lost_frames = 0;    // frames that never reach the output
  std::uint64_t expected_gaps = 0;  // maximal runs of lost frames
  std::uint64_t expected_timeouts = 0;
  std::uint64_t expected_corrupt = 0;
  std::uint64_t expected_dqbuf_errors = 0;
  std::uint64_t expected_restarts = 0;  // watchdog restarts (long stalls only)
};

// Draws the faults for `lines` frames at `rate` (none on the first and last two frames, so the
// stream's first frame anchors the sequence and the last ones close the run).
FaultPlan make_fault_plan(const SimulationConfig& config,
                          std::chrono::milliseconds dequeue_timeout);

// Fault injection (tests/firmware/test_fault_injection.cpp) and the soak run (soak.h): every
// fault kind the firmware must survive, each at its own rate, drawn from one seed.
struct FaultRates {
  double frame = 0;        // per frame: the kinds of make_fault_plan (drop, stall, EIO, error
                           // flag, short buffer, EINTR, saturated pixels), uniformly
  double long_stall = 0;   // per frame: the sensor silent long enough to trip the watchdog
  double pps_outage = 0;   // per simulated second: the PPS stops for 2-4 s
  double nav_outage = 0;   // per simulated second: no nav records for 0.2-2.5 s
  double nav_corrupt = 0;  // per nav record: garbled
  double disk_full = 0;    // per sink write call: the disk is full for 1-30 write calls
  double lut_swap = 0;     // per line: a good table offered (swapped in between lines)
  double lut_corrupt = 0;  // per line: a corrupt table offered (refused; the old one stays)
  // All of them at once, scaled from one rate r (the frame rate).
  static FaultRates all(double r);
};

struct LutEvent {
  std::uint64_t sequence = 0;  // offered before the first line at or after this frame
  int corrupt = 0;             // 0 good; 1 a flipped byte, 2 truncated, 3 empty file
};

struct FaultSchedule {
  FaultPlan plan;  // frame faults, saturated frames, PPS outages, corrupt nav records
  std::vector<FakeNavConfig::Outage> nav_outages;
  std::vector<SinkFullWindow> sink_full;
  std::vector<LutEvent> lut_events;
  std::uint64_t pps_missed_seconds = 0;
  std::uint64_t good_lut_events = 0, corrupt_lut_events = 0;
};

// Faults drawn for `config.lines` frames (config.seed; config.fault_rate is ignored). The
// kinds are spaced so that each one's expected count is exact: frame faults as
// make_fault_plan, PPS outages 3 s apart and clear of the line's ends, nav records corrupted
// only outside nav outages and where the run still reads them, table events 3 lines apart and
// disk-full windows over before 90 % of the captured lines (so every count is settled at the end).
FaultSchedule make_fault_schedule(const SimulationConfig& config, const FaultRates& rates,
                                  std::chrono::milliseconds dequeue_timeout, int watchdog_timeouts);

// The sensor's true response (per pixel-band gain and offset with a fixed pattern, elements
// (band 7, pixel 17) and (band 40, pixel 200) dead) and the calibration the two-view method
// derives from it.
struct SimulatedResponse {
  std::vector<float> gain, offset;  // true, band-major
  std::vector<std::uint8_t> dead;
  Calibration calibration;
};
SimulatedResponse simulated_response(const rt::CorrectionTable& table, std::uint32_t pixels);

class SceneSimulator {
 public:
  SceneSimulator(const LoadedLut& lut, const SimulatedResponse& response, const SensorModel& sensor,
                 const FakeNavSource& nav, const FakeClock& clock, const SimulationConfig& config);
  // FrameGenerator for FakeV4l2Device.
  void render(std::uint64_t frame, std::uint16_t* pixels, std::uint32_t stride_px);
  // The scene's surface temperature at (frame, pixel).
  double surface_temperature(std::uint64_t frame, std::uint32_t x) const;
  // True UTC of a frame's exposure.
  double frame_utc_s(std::uint64_t frame) const;
  void set_saturated_frames(std::vector<std::uint64_t> frames) { saturated_ = std::move(frames); }

 private:
  void render_scene(std::uint64_t frame, std::uint16_t* pixels, std::uint32_t stride_px);

  const LoadedLut& lut_;
  const SimulatedResponse& response_;
  const SensorModel& sensor_;
  const FakeNavSource& nav_;
  const FakeClock& clock_;
  SimulationConfig config_;
  std::uint32_t width_, bands_;
  std::vector<double> view_;
  std::vector<float> ls_, eps_;
  std::vector<std::uint16_t> cache_;  // precomputed lines
  std::vector<std::uint64_t> saturated_;
};

// The simulated devices of one flight line, wired as the real program wires the real ones.
// Tests script faults on the devices before run(); run_simulation() below adds the random plan.
class SimulatedFlight {
 public:
  SimulatedFlight(const SimulationConfig& config, const std::string& lut_path,
                  const std::string& out_dir, const std::string& material,
                  std::vector<PpsOutage> pps_outages = {},
                  std::vector<std::uint64_t> corrupt_nav_records = {});
  ~SimulatedFlight();

  bool ok() const { return error_.empty(); }
  const std::string& error() const { return error_; }

  // The pipeline settings this flight needs (sensor model, expected frames, end of input),
  // on top of `base`.
  PipelineConfig pipeline_config(PipelineConfig base) const;
  // Builds the pipeline, runs it to the end of the line; `configure` may adjust the pipeline
  // (hooks that need it) before it runs.
  PipelineResult run(PipelineConfig config, const std::function<void(Pipeline&)>& configure = {});
  // The pipeline writes to `sink` instead of the flight's EnviSink (a FakeSink that forwards
  // to sink(), or to nothing). Before run().
  void use_sink(Sink& sink) { sink_override_ = &sink; }

  const SimulationConfig& config() const { return config_; }
  LutHolder& holder() { return *holder_; }
  FakeClock& clock() { return *clock_; }
  FakeV4l2Device& device() { return *device_; }
  FakeSyncLines& sync() { return *sync_; }
  FakeNavSource& nav() { return *nav_; }
  SceneSimulator& scene() { return *scene_; }
  EnviSink& sink() { return *sink_; }
  const SimulatedResponse& response() const { return *response_; }
  const SensorModel& sensor() const { return *sensor_; }
  Pipeline* pipeline() { return pipeline_.get(); }

 private:
  SimulationConfig config_;
  std::string out_dir_;
  std::string error_;
  std::unique_ptr<LutHolder> scene_table_;  // the table the scene is rendered from
  std::unique_ptr<LutHolder> holder_;
  std::unique_ptr<SimulatedResponse> response_;
  std::unique_ptr<FakeClock> clock_;
  std::unique_ptr<FakeNavSource> nav_;
  std::unique_ptr<FakeSyncLines> sync_;
  std::unique_ptr<SensorModel> sensor_;
  std::unique_ptr<SceneSimulator> scene_;
  std::unique_ptr<FakeV4l2Device> device_;
  std::unique_ptr<V4l2FrameSource> source_;
  std::unique_ptr<EnviSink> sink_;
  std::unique_ptr<Pipeline> pipeline_;
  Sink* sink_override_ = nullptr;
  std::string calibration_name_ = "sim_calibration.cal";
};

// A simulated flight under a FaultSchedule: the schedule's faults scripted on the fakes, the
// pipeline writing through a FakeSink (disk-full windows; the evidence of check()), and the
// table events offered through the pipeline's reload request as the operator would.
class FaultedFlight {
 public:
  // write_envi: the FakeSink forwards to the flight's EnviSink in out_dir (else it only checks).
  FaultedFlight(const SimulationConfig& config, const FaultRates& rates,
                const std::string& lut_path, const std::string& out_dir,
                const std::string& material, PipelineConfig pipeline, bool write_envi = true);
  // The same under a given schedule (soak.h: hand-placed schedules whose faults overlap, which
  // make_fault_schedule keeps apart); check() holds the counters to what it lists.
  FaultedFlight(const SimulationConfig& config, FaultSchedule schedule, const std::string& lut_path,
                const std::string& out_dir, const std::string& material, PipelineConfig pipeline,
                bool write_envi = true);
  ~FaultedFlight();

  bool ok() const { return flight_ != nullptr && flight_->ok(); }
  std::string error() const { return flight_ != nullptr ? flight_->error() : error_; }
  PipelineResult run();
  // The invariants after run(): empty when all hold, else one sentence per broken one.
  //  coverage     every frame 0..lines-1 is a written line or inside a written gap marker, once;
  //  accounting   captured + gap frames = frames; captured = written + refused by the sink;
  //               the sink saw what the counters say; per fault kind the counter equals what
  //               the schedule injected (timeouts, corrupt buffers, DQBUF errors, restarts,
  //               gaps, saturated samples, corrupt nav records, PPS losses and missed seconds,
  //               table swaps and refusals) and the markers written say the same;
  //  masking      no product sample from a saturated count or a bad element holds a number,
  //               every stale-nav line is flagged, table generations never go back;
  //  bounds       no queue above its capacity, the log and the evidence within their bounds.
  std::vector<std::string> check() const;

  const FaultSchedule& schedule() const { return schedule_; }
  SimulatedFlight& flight() { return *flight_; }
  const FakeSink& sink() const { return *fake_sink_; }
  FakeSink& sink() { return *fake_sink_; }
  const PipelineResult& result() const { return result_; }

 private:
  SimulationConfig config_;
  PipelineConfig pipeline_config_;
  std::string lut_path_, out_dir_, error_;
  FaultSchedule schedule_;
  std::unique_ptr<SimulatedFlight> flight_;
  std::unique_ptr<FakeSink> fake_sink_;
  std::vector<std::string> lut_paths_;  // offered tables: [0] good copy, [1..3] corrupt kinds
  PipelineResult result_;
  std::uint32_t saturated_per_frame_ = 0;
  std::vector<std::uint8_t> bad_mask_;
};

struct SimulationResult {
  PipelineResult pipeline;
  std::string json;  // the summary object printed at exit
  FaultPlan plan;
  std::vector<std::string> log;
};

// Runs a simulated flight line with the random fault plan of `config` through the real pipeline
// code and writes the products to out_dir.
SimulationResult run_simulation(const SimulationConfig& config, const std::string& lut_path,
                                const std::string& out_dir, PipelineConfig pipeline,
                                const std::string& material);

}  // namespace brdf::fw
