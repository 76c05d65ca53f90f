#pragma once
// A Sink stand-in for fault injection and the soak run: it forwards to an inner Sink (the
// EnviSink of the simulated flight, or none), makes writes fail on a schedule as a full disk
// does, and keeps the evidence an invariant check needs.
//
// Disk full: the sink's write calls (write_marker and write_line, counted together from 0 in
// the order they arrive) inside a window [first_call, first_call + calls) fail with kIoError
// and "No space left on device", and nothing of them reaches the inner sink, which is the
// contract of EnviSink (a failed write leaves the files at the last whole line). open() and
// close() never fail here.
//
// Evidence (all storage reserved up front by reserve(): no allocation per line):
//  * every accepted line's sequence, time quality, nav quality, LUT generation and masked
//    pixel count, and every accepted marker, in arrival order;
//  * the sequences of lines whose write failed, and how many marker writes failed;
//  * masked input: a sample whose raw count is 0xFFFF or whose detector element is bad (the
//    calibration's mask) must be NaN in every floating-point spectral product (emission,
//    temperature, glint, lambertian_delta; radiance too, except that a saturated count's
//    radiance is the +FLT_MAX sentinel of calibration.h), and its pixel must carry the matching
//    flag (pixel_flags.h bits 9 and 10). Violations are counted per line as they arrive (the
//    pixels are not kept), with the first one described.
//  * coverage, checked as the stream arrives (O(1) memory, so the soak run can use it too):
//    after the run every frame sequence below covered_until() must be a written line or inside
//    a written gap marker. A line or gap that starts above covered_until() leaves a hole, which
//    a later gap marker may fill (a write gap recorded once the disk has room again); what is
//    left are holes() / hole_frames(). A line at or below covered_until() that fills no hole is
//    a duplicate or out of order (duplicates()). At most 256 open holes are tracked.
// Records beyond the reserved capacity are counted, not stored (overflow()).
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/drivers/error_text.h"
#include "firmware/drivers/sink.h"

namespace brdf::fw {

struct SinkFullWindow {
  std::uint64_t first_call = 0;  // index of the first failing write call
  std::uint64_t calls = 1;       // how many consecutive write calls fail
};

struct FakeSinkLine {
  std::uint64_t sequence = 0;
  TimeQuality time_quality = TimeQuality::kFreeRun;
  NavQuality nav_quality = NavQuality::kNone;
  std::uint32_t lut_generation = 0;
  std::uint32_t masked_pixels = 0;
  std::uint32_t nav_stale_flag_missing = 0;  // pixels of a stale-nav line without kFwNavStale
};

class FakeSink final : public Sink {
 public:
  // `inner` may be null (lines are checked and dropped). `bad` (band-major, bands x samples,
  // 1 = bad element) may be null (no bad elements).
  explicit FakeSink(Sink* inner = nullptr, const std::uint8_t* bad = nullptr);

  // Windows must be given in increasing order, before the run.
  void add_full_window(SinkFullWindow w) { windows_.push_back(w); }
  // Capacity of the evidence lists (lines and markers). Call before open().
  void reserve(std::size_t lines, std::size_t markers);

  Status open(const SinkLayout& layout) override;
  Status write_marker(const Marker& marker) override;
  Status write_line(const LineRecord& record, std::span<const void* const> data) override;
  Status close() override;
  // Forwarded to the inner sink (none: nothing to do, no events).
  Status sync() override { return inner_ != nullptr ? inner_->sync() : Status::kOk; }
  SinkEvents take_events() override {
    return inner_ != nullptr ? inner_->take_events() : SinkEvents{};
  }
  const char* last_error() const override { return error_.c_str(); }

  const std::vector<FakeSinkLine>& lines() const { return lines_; }
  const std::vector<Marker>& markers() const { return markers_; }
  const std::vector<std::uint64_t>& failed_lines() const { return failed_lines_; }
  std::uint64_t failed_markers() const { return failed_markers_; }
  std::uint64_t write_calls() const { return calls_; }
  std::uint64_t overflow() const { return overflow_; }
  // Samples that came from a masked input but hold a number (or lack their pixel flag).
  std::uint64_t masked_violations() const { return masked_violations_; }
  const std::string& first_violation() const { return first_violation_; }
  // Samples checked as masked (saturated or bad), for the test to see the check was exercised.
  std::uint64_t masked_samples_seen() const { return masked_samples_seen_; }
  std::uint64_t inner_errors() const { return inner_errors_; }
  std::uint64_t lines_accepted() const { return lines_accepted_; }
  std::uint64_t markers_accepted() const { return markers_accepted_; }
  // Over every write_line call, accepted or refused: lines not PPS-locked, lines with stale or
  // no navigation.
  std::uint64_t offered_not_locked() const { return offered_not_locked_; }
  std::uint64_t offered_nav_degraded() const { return offered_nav_degraded_; }
  std::uint64_t covered_until() const { return covered_until_; }
  std::uint64_t holes() const { return holes_.size(); }
  std::uint64_t hole_frames() const;
  std::uint64_t duplicates() const { return duplicates_; }
  std::string first_hole() const;
  bool closed() const { return closed_; }

 private:
  bool full_now();
  void check_line(const LineRecord& record, std::span<const void* const> data, FakeSinkLine& out);

  Sink* inner_;
  const std::uint8_t* bad_;
  std::vector<SinkFullWindow> windows_;
  std::size_t next_window_ = 0;
  std::uint64_t calls_ = 0;
  SinkLayout layout_;
  // Product indices in the layout (-1: not written).
  int raw_ = -1, flags_ = -1;
  int floats_[5] = {-1, -1, -1, -1, -1};
  std::vector<FakeSinkLine> lines_;
  std::vector<Marker> markers_;
  std::vector<std::uint64_t> failed_lines_;
  std::uint64_t failed_markers_ = 0;
  std::uint64_t overflow_ = 0;
  std::uint64_t masked_violations_ = 0;
  std::uint64_t masked_samples_seen_ = 0;
  std::uint64_t inner_errors_ = 0;
  std::string first_violation_;
  std::uint64_t lines_accepted_ = 0, markers_accepted_ = 0;
  std::uint64_t offered_not_locked_ = 0, offered_nav_degraded_ = 0;
  std::uint64_t covered_until_ = 0;
  std::vector<std::pair<std::uint64_t, std::uint64_t>> holes_;  // [first, last], reserved
  std::uint64_t duplicates_ = 0;
  void cover(std::uint64_t first, std::uint64_t last, bool is_line);
  bool closed_ = false;
  ErrorText error_;
};

}  // namespace brdf::fw
