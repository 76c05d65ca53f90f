#pragma once
// The on-board pipeline:
//
//   capture ──queue──> correct ──queue──> output
//   FrameSource        calibrate          Sink (ENVI BIL, rotated)
//   SyncLines (PPS,    geometry per pixel
//     trigger) -> time sun (ephemeris)
//   NavSource -> nav   lut/runtime kernel
//
// Slots: a fixed pool of line buffers allocated at construction travels free -> capture ->
// correct -> output -> free through bounded queues; no stage allocates per line. Capture takes
// a free slot before it dequeues a frame, so when correction falls behind the device's own
// buffers absorb the burst and anything lost beyond them shows as a gap in the frame sequence.
//
// Nothing is lost silently: every missing frame range becomes a gap marker written in order
// with the lines (sink.h), with the reasons seen since the last good frame (driver drop,
// corrupt buffer, DQBUF error, timeout, restart); timeouts, PPS loss and recovery, table swaps
// and refusals are markers too, and everything is counted (health.h).
//
// A sink that refuses a write (disk full) loses nothing silently either: a refused line opens
// a write gap, and the first marker the sink takes again is a gap marker (reason
// kGapWriteError) over every frame from the first unwritten one to the last; a refused gap
// marker widens it. Other refused markers wait in a ring of 16 and are written, in order,
// when the sink takes writes again (markers_lost counts those the full ring had to drop).
//
// Watchdog: watchdog_timeouts consecutive dequeue timeouts, or watchdog_errors consecutive
// DQBUF failures, restart the stream (FrameSource::restart()).
//
// Stop: request_stop() (async-signal-safe: one atomic store) makes capture stop taking frames;
// the slots in flight are corrected and written, the sink is closed (final headers) and run()
// returns. The control loop of run() prints a status report once a second and performs table
// reloads requested with request_lut_reload(), off the hot path.
//
// threaded = false runs capture, correction and output one after the other in the calling
// thread (one core; deterministic to the line, used by the benchmark and exact tests).
#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "firmware/drivers/clock.h"
#include "firmware/drivers/frame_source.h"
#include "firmware/drivers/nav_source.h"
#include "firmware/drivers/sink.h"
#include "firmware/drivers/sync_lines.h"
#include "firmware/geometry/sensor_model.h"
#include "firmware/pipeline/calibration.h"
#include "firmware/pipeline/health.h"
#include "firmware/pipeline/lut_holder.h"
#include "firmware/pipeline/nav_interpolator.h"
#include "firmware/pipeline/time_keeper.h"

namespace brdf::line {
class LineCorrector;
}  // namespace brdf::line

