#include "firmware/pipeline/pipeline.h"

#include <algorithm>
#include <cmath>
#include <cstdarg>
#include <cstring>
#include <limits>
#include <thread>

#include "firmware/geometry/solar_ephemeris.h"
#include "firmware/pipeline/bounded_queue.h"
#include "firmware/pipeline/pixel_flags.h"
#include "firmware/version.h"
#include "lut/line/line_correction.h"

namespace brdf::fw {

namespace {

constexpr std::size_t kMaxLogLines = 200;
constexpr auto kQueueWait = std::chrono::milliseconds(20);

struct ProductInfo {
  const char* name;
  const char* description;
  const char* units;
  EnviType type;
};

constexpr ProductInfo kProducts[kProductCount] = {
    {"raw", "raw counts", "counts", EnviType::kU16},
    {"radiance", "calibrated at-sensor radiance (correction input)", "W m-2 sr-1 um-1",
     EnviType::kF32},
    {"emission", "surface-leaving emission", "W m-2 sr-1 um-1", EnviType::kF32},
    {"temperature", "surface temperature per band", "K", EnviType::kF32},
    {"glint", "solar glint fraction per band", "1", EnviType::kF32},
    {"glint_mask", "glint mask (1 = glint above the table threshold)", "1", EnviType::kU8},
    {"lambertian_delta", "temperature of the Lambertian treatment minus BRDF-corrected", "K",
     EnviType::kF32},
    {"flags", "pixel flags (see docs/firmware.md)", "bits", EnviType::kU32},
    {"geometry", "sun and view unit vectors in the surface frame", "1", EnviType::kF64},
};

}  // namespace

const char* product_name(Product p) { return p < kProductCount ? kProducts[p].name : "unknown"; }

std::uint32_t parse_products(const std::string& list, std::string& bad) {
  if (list == "all") return kAllProducts;
  std::uint32_t mask = 0;
  std::size_t start = 0;
  while (start <= list.size()) {
    const std::size_t comma = std::min(list.find(',', start), list.size());
    const std::string name = list.substr(start, comma - start);
    bool found = false;
    for (std::uint32_t p = 0; p < kProductCount; ++p) {
      if (name == kProducts[p].name) {
        mask |= 1u << p;
        found = true;
      }
    }
    if (!found) {
      bad = name;
      return 0;
    }
    start = comma + 1;
  }
  return mask;
}

struct Pipeline::Slot {
  LineRecord record;
  bool has_line = false;
  std::int64_t captured_steady_ns = 0;
  Marker markers[8];
  std::uint32_t marker_count = 0;
  std::vector<std::uint16_t> counts;
  std::vector<std::uint32_t> flags;  // the flags product as written (uint32)
  std::uint32_t board_flags = 0;     // line flags of the capture and nav join (bits 13, 14)
  // The other products: the slot's own storage when the product is written, else the
  // correction stage's one shared line (only that stage touches them, one line at a time), so
  // a slot holds only what waits for the disk.
  std::vector<float> own_float[5];
  std::vector<std::uint8_t> own_mask;
  std::vector<double> own_geometry;
  float* radiance = nullptr;
  float* emission = nullptr;
  float* temperature = nullptr;
  float* glint = nullptr;
  float* delta = nullptr;
  std::uint8_t* glint_mask = nullptr;
  double* geometry = nullptr;  // 6 bands x width: wi_x, wi_y, wi_z, ws_x, ws_y, ws_z
};

namespace {
// The record ring holds this much of the INS's records: reading stops at the first record after
// the line time, so it needs only the bracketing pair and what a burst delivers at once.
constexpr double kNavHistory_s = 0.5;
// Records read for one line at most (a file that starts long before the lines is consumed
// over several lines instead of stalling one).
constexpr int kMaxNavReadsPerLine = 4096;

double nav_max_gap_s(const PipelineConfig& c) {
  return c.nav_max_gap_s > 0 ? c.nav_max_gap_s : 4.0 / c.nav_rate_hz;
}
}  // namespace

struct Pipeline::Queues {
  explicit Queues(std::size_t n) : free(n), work(n + 1), out(n + 1) {}
  BoundedQueue<Slot*> free, work, out;
};

Pipeline::Pipeline(PipelineConfig config, PipelineDevices devices, const Calibration& calibration,
                   LutHolder& lut)
    : config_(std::move(config)),
      dev_(devices),
      calibration_(calibration),
      lut_(lut),
      sensor_(config_.sensor),
      time_(dev_.clock, config_.time),
      nav_(nav_ring_capacity(config_.nav_rate_hz, kNavHistory_s), config_.nav_max_extrapolation_s,
           nav_max_gap_s(config_)) {
  width_ = calibration_.pixels();
  bands_ = calibration_.bands();
  if (sensor_.pixels() != width_)
    throw std::invalid_argument("pipeline: the sensor model has " +
                                std::to_string(sensor_.pixels()) + " pixels, the calibration " +
                                std::to_string(width_));
  if (config_.slots < 2) config_.slots = 2;
  const std::size_t n = std::size_t{width_} * bands_;
  const auto written = [&](Product p) { return (config_.products & (1u << p)) != 0; };
  const Product float_products[5] = {kProductRadiance, kProductEmission, kProductTemperature,
                                     kProductGlint, kProductLambertianDelta};
  for (int k = 0; k < 5; ++k)
    if (!written(float_products[k])) shared_float_[k].resize(n);
  if (!written(kProductGlintMask)) shared_mask_.resize(width_);
  if (!written(kProductGeometry)) shared_geometry_.resize(std::size_t{6} * width_);
  for (std::uint32_t i = 0; i < config_.slots; ++i) {
    auto s = std::make_unique<Slot>();
    s->counts.resize(n);
    s->flags.resize(width_);
    float* floats[5] = {};
    for (int k = 0; k < 5; ++k) {
      if (written(float_products[k])) s->own_float[k].resize(n);
      floats[k] = written(float_products[k]) ? s->own_float[k].data() : shared_float_[k].data();
    }
    s->radiance = floats[0];
    s->emission = floats[1];
    s->temperature = floats[2];
    s->glint = floats[3];
    s->delta = floats[4];
    if (written(kProductGlintMask)) s->own_mask.resize(width_);
    s->glint_mask = written(kProductGlintMask) ? s->own_mask.data() : shared_mask_.data();
    if (written(kProductGeometry)) s->own_geometry.resize(std::size_t{6} * width_);
    s->geometry = written(kProductGeometry) ? s->own_geometry.data() : shared_geometry_.data();
    slots_.push_back(std::move(s));
  }
  queues_ = std::make_unique<Queues>(slots_.size());
  line_ = std::make_unique<line::LineCorrector>(width_, bands_);
  view_.resize(std::size_t{3} * width_);
  product_data_.reserve(kProductCount);
  log_.reserve(kMaxLogLines + 1);
}

Pipeline::~Pipeline() = default;

void Pipeline::log(const char* fmt, ...) {
  char text[512];
  va_list args;
  va_start(args, fmt);
  std::vsnprintf(text, sizeof text, fmt, args);
  va_end(args);
  if (config_.log_stream != nullptr) std::fprintf(config_.log_stream, "brdf-sensor: %s\n", text);
  std::lock_guard<std::mutex> lock(control_mutex_);
  if (log_.size() < kMaxLogLines)
    log_.emplace_back(text);
  else if (log_.size() == kMaxLogLines)
    log_.emplace_back("(further messages only counted)");
}

std::vector<std::string> Pipeline::log_lines() const {
  std::lock_guard<std::mutex> lock(control_mutex_);
  return log_;
}

void Pipeline::request_lut_reload(const std::string& path) {
  std::lock_guard<std::mutex> lock(control_mutex_);
  reload_path_ = path;
  reload_requested_ = true;
}

void Pipeline::add_marker(Slot& slot, const Marker& m) {
  if (slot.marker_count < std::size(slot.markers)) slot.markers[slot.marker_count++] = m;
}

// Pending markers of the capture stage: timeouts and restarts aggregate into one marker each.
void Pipeline::flush_pending(Slot& slot) {
  for (std::uint32_t i = 0; i < pending_count_; ++i) add_marker(slot, pending_[i]);
  pending_count_ = 0;
}

namespace {
void pend(Marker* pending, std::uint32_t& count, std::size_t capacity, MarkerKind kind,
          std::uint64_t first, double t) {
  for (std::uint32_t i = 0; i < count; ++i) {
    if (pending[i].kind == kind) {
      ++pending[i].count;
      return;
    }
  }
  if (count < capacity) pending[count++] = Marker{kind, first, first, 1, 0, t};
}
}  // namespace

void Pipeline::drain_sync() {
  if (dev_.sync == nullptr) return;
  SyncEvent e;
  for (int i = 0; i < 64; ++i) {
    const Status s = dev_.sync->wait_event(std::chrono::nanoseconds{0}, e);
    if (s == Status::kTimeout) return;
    if (s != Status::kOk) {
      counters_.gpio_errors.fetch_add(1, std::memory_order_relaxed);
      log("gpio: %s (%s)", dev_.sync->last_error(), status_name(s));
      return;
    }
    time_.on_event(e);
  }
}

// Reads records until the first one after t_utc_s, waiting for it until deadline_ns on the
// monotonic clock (the source's read blocks; a fake moves its clock), then gives up: the line
// is extrapolated or stale. Corrupt records are skipped and counted.
void Pipeline::read_nav_until(double t_utc_s, std::int64_t deadline_ns) {
  if (dev_.nav == nullptr || nav_ended_) return;
  NavRecord r;
  bool waited = false;  // looked once and found nothing: then reads block for the time left
  for (int i = 0; i < kMaxNavReadsPerLine; ++i) {
    if (nav_.size() > 0 && nav_.latest_time() > t_utc_s) return;
    const std::int64_t left_ns = deadline_ns - dev_.clock.monotonic_ns();
    const std::chrono::milliseconds wait{waited && left_ns > 0 ? (left_ns + 999'999) / 1'000'000
                                                               : 0};
    const Status s = dev_.nav->read(wait, r);
    if (s == Status::kOk) {
      counters_.nav_records.fetch_add(1, std::memory_order_relaxed);
      if (!nav_.push(r)) counters_.nav_rejected.fetch_add(1, std::memory_order_relaxed);
    } else if (s == Status::kCorrupt) {
      counters_.nav_corrupt.fetch_add(1, std::memory_order_relaxed);
      log("nav: %s", dev_.nav->last_error());
    } else if (s == Status::kEndOfStream) {
      nav_ended_ = true;
      log("nav: end of input after %llu records",
          static_cast<unsigned long long>(counters_.nav_records.load()));
      return;
    } else if (s == Status::kTimeout || s == Status::kWouldBlock) {
      if (dev_.clock.monotonic_ns() >= deadline_ns) {
        counters_.nav_wait_timeouts.fetch_add(1, std::memory_order_relaxed);
        return;
      }
      if (!waited) counters_.nav_waits.fetch_add(1, std::memory_order_relaxed);
      waited = true;
    } else {
      log("nav: %s", dev_.nav->last_error());
      return;
    }
  }
}

// The line's pose, joined in the correction stage: the records up to the first one after the
// line time (waited for at most one record period + nav_max_latency_s after the line time),
// interpolated at the line time. Extrapolated beyond nav_extrapolation_limit_s: flagged
// (kFwNavExtrapolated); stale or absent: flagged kFwNavStale by the correction.
void Pipeline::join_nav(Slot& slot) {
  LineRecord& r = slot.record;
  const double wait_s = 1.0 / config_.nav_rate_hz + config_.nav_max_latency_s;
  read_nav_until(r.t_utc_s, r.monotonic_ns + static_cast<std::int64_t>(std::llround(wait_s * 1e9)));
  const NavSample nav = nav_.at(r.t_utc_s);
  if (nav.quality == NavQuality::kStale || nav.quality == NavQuality::kNone)
    counters_.lines_nav_degraded.fetch_add(1, std::memory_order_relaxed);
  if (nav.quality == NavQuality::kExtrapolated &&
      nav.beyond_last_s > config_.nav_extrapolation_limit_s) {
    slot.board_flags |= kFwNavExtrapolated;
    counters_.lines_nav_extrapolated.fetch_add(1, std::memory_order_relaxed);
  }
  r.nav_quality = nav.quality;
  r.lat_deg = nav.lat_deg;
  r.lon_deg = nav.lon_deg;
  r.height_m = nav.height_m;
  r.roll_deg = static_cast<float>(nav.roll_deg);
  r.pitch_deg = static_cast<float>(nav.pitch_deg);
  r.yaw_deg = static_cast<float>(nav.yaw_deg);
}

// The correction stage of one slot: the nav join, then the per-line correction (which carries the
// join's and the capture's line flags onto every pixel).
void Pipeline::correct_line(Slot& slot) {
  if (!slot.has_line) return;
  join_nav(slot);
  correct(slot);
}

Pipeline::CaptureOutcome Pipeline::capture_one(Slot& slot) {
  slot.has_line = false;
  slot.marker_count = 0;
  if (stop_requested()) return CaptureOutcome::kEnd;
  if (config_.max_lines != 0 &&
      counters_.lines_captured.load(std::memory_order_relaxed) >= config_.max_lines)
    return CaptureOutcome::kEnd;
  if (config_.end_of_input && config_.end_of_input()) return CaptureOutcome::kEnd;

  Frame f;
  const Status s = dev_.frames.dequeue(config_.dequeue_timeout, f);
  auto restart = [&](const char* why) {
    counters_.stream_restarts.fetch_add(1, std::memory_order_relaxed);
    pend(pending_, pending_count_, std::size(pending_), MarkerKind::kStreamRestart,
         last_good_sequence_, last_t_utc_s_);
    pending_reasons_ |= kGapRestart;
    consecutive_timeouts_ = consecutive_errors_ = 0;
    log("capture: restarting the stream after %s", why);
    const Status r = dev_.frames.restart();
    if (r != Status::kOk) {
      fatal_ = r;
      fatal_message_ = dev_.frames.last_error();
      return false;
    }
    return true;
  };
  switch (s) {
    case Status::kOk: break;
    case Status::kTimeout:
      counters_.timeouts.fetch_add(1, std::memory_order_relaxed);
      pend(pending_, pending_count_, std::size(pending_), MarkerKind::kTimeout, last_good_sequence_,
           last_t_utc_s_);
      pending_reasons_ |= kGapTimeout;
      drain_sync();
      if (++consecutive_timeouts_ >= config_.watchdog_timeouts && !restart("consecutive timeouts"))
        return CaptureOutcome::kFatal;
      return CaptureOutcome::kNothing;
    case Status::kCorrupt:
      counters_.corrupt_buffers.fetch_add(1, std::memory_order_relaxed);
      pending_reasons_ |= kGapCorrupt;
      ++explained_losses_;
      log("capture: %s", dev_.frames.last_error());
      return CaptureOutcome::kNothing;
    case Status::kIoError:
      counters_.dqbuf_errors.fetch_add(1, std::memory_order_relaxed);
      pending_reasons_ |= kGapIoError;
      ++explained_losses_;
      log("capture: %s", dev_.frames.last_error());
      if (++consecutive_errors_ >= config_.watchdog_errors && !restart("consecutive DQBUF errors"))
        return CaptureOutcome::kFatal;
      return CaptureOutcome::kNothing;
    case Status::kInterrupted:
    case Status::kWouldBlock: return CaptureOutcome::kNothing;
    default:
      fatal_ = s;
      fatal_message_ = dev_.frames.last_error();
      log("capture: stopping: %s", fatal_message_.c_str());
      return CaptureOutcome::kFatal;
  }
  consecutive_timeouts_ = consecutive_errors_ = 0;

  // Numbering from every witness (the counter, the buffer timestamps, the trigger edges).
  drain_sync();
  FrameNumber num;
  if (!number_frame(f, num)) {
    counters_.sequence_errors.fetch_add(1, std::memory_order_relaxed);
    log("capture: frame %llu after frame %llu with no time between: a duplicate, dropped",
        static_cast<unsigned long long>(f.sequence),
        static_cast<unsigned long long>(last_counter_));
    dev_.frames.requeue(f);
    return CaptureOutcome::kNothing;
  }

  // Copy out of the device buffer and give it back at once.
  for (std::uint32_t b = 0; b < bands_; ++b)
    std::memcpy(slot.counts.data() + std::size_t{b} * width_,
                f.pixels + std::size_t{b} * f.stride_px,
                std::size_t{width_} * sizeof(std::uint16_t));
  if (const Status r = dev_.frames.requeue(f); r != Status::kOk) {
    counters_.dqbuf_errors.fetch_add(1, std::memory_order_relaxed);
    log("capture: %s", dev_.frames.last_error());
  }

  const std::int64_t exposure_ns = num.line_ns;
  const bool matched = num.matched;
  const TimeStamp ts = time_.stamp(exposure_ns);

  // Markers, in stream order: timeouts and restarts, then the gap they explain.
  flush_pending(slot);
  for (std::uint32_t i = 0; i < slot.marker_count; ++i) slot.markers[i].t_utc_s = ts.t_utc_s;
  if (num.sequence > next_sequence_) {
    const std::uint64_t missing = num.sequence - next_sequence_;
    std::uint32_t reasons = pending_reasons_ | num.witnesses;
    if (missing > explained_losses_) reasons |= kGapDriverDrop;
    add_marker(slot, Marker{MarkerKind::kGap, next_sequence_, num.sequence - 1, missing, reasons,
                            ts.t_utc_s});
    counters_.gaps.fetch_add(1, std::memory_order_relaxed);
    counters_.gap_lines.fetch_add(missing, std::memory_order_relaxed);
  }
  const bool locked = ts.quality == TimeQuality::kPpsLocked;
  if (pps_was_locked_ && !locked) {
    counters_.pps_lost.fetch_add(1, std::memory_order_relaxed);
    add_marker(slot, Marker{MarkerKind::kPpsLost, num.sequence, num.sequence, 0, 0, ts.t_utc_s});
    log("time: PPS lock lost at frame %llu (%s)", static_cast<unsigned long long>(num.sequence),
        time_quality_name(ts.quality));
  } else if (!pps_was_locked_ && locked && counters_.pps_lost.load() > 0) {
    const std::uint64_t missed = time_.pps_missed_seconds() - missed_seconds_seen_;
    add_marker(slot,
               Marker{MarkerKind::kPpsRegained, num.sequence, num.sequence, missed, 0, ts.t_utc_s});
    log("time: PPS lock regained at frame %llu after %llu missed seconds",
        static_cast<unsigned long long>(num.sequence), static_cast<unsigned long long>(missed));
  }
  if (locked) missed_seconds_seen_ = time_.pps_missed_seconds();
  counters_.pps_missed_seconds.store(time_.pps_missed_seconds(), std::memory_order_relaxed);
  pps_was_locked_ = locked;
  if (!locked) counters_.lines_not_pps_locked.fetch_add(1, std::memory_order_relaxed);

  LineRecord& r = slot.record;
  r = LineRecord{};
  r.sequence = num.sequence;
  r.monotonic_ns = exposure_ns;
  r.t_utc_s = ts.t_utc_s;
  r.time_quality = ts.quality;
  r.drift_ppm = ts.drift_ppm;
  r.since_pps_s = ts.since_pps_s;
  r.trigger_matched = matched;
  r.nav_quality = NavQuality::kNone;  // joined in the correction stage (join_nav)
  slot.board_flags = num.unmatched ? kFwTriggerUnmatched : 0u;
  slot.has_line = true;
  slot.captured_steady_ns = steady_ns();

  next_sequence_ = num.sequence + 1;
  last_good_sequence_ = num.sequence;
  last_t_utc_s_ = ts.t_utc_s;
  pending_reasons_ = 0;
  explained_losses_ = 0;
  counters_.lines_captured.fetch_add(1, std::memory_order_relaxed);
  return CaptureOutcome::kLine;
}

bool Pipeline::finish_capture(Slot& slot) {
  slot.has_line = false;
  slot.marker_count = 0;
  flush_pending(slot);
  for (std::uint32_t i = 0; i < slot.marker_count; ++i) slot.markers[i].t_utc_s = last_t_utc_s_;
  if (config_.expected_frames > next_sequence_ && fatal_ == Status::kOk && !stop_requested()) {
    const std::uint64_t missing = config_.expected_frames - next_sequence_;
    std::uint32_t reasons = pending_reasons_ | kGapUnknownEnd;
    if (missing > explained_losses_) reasons |= kGapDriverDrop;
    add_marker(slot, Marker{MarkerKind::kGap, next_sequence_, config_.expected_frames - 1, missing,
                            reasons, last_t_utc_s_});
    counters_.gaps.fetch_add(1, std::memory_order_relaxed);
    counters_.gap_lines.fetch_add(missing, std::memory_order_relaxed);
  }
  dev_.frames.stop();
  if (dev_.sync != nullptr) dev_.sync->set_healthy(false);
  return slot.marker_count > 0;
}

// The frame's number from three witnesses of how many frames passed since the last good one:
// the driver's counter (f.sequence, unwrapped and re-based by the source), the buffer
// timestamps at the nominal period (only when the driver stamped them), and the trigger edges
// paired with frames by count (TimeKeeper::match_trigger). The largest wins: a counter that is
// stuck at one value or counts only delivered buffers cannot hide a drop; the gap says which
// witness saw it. No step at all (same counter, no time, no edge): a duplicate.
bool Pipeline::number_frame(const Frame& f, FrameNumber& out) {
  const std::int64_t delay =
      f.timestamp_soe ? config_.time.trigger_soe_delay_ns : config_.time.trigger_eof_delay_ns;
  const std::int64_t expected_edge_ns = f.timestamp_ns - delay;
  const TriggerMatch tm = time_.match_trigger(expected_edge_ns);
  out = FrameNumber{};
  out.matched = tm.matched;
  out.line_ns = (tm.matched ? tm.edge_ns : expected_edge_ns) + config_.time.integration_ns / 2;
  out.unmatched = dev_.sync != nullptr && time_.trigger_edges() > 0 && !tm.matched;
  if (out.unmatched) counters_.lines_trigger_unmatched.fetch_add(1, std::memory_order_relaxed);
  std::uint64_t step = 1, by_counter = 0, by_time = 0, by_trigger = 0;
  if (have_frame_) {
    by_counter = f.sequence > last_counter_ ? f.sequence - last_counter_ : 0;
    if (f.timestamp_from_driver && last_from_driver_ && config_.frame_period_ns > 0 &&
        f.timestamp_ns > last_timestamp_ns_)
      by_time = static_cast<std::uint64_t>(
          std::llround(static_cast<double>(f.timestamp_ns - last_timestamp_ns_) /
                       static_cast<double>(config_.frame_period_ns)));
    if (tm.matched && last_matched_) by_trigger = tm.edge_index - last_edge_index_;
    step = std::max({by_counter, by_time, by_trigger});
    if (step == 0) return false;
    if (by_counter < step) {
      counters_.sequence_disagreements.fetch_add(1, std::memory_order_relaxed);
      if (by_counter == 0) counters_.sequence_stuck.fetch_add(1, std::memory_order_relaxed);
      if (by_time == step) out.witnesses |= kGapTimestampWitness;
      if (by_trigger == step) out.witnesses |= kGapTriggerWitness;
    }
  }
  if (tm.matched && tm.edges_skipped > 0)
    counters_.trigger_edges_unpaired.fetch_add(tm.edges_skipped, std::memory_order_relaxed);
  out.sequence = have_frame_ ? last_good_sequence_ + step : f.sequence;
  have_frame_ = true;
  last_counter_ = f.sequence;
  last_timestamp_ns_ = f.timestamp_ns;
  last_from_driver_ = f.timestamp_from_driver;
  last_matched_ = tm.matched;
  if (tm.matched) last_edge_index_ = tm.edge_index;
  return true;
}

void Pipeline::correct(Slot& slot) {
  if (!slot.has_line) return;
  if (config_.before_line) config_.before_line(slot.record.sequence);
  const LoadedLut* lut = lut_.acquire();
  // Table changes are recorded on the first line that sees them.
  if (lut->generation != last_generation_) {
    if (last_generation_ != 0)
      add_marker(slot, Marker{MarkerKind::kLutSwap, slot.record.sequence, slot.record.sequence,
                              lut->generation, 0, slot.record.t_utc_s});
    last_generation_ = lut->generation;
  }
  const std::uint64_t rejected = lut_.rejected();
  if (rejected != last_rejected_) {
    add_marker(slot, Marker{MarkerKind::kLutRejected, slot.record.sequence, slot.record.sequence,
                            lut->generation, 0, slot.record.t_utc_s});
    last_rejected_ = rejected;
  }

  LineRecord& rec = slot.record;
  std::uint32_t line_flags = 0;
  if (rec.nav_quality == NavQuality::kStale || rec.nav_quality == NavQuality::kNone)
    line_flags |= kFwNavStale;
  if (rec.time_quality != TimeQuality::kPpsLocked) line_flags |= kFwTimeNotLocked;
  std::fill(slot.flags.begin(), slot.flags.end(), line_flags);

  CalibrationStats stats;
  calibration_.apply(slot.counts.data(), slot.radiance, slot.flags.data(), stats);
  counters_.saturated_samples.fetch_add(stats.saturated_samples, std::memory_order_relaxed);
  counters_.bad_pixel_samples.fetch_add(stats.bad_samples, std::memory_order_relaxed);

  const SunAngles sun =
      sun_angles(rec.t_utc_s, rec.lat_deg, rec.lon_deg, rec.height_m, config_.delta_t_s);
  rec.sun_zenith_deg = static_cast<float>(sun.zenith_deg);
  rec.sun_azimuth_deg = static_cast<float>(sun.azimuth_deg);
  const Vec3d wi = sensor_.to_surface({sun.east, sun.north, sun.up});
  sensor_.view_vectors({rec.roll_deg, rec.pitch_deg, rec.yaw_deg}, view_.data());

  const std::uint32_t material = lut->material;
  const std::size_t w = width_, n = std::size_t{width_} * bands_;
  line::LineInputs in;
  in.radiance_W_m2_sr_um = std::span<const float>(slot.radiance, n);
  in.layout = line::Layout::kBandInterleaved;
  in.wi = wi.data();
  in.wi_per_pixel = false;
  in.ws = view_.data();
  in.material = std::span<const std::uint32_t>(&material, 1);
  in.line_flags = slot.board_flags;  // the nav join's and the capture's (bits 13, 14)
  line_->correct(*lut->corrector, width_, in,
                 {std::span<float>(slot.emission, n), std::span<float>(slot.temperature, n),
                  std::span<float>(slot.glint, n), std::span<float>(slot.delta, n),
                  std::span<std::uint32_t>(slot.flags)});
  std::uint32_t masked = 0, glint = 0;
  for (std::size_t x = 0; x < w; ++x) {
    const std::uint32_t all = slot.flags[x];
    slot.glint_mask[x] = (all & rt::kFlagGlint) != 0 ? 1 : 0;
    masked += (all & (kMaskingFlags | kFwSaturatedCounts | kFwBadPixel)) != 0 ? 1 : 0;
    glint += slot.glint_mask[x];
    const double* ws = view_.data() + 3 * x;
    for (int k = 0; k < 3; ++k) {
      slot.geometry[k * w + x] = wi[static_cast<std::size_t>(k)];
      slot.geometry[(3 + k) * w + x] = ws[k];
    }
  }
  rec.masked_pixels = masked;
  rec.lut_generation = lut->generation;
  counters_.masked_pixels.fetch_add(masked, std::memory_order_relaxed);
  counters_.glint_pixels.fetch_add(glint, std::memory_order_relaxed);
  counters_.lines_corrected.fetch_add(1, std::memory_order_relaxed);
}

bool Pipeline::write_marker(const Marker& m) {
  const Status s = dev_.sink.write_marker(m);
  if (s != Status::kOk) {
    counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
    log("sink: %s", dev_.sink.last_error());
    return false;
  }
  counters_.markers_written.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void Pipeline::widen_write_gap(std::uint64_t first, std::uint64_t last, std::uint32_t reasons) {
  if (!write_gap_open_) {
    write_gap_open_ = true;
    write_gap_first_ = first;
    write_gap_last_ = last;
    write_gap_reasons_ = reasons;
  } else {
    write_gap_first_ = std::min(write_gap_first_, first);
    write_gap_last_ = std::max(write_gap_last_, last);
    write_gap_reasons_ |= reasons;
  }
}

// After a refusal: the write gap first, then the refused markers in order, each only while the
// sink takes them.
void Pipeline::flush_write_gap(double t_utc_s) {
  if (write_gap_open_) {
    const Marker gap{MarkerKind::kGap,   write_gap_first_,
                     write_gap_last_,    write_gap_last_ - write_gap_first_ + 1,
                     write_gap_reasons_, t_utc_s};
    if (!write_marker(gap)) return;
    write_gap_open_ = false;
    counters_.write_gaps.fetch_add(1, std::memory_order_relaxed);
  }
  std::uint32_t done = 0;
  while (done < retry_count_ && write_marker(retry_[done])) ++done;
  std::copy(retry_ + done, retry_ + retry_count_, retry_);
  retry_count_ -= done;
}

// What the sink reports besides refusals: lines a failed sync took back (no longer written:
// a gap of their own reason), and the low-space alarm (counted and marked).
void Pipeline::take_sink_events(std::uint64_t sequence, double t_utc_s) {
  const SinkEvents e = dev_.sink.take_events();
  if (e.lost) {
    counters_.lines_written.fetch_sub(e.lost_lines, std::memory_order_relaxed);
    counters_.lines_sync_lost.fetch_add(e.lost_lines, std::memory_order_relaxed);
    counters_.sync_failures.fetch_add(1, std::memory_order_relaxed);
    counters_.markers_lost.fetch_add(e.lost_markers, std::memory_order_relaxed);
    log("sink: a sync failed, frames %llu..%llu (%llu lines) were not made durable: %s",
        static_cast<unsigned long long>(e.lost_first), static_cast<unsigned long long>(e.lost_last),
        static_cast<unsigned long long>(e.lost_lines), dev_.sink.last_error());
    widen_write_gap(e.lost_first, e.lost_last, kGapSyncLost);
  }
  if (e.low_space) {
    counters_.low_space_alarms.fetch_add(1, std::memory_order_relaxed);
    const std::uint64_t mib = e.free_bytes >> 20;
    log("sink: low space: %llu MiB left", static_cast<unsigned long long>(mib));
    const Marker m{MarkerKind::kLowSpace, sequence, sequence, mib, 0, t_utc_s};
    if (retry_count_ != 0 || !write_marker(m)) {
      if (retry_count_ < std::size(retry_))
        retry_[retry_count_++] = m;
      else
        counters_.markers_lost.fetch_add(1, std::memory_order_relaxed);
    }
  }
}

// The end of the output: everything durable, what that reports, the last write gap, close.
void Pipeline::finish_output() {
  if (dev_.sink.sync() != Status::kOk)
    counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
  take_sink_events(next_sequence_, last_t_utc_s_);
  flush_write_gap(last_t_utc_s_);
  if (const Status s = dev_.sink.close(); s != Status::kOk) {
    counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
    log("sink: close: %s", dev_.sink.last_error());
  }
  const SinkEvents late = dev_.sink.take_events();  // lost by the final sync: counted only
  if (late.lost) {
    counters_.lines_written.fetch_sub(late.lost_lines, std::memory_order_relaxed);
    counters_.lines_sync_lost.fetch_add(late.lost_lines, std::memory_order_relaxed);
    counters_.sync_failures.fetch_add(1, std::memory_order_relaxed);
    log("sink: the final sync failed: %llu lines not durable",
        static_cast<unsigned long long>(late.lost_lines));
  }
}

void Pipeline::output(Slot& slot) {
  flush_write_gap(slot.has_line ? slot.record.t_utc_s : last_t_utc_s_);
  for (std::uint32_t i = 0; i < slot.marker_count; ++i) {
    const Marker& m = slot.markers[i];
    // While earlier markers wait, later ones queue behind them (the CSV stays in order).
    if ((retry_count_ == 0 || m.kind == MarkerKind::kGap) && write_marker(m)) continue;
    if (m.kind == MarkerKind::kGap)
      widen_write_gap(m.first, m.last, kGapWriteError);
    else if (retry_count_ < std::size(retry_))
      retry_[retry_count_++] = m;
    else
      counters_.markers_lost.fetch_add(1, std::memory_order_relaxed);
  }
  if (!slot.has_line) return;
  product_data_.clear();
  const void* all[kProductCount] = {slot.counts.data(), slot.radiance,     slot.emission,
                                    slot.temperature,   slot.glint,        slot.glint_mask,
                                    slot.delta,         slot.flags.data(), slot.geometry};
  for (std::uint32_t p = 0; p < kProductCount; ++p)
    if (config_.products & (1u << p)) product_data_.push_back(all[p]);
  const Status s = dev_.sink.write_line(slot.record, product_data_);
  if (s != Status::kOk) {
    counters_.write_errors.fetch_add(1, std::memory_order_relaxed);
    log("sink: line %llu not written: %s", static_cast<unsigned long long>(slot.record.sequence),
        dev_.sink.last_error());
    counters_.lines_unwritten.fetch_add(1, std::memory_order_relaxed);
    widen_write_gap(slot.record.sequence, slot.record.sequence, kGapWriteError);
  } else {
    counters_.lines_written.fetch_add(1, std::memory_order_relaxed);
  }
  take_sink_events(slot.record.sequence, slot.record.t_utc_s);
  latency_.record(steady_ns() - slot.captured_steady_ns);
}

void Pipeline::capture_thread() {
  Slot* slot = nullptr;
  bool healthy = false;
  for (;;) {
    const bool want = fatal_ == Status::kOk && consecutive_timeouts_ < config_.watchdog_timeouts &&
                      consecutive_errors_ == 0 && lut_.current() != nullptr;
    if (dev_.sync != nullptr && want != healthy) {
      dev_.sync->set_healthy(want);
      healthy = want;
    }
    if (slot == nullptr && !queues_->free.pop(slot, kQueueWait)) {
      // Every slot waits in a queue (the disk or the correction is behind): frames the driver
      // drops meanwhile are lost to back-pressure, and the gap that shows them says so when
      // the wait lasted a frame period or more of the device's clock.
      counters_.backpressure_waits.fetch_add(1, std::memory_order_relaxed);
      if (!starved_) {
        starved_ = true;
        starved_since_ns_ = dev_.clock.monotonic_ns();
      }
      if (stop_requested()) break;
      drain_sync();
      continue;
    }
    if (starved_) {
      starved_ = false;
      if (dev_.clock.monotonic_ns() - starved_since_ns_ >= config_.frame_period_ns)
        pending_reasons_ |= kGapBackPressure;
    }
    const CaptureOutcome o = capture_one(*slot);
    if (o == CaptureOutcome::kLine) {
      queues_->work.push(slot, std::chrono::hours(1));
      slot = nullptr;
    } else if (o == CaptureOutcome::kEnd || o == CaptureOutcome::kFatal) {
      break;
    }
  }
  if (slot == nullptr) queues_->free.pop(slot, std::chrono::hours(1));
  if (finish_capture(*slot))
    queues_->work.push(slot, std::chrono::hours(1));
  else
    queues_->free.push(slot, std::chrono::hours(1));
  queues_->work.push(nullptr, std::chrono::hours(1));
  capture_done_.store(true, std::memory_order_release);
}

void Pipeline::correct_thread() {
  for (;;) {
    Slot* slot = nullptr;
    if (!queues_->work.pop(slot, kQueueWait)) continue;
    if (slot == nullptr) break;
    correct_line(*slot);
    queues_->out.push(slot, std::chrono::hours(1));
  }
  queues_->out.push(nullptr, std::chrono::hours(1));
}

void Pipeline::output_thread() {
  for (;;) {
    Slot* slot = nullptr;
    if (!queues_->out.pop(slot, kQueueWait)) continue;
    if (slot == nullptr) break;
    output(*slot);
    queues_->free.push(slot, std::chrono::hours(1));
  }
  finish_output();
  output_done_.store(true, std::memory_order_release);
}

void Pipeline::control_tick(std::int64_t& next_status_ns, LatencyHistogram::Snapshot& last,
                            std::int64_t& last_cpu_ns, std::int64_t& last_wall_ns) {
  std::string path;
  bool reload = reload_signal_.exchange(false, std::memory_order_acq_rel);
  {
    std::lock_guard<std::mutex> lock(control_mutex_);
    if (reload_requested_) {
      reload = true;
      path = reload_path_;
      reload_requested_ = false;
    }
  }
  if (reload) {
    if (path.empty() && lut_.current() != nullptr) path = lut_.current()->path;
    std::string message;
    lut_.load(path, message);
    log("lut: %s", message.c_str());
  }
  const std::int64_t now = steady_ns();
  if (config_.status_stream != nullptr && now >= next_status_ns) {
    LatencyHistogram::Snapshot snap;
    latency_.snapshot(snap);
    const LatencyHistogram::Snapshot window = snap.since(last);
    last = snap;
    const std::int64_t cpu = process_cpu_ns();
    const double cpu_percent = now > last_wall_ns ? 100.0 * static_cast<double>(cpu - last_cpu_ns) /
                                                        static_cast<double>(now - last_wall_ns)
                                                  : 0.0;
    last_cpu_ns = cpu;
    last_wall_ns = now;
    const std::string line =
        status_json(window.percentile_ms(0.5), window.percentile_ms(0.99), cpu_percent);
    std::fprintf(config_.status_stream, "%s\n", line.c_str());
    std::fflush(config_.status_stream);
    next_status_ns = now + static_cast<std::int64_t>(config_.status_period.count()) * 1'000'000;
  }
}

PipelineResult Pipeline::run() {
  PipelineResult result;
  const std::int64_t t0 = steady_ns();
  const LoadedLut* lut = lut_.current();
  if (lut == nullptr) {
    result.status = Status::kInvalid;
    result.message = "no correction table loaded";
    return result;
  }
  if (lut->table.bands() != bands_) {
    result.status = Status::kInvalid;
    result.message = "the table has " + std::to_string(lut->table.bands()) +
                     " bands, the calibration " + std::to_string(bands_);
    return result;
  }
  SinkLayout layout;
  layout.samples = width_;
  layout.wavelength_um = lut->table.center_um;
  layout.fwhm_um = lut->table.fwhm_um;
  for (std::uint32_t p = 0; p < kProductCount; ++p) {
    if (!(config_.products & (1u << p))) continue;
    ProductSpec spec;
    spec.name = kProducts[p].name;
    spec.description = kProducts[p].description;
    spec.units = kProducts[p].units;
    spec.type = kProducts[p].type;
    const bool spectral = p == kProductRaw || p == kProductRadiance || p == kProductEmission ||
                          p == kProductTemperature || p == kProductGlint ||
                          p == kProductLambertianDelta;
    spec.spectral = spectral;
    spec.bands = spectral ? bands_ : (p == kProductGeometry ? 6u : 1u);
    if (p == kProductGeometry) spec.band_names = {"wi_x", "wi_y", "wi_z", "ws_x", "ws_y", "ws_z"};
    if (p == kProductGlintMask) spec.band_names = {"glint_mask"};
    if (p == kProductFlags) spec.band_names = {"flags"};
    layout.products.push_back(std::move(spec));
  }
  layout.header_fields = config_.header_fields;
  layout.header_fields.emplace_back("firmware", std::string("{") + firmware_version() + "}");
  char id[16];
  std::snprintf(id, sizeof id, "%08x", lut->identity);
  layout.header_fields.emplace_back("lut file", "{" + lut->path + "}");
  layout.header_fields.emplace_back("lut identity", id);
  layout.header_fields.emplace_back("lut material", "{" + lut->material_name + "}");
  // Everything the per-pixel geometry depends on besides the lines CSV (round-trip exact), so a
  // replay rebuilds it from the products alone (host/flight_inputs.h reads these keys).
  const SensorModelConfig& sm = config_.sensor;
  char v[160];
  std::snprintf(v, sizeof v, "%.17g", sm.fov_deg);
  layout.header_fields.emplace_back("sensor fov deg", v);
  std::snprintf(v, sizeof v, "{%.17g, %.17g, %.17g}", sm.boresight_roll_deg, sm.boresight_pitch_deg,
                sm.boresight_yaw_deg);
  layout.header_fields.emplace_back("sensor boresight roll pitch yaw deg", v);
  layout.header_fields.emplace_back("sensor flip across track", sm.flip_across_track ? "1" : "0");
  std::snprintf(v, sizeof v, "{%.17g, %.17g}", sm.slope_deg, sm.aspect_deg);
  layout.header_fields.emplace_back("terrain slope aspect deg", v);
  std::snprintf(v, sizeof v, "%.17g", config_.delta_t_s);
  layout.header_fields.emplace_back("ephemeris delta t s", v);
  layout.header_fields.emplace_back(
      "sensor model",
      "{firmware/geometry/sensor_model.h: pinhole push-broom, pixel 0 at the left "
      "wing unless flipped, attitude z-y-x (yaw pitch roll) from NED to body x "
      "forward y right wing z down, boresight Rz Ry Rx, no lever arm}");
  if (const Status s = dev_.sink.open(layout); s != Status::kOk) {
    result.status = s;
    result.message = dev_.sink.last_error();
    return result;
  }
  if (const Status s = dev_.frames.start(); s != Status::kOk) {
    dev_.sink.close();
    result.status = s;
    result.message = dev_.frames.last_error();
    return result;
  }
  log("capture: streaming %ux%u", width_, bands_);

  std::int64_t next_status =
      steady_ns() + static_cast<std::int64_t>(config_.status_period.count()) * 1'000'000;
  LatencyHistogram::Snapshot last{};
  std::int64_t last_cpu = process_cpu_ns(), last_wall = steady_ns();
  if (config_.threaded) {
    for (auto& s : slots_) queues_->free.push(s.get(), std::chrono::hours(1));
    std::thread capture([this] { capture_thread(); });
    std::thread correction([this] { correct_thread(); });
    std::thread out([this] { output_thread(); });
    thread_handles_[0] = capture.native_handle();
    thread_handles_[1] = correction.native_handle();
    thread_handles_[2] = out.native_handle();
    // The control loop: reloads and status, off the hot path, until the output is done.
    while (!output_done_.load(std::memory_order_acquire)) {
      control_tick(next_status, last, last_cpu, last_wall);
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    capture.join();
    correction.join();
    out.join();
  } else {
    Slot& slot = *slots_[0];
    bool healthy = false;
    for (;;) {
      control_tick(next_status, last, last_cpu, last_wall);
      const bool want =
          consecutive_timeouts_ < config_.watchdog_timeouts && consecutive_errors_ == 0;
      if (dev_.sync != nullptr && want != healthy) {
        dev_.sync->set_healthy(want);
        healthy = want;
      }
      const CaptureOutcome o = capture_one(slot);
      if (o == CaptureOutcome::kLine) {
        correct_line(slot);
        output(slot);
      } else if (o == CaptureOutcome::kEnd || o == CaptureOutcome::kFatal) {
        break;
      }
    }
    if (finish_capture(slot)) {
      correct_line(slot);
      output(slot);
    }
    finish_output();
    capture_done_.store(true);
  }
  result.status = fatal_;
  result.message = fatal_message_;
  result.elapsed_s = static_cast<double>(steady_ns() - t0) / 1e9;
  return result;
}

std::size_t Pipeline::queue_high_water() const {
  return std::max(
      {queues_->free.high_water(), queues_->work.high_water(), queues_->out.high_water()});
}

std::size_t Pipeline::queue_capacity() const { return queues_->work.capacity(); }

std::string Pipeline::status_json(double p50, double p99, double cpu_percent) const {
  char buf[1024];
  const Counters& c = counters_;
  std::snprintf(buf, sizeof buf,
                "{\"status\":\"running\",\"lines_captured\":%llu,\"lines_written\":%llu,"
                "\"gaps\":%llu,\"gap_lines\":%llu,\"timeouts\":%llu,\"corrupt_buffers\":%llu,"
                "\"dqbuf_errors\":%llu,\"stream_restarts\":%llu,\"pps_lost\":%llu,"
                "\"lut_generation\":%u,\"lut_swaps\":%llu,\"lut_rejected\":%llu,"
                "\"lut_signature_refused\":%llu,\"write_errors\":%llu,\"p50_latency_ms\":%.3f,"
                "\"p99_latency_ms\":%.3f,"
                "\"cpu_percent\":%.1f}",
                static_cast<unsigned long long>(c.lines_captured.load()),
                static_cast<unsigned long long>(c.lines_written.load()),
                static_cast<unsigned long long>(c.gaps.load()),
                static_cast<unsigned long long>(c.gap_lines.load()),
                static_cast<unsigned long long>(c.timeouts.load()),
                static_cast<unsigned long long>(c.corrupt_buffers.load()),
                static_cast<unsigned long long>(c.dqbuf_errors.load()),
                static_cast<unsigned long long>(c.stream_restarts.load()),
                static_cast<unsigned long long>(c.pps_lost.load()), lut_.generation(),
                static_cast<unsigned long long>(lut_.swaps()),
                static_cast<unsigned long long>(lut_.rejected()),
                static_cast<unsigned long long>(lut_.signature_refused()),
                static_cast<unsigned long long>(c.write_errors.load()), p50, p99, cpu_percent);
  return buf;
}

std::string Pipeline::summary_json(const PipelineResult& result) const {
  LatencyHistogram::Snapshot snap;
  latency_.snapshot(snap);
  const Counters& c = counters_;
  auto u = [](const std::atomic<std::uint64_t>& a) {
    return static_cast<unsigned long long>(a.load(std::memory_order_relaxed));
  };
  const double lines_per_s =
      result.elapsed_s > 0 ? static_cast<double>(c.lines_written.load()) / result.elapsed_s : 0.0;
  char buf[3072];
  std::snprintf(
      buf, sizeof buf,
      "{\"status\":\"%s\",\"lines_captured\":%llu,\"lines_written\":%llu,\"gap_lines\":%llu,"
      "\"gaps\":%llu,\"timeouts\":%llu,\"corrupt_buffers\":%llu,\"dqbuf_errors\":%llu,"
      "\"stream_restarts\":%llu,\"sequence_errors\":%llu,\"lut_swaps\":%llu,"
      "\"lut_rejected\":%llu,\"lut_signature_refused\":%llu,\"lut_generation\":%u,\"pps_lost\":%"
      "llu,"
      "\"pps_missed_seconds\":%llu,\"lines_not_pps_locked\":%llu,\"gpio_errors\":%llu,"
      "\"nav_records\":%llu,\"nav_corrupt\":%llu,\"nav_rejected\":%llu,"
      "\"lines_nav_degraded\":%llu,\"lines_nav_extrapolated\":%llu,\"nav_waits\":%llu,"
      "\"nav_wait_timeouts\":%llu,\"saturated_samples\":%llu,\"bad_pixel_samples\":%llu,"
      "\"masked_pixels\":%llu,\"glint_pixels\":%llu,\"write_errors\":%llu,"
      "\"markers_written\":%llu,\"lines_unwritten\":%llu,\"write_gaps\":%llu,"
      "\"markers_lost\":%llu,\"lines_sync_lost\":%llu,\"sync_failures\":%llu,"
      "\"low_space_alarms\":%llu,\"backpressure_waits\":%llu,"
      "\"sequence_disagreements\":%llu,\"sequence_stuck\":%llu,"
      "\"lines_trigger_unmatched\":%llu,\"trigger_edges_unpaired\":%llu,"
      "\"p50_latency_ms\":%.4f,\"p99_latency_ms\":%.4f,"
      "\"lines_per_s\":%.1f,\"elapsed_s\":%.3f}",
      status_name(result.status), u(c.lines_captured), u(c.lines_written), u(c.gap_lines),
      u(c.gaps), u(c.timeouts), u(c.corrupt_buffers), u(c.dqbuf_errors), u(c.stream_restarts),
      u(c.sequence_errors), static_cast<unsigned long long>(lut_.swaps()),
      static_cast<unsigned long long>(lut_.rejected()),
      static_cast<unsigned long long>(lut_.signature_refused()), lut_.generation(), u(c.pps_lost),
      u(c.pps_missed_seconds), u(c.lines_not_pps_locked), u(c.gpio_errors), u(c.nav_records),
      u(c.nav_corrupt), u(c.nav_rejected), u(c.lines_nav_degraded), u(c.lines_nav_extrapolated),
      u(c.nav_waits), u(c.nav_wait_timeouts), u(c.saturated_samples), u(c.bad_pixel_samples),
      u(c.masked_pixels), u(c.glint_pixels), u(c.write_errors), u(c.markers_written),
      u(c.lines_unwritten), u(c.write_gaps), u(c.markers_lost), u(c.lines_sync_lost),
      u(c.sync_failures), u(c.low_space_alarms), u(c.backpressure_waits),
      u(c.sequence_disagreements), u(c.sequence_stuck), u(c.lines_trigger_unmatched),
      u(c.trigger_edges_unpaired), snap.percentile_ms(0.5), snap.percentile_ms(0.99), lines_per_s,
      result.elapsed_s);
  return buf;
}

}  // namespace brdf::fw
