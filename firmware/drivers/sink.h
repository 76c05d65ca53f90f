#pragma once
// Sink: where corrected lines go. The flight recording is a set of ENVI BIL files per
// "file set" (drivers/envi_sink.h), one per product, plus a per-line CSV, rotated by size or
// time. Everything a line carries besides pixels (frame sequence, UTC, time quality, nav, sun)
// travels in LineRecord; everything that happened between lines (gaps in the frame sequence,
// timeouts, PPS loss, table swaps) travels as a Marker, in order with the lines.
#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "firmware/drivers/status.h"

namespace brdf::fw {

// ENVI "data type" codes.
enum class EnviType : std::uint8_t { kU8 = 1, kI16 = 2, kF32 = 4, kF64 = 5, kU16 = 12, kU32 = 13 };
std::size_t envi_type_size(EnviType t);

struct ProductSpec {
  std::string name;         // file suffix and header description ("temperature")
  std::string description;  // one line for the header
  std::string units;        // "K", "W m-2 sr-1 um-1", "1" ...
  EnviType type = EnviType::kF32;
  std::uint32_t bands = 1;
  bool spectral = false;                // one band per sensor band: wavelength/fwhm apply
  std::vector<std::string> band_names;  // for non-spectral products (empty: "NAME k")
};

struct SinkLayout {
  std::uint32_t samples = 0;          // spatial pixels per line
  std::vector<double> wavelength_um;  // sensor bands (centre)
  std::vector<double> fwhm_um;
  std::vector<ProductSpec> products;
  std::vector<std::pair<std::string, std::string>> header_fields;  // extra "key = value" lines
};

enum class TimeQuality : std::uint8_t {
  kPpsLocked = 0,  // PPS seen within the last 1.5 s, oscillator rate measured
  kHoldover = 1,   // PPS lost; time carried by the last measured rate
  kFreeRun = 2,    // no usable PPS: time from the system clock alone
};
const char* time_quality_name(TimeQuality q);

enum class NavQuality : std::uint8_t {
  kInterpolated = 0,  // between two records
  kExtrapolated = 1,  // beyond the last record by at most the allowed span
  kStale = 2,         // no record close enough: the values are the nearest record's, flagged
  kNone = 3,          // no record at all yet
};
const char* nav_quality_name(NavQuality q);

struct LineRecord {
  std::uint64_t sequence = 0;  // frame sequence (re-based on the first frame)
  std::int64_t monotonic_ns = 0;
  double t_utc_s = 0;  // exposure time, POSIX seconds (UTC)
  TimeQuality time_quality = TimeQuality::kFreeRun;
  float drift_ppm = 0;           // measured oscillator rate error
  float since_pps_s = -1;        // local-clock seconds since the last PPS edge (-1: none)
  bool trigger_matched = false;  // exposure time taken from the frame-trigger edge
  NavQuality nav_quality = NavQuality::kNone;
  double lat_deg = 0, lon_deg = 0, height_m = 0;
  float roll_deg = 0, pitch_deg = 0, yaw_deg = 0;
  float sun_zenith_deg = 0, sun_azimuth_deg = 0;
  std::uint32_t masked_pixels = 0;  // pixels with any flag set
  std::uint32_t lut_generation = 0;
};

enum class MarkerKind : std::uint8_t {
  kGap,            // frames [first, last] never reached the output; `reasons` says why
  kTimeout,        // `count` dequeue timeouts after frame `first`
  kPpsLost,        // PPS lock lost at line `first`
  kPpsRegained,    // PPS lock back at line `first`; `count` seconds of PPS were missed
  kLutSwap,        // table generation `count` in use from line `first` on
  kLutRejected,    // a new table was refused before line `first`; generation `count` stays
  kStreamRestart,  // `count` watchdog restarts of the stream after frame `first`
  kLowSpace,       // free space fell below the alarm threshold at line `first`: `count` MiB left
};
const char* marker_kind_name(MarkerKind k);

// Why frames in a gap were lost (bit set).
enum GapReason : std::uint32_t {
  kGapDriverDrop = 1u << 0,    // the sequence jumped: lost before reaching us
  kGapCorrupt = 1u << 1,       // buffer with the error flag or a short payload
  kGapIoError = 1u << 2,       // DQBUF failed
  kGapTimeout = 1u << 3,       // inside a stall that timed out the dequeue
  kGapRestart = 1u << 4,       // across a stream restart
  kGapUnknownEnd = 1u << 5,    // after the last frame, at the end of the input
  kGapWriteError = 1u << 6,    // captured (or a gap marker) but the sink refused the write
  kGapSyncLost = 1u << 7,      // written, then lost: the fdatasync (write-back) that was to make
                               // them durable failed, and the files were cut back to the last one
  kGapBackPressure = 1u << 8,  // lost while every line buffer waited in a queue (the disk
                               // or the correction behind): the program could not keep them
  kGapTimestampWitness = 1u << 9,  // the buffer timestamps show more frames than the counter
  kGapTriggerWitness = 1u << 10,   // the trigger edges show more frames than the counter
};

struct Marker {
  MarkerKind kind = MarkerKind::kGap;
  std::uint64_t first = 0;
  std::uint64_t last = 0;
  std::uint64_t count = 0;
  std::uint32_t reasons = 0;  // GapReason bits for kGap
  double t_utc_s = 0;         // time of the line that follows (or of the event)
};

// What happened inside the sink besides accepting or refusing a call (take_events()).
struct SinkEvents {
  // Lines the sink had accepted that a failed fdatasync (or an EIO write) took back: the files
  // were cut to the last durable state. They cover frames [lost_first, lost_last] (lines and
  // gap markers written since the last good sync); marker rows of other kinds cut with them are
  // counted in lost_markers.
  bool lost = false;  // [lost_first, lost_last] is set
  std::uint64_t lost_lines = 0;
  std::uint64_t lost_first = 0, lost_last = 0;
  std::uint64_t lost_markers = 0;
  // Free space fell below the alarm threshold (reported once per fall).
  bool low_space = false;
  std::uint64_t free_bytes = 0;
};

class Sink {
 public:
  virtual ~Sink() = default;
  virtual Status open(const SinkLayout& layout) = 0;
  virtual Status write_marker(const Marker& marker) = 0;
  // One line: data[p] points to product p's line (bands x samples, band-major, its type).
  virtual Status write_line(const LineRecord& record, std::span<const void* const> data) = 0;
  // Makes everything accepted so far durable now (the sink also does it on its own cadence).
  virtual Status sync() { return Status::kOk; }
  // Events since the last call (and clears them).
  virtual SinkEvents take_events() { return {}; }
  // Finishes the current files (headers with the final line count). Idempotent.
  virtual Status close() = 0;
  virtual const char* last_error() const = 0;
};

}  // namespace brdf::fw