namespace brdf::fw {

// Products, in the order the sink writes them (bit i = product i).
enum Product : std::uint32_t {
  kProductRaw = 0,          // counts as received (uint16)
  kProductRadiance,         // calibrated at-sensor radiance: the kernel's input (float32)
  kProductEmission,         // surface-leaving emission L_e (float32)
  kProductTemperature,      // surface temperature per band (float32, K)
  kProductGlint,            // glint fraction tau L_S / L_p per band (float32)
  kProductGlintMask,        // 1 where the table's glint threshold is exceeded (uint8)
  kProductLambertianDelta,  // T(Lambertian treatment) - T(BRDF) per band (float32, K)
  kProductFlags,            // pixel flags (uint32, pixel_flags.h)
  kProductGeometry,         // w_i and w_s in the surface frame (float64, 6 bands)
  kProductCount,
};
const char* product_name(Product p);
// Parses "all" or a comma-separated list of product names into a mask; 0 on an unknown name
// (which is copied to `bad`).
std::uint32_t parse_products(const std::string& list, std::string& bad);
inline constexpr std::uint32_t kAllProducts = (1u << kProductCount) - 1;

struct PipelineConfig {
  std::uint32_t slots = 8;
  std::int64_t frame_period_ns = 10'000'000;  // nominal line period
  std::chrono::milliseconds dequeue_timeout{100};
  int watchdog_timeouts = 5;
  int watchdog_errors = 3;
  bool threaded = true;
  std::uint64_t max_lines = 0;        // stop after this many captured lines (0: no limit)
  std::uint64_t expected_frames = 0;  // frames the source will deliver in all (0: unknown);
                                      // missing ones at the end become a final gap marker
  std::uint32_t products = kAllProducts;
  // Navigation join (correction stage, Pipeline::join_nav):
  double nav_rate_hz = 100.0;               // the INS's record rate: sizes the record ring (0.5 s)
  double nav_max_latency_s = 0.05;          // the record after a line time is waited for until
                                            // line time + one record period + this (monotonic)
  double nav_extrapolation_limit_s = 0.01;  // extrapolated further: kFwNavExtrapolated
  double nav_max_extrapolation_s = 0.1;     // further still: stale (kFwNavStale)
  double nav_max_gap_s = 0.0;  // no interpolation across a wider gap (0: 4 record periods)
  double delta_t_s = -1.0;     // TT - UT1 for the ephemeris (< 0: built-in)
  TimeKeeperConfig time;
  SensorModelConfig sensor;
  std::FILE* status_stream = nullptr;  // one JSON status line per second (nullptr: none)
  std::FILE* log_stream = nullptr;     // every logged message as it happens (nullptr: kept only)
  std::chrono::milliseconds status_period{1000};
  std::vector<std::pair<std::string, std::string>> header_fields;
  // Simulation and tests:
  std::function<bool()> end_of_input;                       // capture stops when it returns true
  std::function<void(std::uint64_t sequence)> before_line;  // correction thread, before a line
};

struct PipelineDevices {
  FrameSource& frames;
  SyncLines* sync = nullptr;  // optional
  NavSource* nav = nullptr;   // optional (no nav: lines are flagged)
  Sink& sink;
  Clock& clock;
};

struct PipelineResult {
  Status status = Status::kOk;  // kOk, or the device failure that stopped the run
  std::string message;
  double elapsed_s = 0;
};

class Pipeline {
 public:
  Pipeline(PipelineConfig config, PipelineDevices devices, const Calibration& calibration,
           LutHolder& lut);
  ~Pipeline();
  Pipeline(const Pipeline&) = delete;
  Pipeline& operator=(const Pipeline&) = delete;

  // Starts the source, runs until stopped or the input ends, drains and closes the sink.
  PipelineResult run();

  // Thread-safe and async-signal-safe.
  void request_stop() { stop_.store(true, std::memory_order_release); }
  bool stop_requested() const { return stop_.load(std::memory_order_acquire); }
  // Thread-safe: the control loop loads `path` (empty: the path in use) off the hot path.
  void request_lut_reload(const std::string& path = {});
  // Async-signal-safe form (SIGHUP): reload the path in use.
  void request_lut_reload_from_signal() { reload_signal_.store(true, std::memory_order_release); }

  const Counters& counters() const { return counters_; }
  const LatencyHistogram& latency() const { return latency_; }
  const TimeKeeper& time_keeper() const { return time_; }
  // The most slots any queue between the stages has held, and what each can hold.
  std::size_t queue_high_water() const;
  std::size_t queue_capacity() const;
  // Every message the pipeline logged (table loads, device errors), for tests and the report.
  std::vector<std::string> log_lines() const;
  // The final report: counters and percentiles as one JSON object (no trailing newline).
  std::string summary_json(const PipelineResult& result) const;
  // The status line printed once a second.
  std::string status_json(double window_p50_ms, double window_p99_ms, double cpu_percent) const;

  struct Slot;

 private:
  enum class CaptureOutcome { kLine, kNothing, kEnd, kFatal };

