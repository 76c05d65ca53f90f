#pragma once
// Line time from the GPS PPS and the frame trigger.
//
// A PPS edge marks a whole UTC second; the system clock (disciplined by the GPS receiver's
// time messages) only says WHICH second: the label is round(realtime at the edge). Between
// edges, UTC is carried by the monotonic clock at the rate fitted by least squares to the last
// rate_fit_edges accepted edges (edge time against label; with 2 edges, their interval), from
// the fitted time of the last edge, so that a receiver's jitter J moves the rate by about J / 10
// per second over 8 edges instead of 2 J over two:
//   utc(t) = label + (t - t_pps_fit) * 1e9 / rate_ns_per_s,   drift_ppm = (rate - 1e9) / 1e3.
// An interval rejected by the rate screen below restarts the fit.
// Quality per instant:
//   kPpsLocked  the last edge is at most lock_window_ns old and a rate has been measured;
//   kHoldover   the last edge is older, up to holdover_limit_ns: same formula, last rate;
//   kFreeRun    no edge yet, or older than the holdover limit: UTC from the system clock.
// Edge screening: an edge in the same UTC second as the previous one is a glitch (ignored);
// an interval whose rate is off by more than max_rate_error_ppm restarts the rate measurement.
//
// Frame trigger: edges are kept in a small ring with their running count. Frames and edges are
// paired by count inside a latency window: a frame's edge is expected at its buffer timestamp
// minus the delay from the edge to that stamp (trigger_eof_delay_ns for end-of-frame stamps,
// the V4L2 default; trigger_soe_delay_ns for V4L2_BUF_FLAG_TSTAMP_SRC_SOE), and is the
// unpaired edge nearest to that instant within +- trigger_window_ns, which must be under half a
// frame period (so the neighbouring frame's edge can never pair). Each edge pairs once, in
// order; the edges passed over between two pairs are frames that never arrived (one witness of
// a gap, Pipeline::number_frame). No edge in the window: the line is unmatched (counted, and
// trigger = 0 in its CSV row) and its exposure start is estimated from the stamp. The line time
// is the middle of the integration: exposure start + integration_ns / 2.
#include <array>
#include <cstdint>

#include "firmware/drivers/clock.h"
#include "firmware/drivers/sink.h"
#include "firmware/drivers/sync_lines.h"

namespace brdf::fw {

struct TimeKeeperConfig {
  std::int64_t lock_window_ns = 1'500'000'000;
  std::int64_t holdover_limit_ns = 60 * kNsPerSecond;
  double max_rate_error_ppm = 500.0;
  std::int64_t trigger_window_ns = 2'500'000;     // +- around the expected edge (< period / 2)
  std::int64_t trigger_eof_delay_ns = 1'000'000;  // edge -> end-of-frame buffer stamp
  std::int64_t trigger_soe_delay_ns = 0;          // edge -> start-of-exposure buffer stamp
  std::int64_t integration_ns = 0;                // exposure time (line time: its middle)
  std::uint32_t rate_fit_edges = 8;               // edges in the rate fit (2 .. 32)
};

struct TriggerMatch {
  bool matched = false;
  std::int64_t edge_ns = 0;         // the paired edge
  std::uint64_t edge_index = 0;     // its running count (1 = the first edge seen)
  std::uint64_t edges_skipped = 0;  // unpaired edges passed over since the previous pair
};

struct TimeStamp {
  double t_utc_s = 0;
  TimeQuality quality = TimeQuality::kFreeRun;
  float drift_ppm = 0;
  float since_pps_s = -1;
};

class TimeKeeper {
 public:
  TimeKeeper(const Clock& clock, TimeKeeperConfig config = {});

  void on_event(const SyncEvent& event);
  TimeStamp stamp(std::int64_t monotonic_ns) const;
  // Pairs a frame whose edge is expected at expected_edge_ns (see above) with an edge.
  TriggerMatch match_trigger(std::int64_t expected_edge_ns);

  std::uint64_t pps_edges() const { return pps_edges_; }
  std::uint64_t pps_glitches() const { return pps_glitches_; }
  std::uint64_t pps_rate_rejects() const { return pps_rate_rejects_; }
  // Whole seconds for which no PPS edge arrived between two accepted edges.
  std::uint64_t pps_missed_seconds() const { return pps_missed_seconds_; }
  std::uint64_t trigger_edges() const { return trigger_edges_; }

 private:
  const Clock& clock_;
  TimeKeeperConfig config_;
  bool have_pps_ = false;
  bool have_rate_ = false;
  std::int64_t pps_ns_ = 0;       // monotonic time of the last accepted edge
  std::int64_t pps_label_s_ = 0;  // the UTC second it marks
  double rate_ns_per_s_ = 1e9;
  std::uint64_t pps_edges_ = 0, pps_glitches_ = 0, pps_rate_rejects_ = 0, pps_missed_seconds_ = 0;
  std::uint64_t trigger_edges_ = 0;
  static constexpr std::size_t kMaxFitEdges = 32;
  std::size_t fit_window() const;
  void fit_rate();
  // Accepted edges since the rate measurement (re)started: label and time, a ring.
  std::array<std::int64_t, kMaxFitEdges> fit_label_s_{}, fit_edge_ns_{};
  std::size_t fit_count_ = 0, fit_next_ = 0;
  std::array<std::int64_t, 32> triggers_{};  // ring of recent trigger edges
  std::uint64_t paired_index_ = 0;           // running count of the last paired edge
};

}  // namespace brdf::fw