  struct FrameNumber {
    std::uint64_t sequence = 0;
    std::uint32_t witnesses = 0;  // kGapTimestampWitness / kGapTriggerWitness when they won
    bool matched = false;         // paired with a trigger edge
    bool unmatched = false;       // edges exist but none inside the pairing window (flagged)
    std::int64_t line_ns = 0;     // middle of the integration, CLOCK_MONOTONIC
  };
  bool number_frame(const Frame& f, FrameNumber& out);
  CaptureOutcome capture_one(Slot& slot);
  void correct(Slot& slot);
  void output(Slot& slot);
  void add_marker(Slot& slot, const Marker& m);
  bool write_marker(const Marker& m);
  void widen_write_gap(std::uint64_t first, std::uint64_t last, std::uint32_t reasons);
  void take_sink_events(std::uint64_t sequence, double t_utc_s);
  void finish_output();
  void flush_write_gap(double t_utc_s);
  void flush_pending(Slot& slot);
  bool finish_capture(Slot& slot);
  void control_tick(std::int64_t& next_status_ns, LatencyHistogram::Snapshot& last,
                    std::int64_t& last_cpu_ns, std::int64_t& last_wall_ns);
  void log(const char* fmt, ...) __attribute__((format(printf, 2, 3)));
  void capture_thread();
  void correct_thread();
  void output_thread();
  void drain_sync();
  void read_nav_until(double t_utc_s, std::int64_t deadline_ns);
  void join_nav(Slot& slot);
  void correct_line(Slot& slot);

  PipelineConfig config_;
  PipelineDevices dev_;
  const Calibration& calibration_;
  LutHolder& lut_;
  SensorModel sensor_;
  TimeKeeper time_;
  NavInterpolator nav_;
  std::uint32_t width_ = 0, bands_ = 0;

  std::vector<std::unique_ptr<Slot>> slots_;
  struct Queues;
  std::unique_ptr<Queues> queues_;

  std::atomic<bool> stop_{false};
  std::atomic<bool> reload_signal_{false};
  std::atomic<bool> capture_done_{false};
  std::atomic<bool> output_done_{false};  // the control loop runs until the output is done
  Status fatal_ = Status::kOk;
  std::string fatal_message_;

  // Capture state.
  bool have_expected_ = false;
  std::uint64_t next_sequence_ = 0;
  std::uint32_t pending_reasons_ = 0;
  std::uint64_t explained_losses_ = 0;
  int consecutive_timeouts_ = 0;
  int consecutive_errors_ = 0;
  Marker pending_[8];
  std::uint32_t pending_count_ = 0;
  std::uint64_t last_good_sequence_ = 0;
  TimeQuality last_quality_ = TimeQuality::kFreeRun;
  bool pps_was_locked_ = false;
  std::uint64_t missed_seconds_seen_ = 0;
  bool have_frame_ = false;  // the witnesses' state at the last good frame
  std::uint64_t last_counter_ = 0;
  std::int64_t last_timestamp_ns_ = 0;
  bool last_from_driver_ = false;
  bool last_matched_ = false;
  std::uint64_t last_edge_index_ = 0;
  bool starved_ = false;  // capture is waiting for a free slot
  std::int64_t starved_since_ns_ = 0;
  double last_t_utc_s_ = 0;

  // Correction state (one thread).
  bool nav_ended_ = false;
  std::uint32_t last_generation_ = 0;
  std::uint64_t last_rejected_ = 0;
  // The per-line correction (lut/line, shared with the host replay) and the line's view vectors.
  std::unique_ptr<line::LineCorrector> line_;
  std::vector<double> view_;
  // The lines of products not written (Slot), shared by every slot.
  std::vector<float> shared_float_[5];
  std::vector<std::uint8_t> shared_mask_;
  std::vector<double> shared_geometry_;

  // Output state.
  std::vector<const void*> product_data_;
  bool write_gap_open_ = false;
  std::uint64_t write_gap_first_ = 0, write_gap_last_ = 0;
  std::uint32_t write_gap_reasons_ = 0;
  Marker retry_[16];
  std::uint32_t retry_count_ = 0;

  Counters counters_;
  LatencyHistogram latency_;
  CalibrationStats cal_stats_;

  mutable std::mutex control_mutex_;
  std::string reload_path_;
  bool reload_requested_ = false;
  std::vector<std::string> log_;
  unsigned long thread_handles_[3] = {0, 0, 0};
};

}  // namespace brdf::fw
