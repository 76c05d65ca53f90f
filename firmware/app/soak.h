#pragma once
// `brdf-soak`: the soak run (a benchmark-style program, not a test). Hours of simulated flight
// at the fastest rate the machine allows (the fake clock jumps, nothing waits for real time),
// through the whole pipeline and the fakes, with every fault kind of FaultRates::all(rate) on:
// dropped frames, stalls and watchdog restarts, EIO, error flags, short buffers, EINTR,
// saturated pixels, PPS outages, nav outages and garbled records, disk-full spells, good and
// corrupt table offers.
//
// The flight is cut into segments (flight lines of segment_s simulated seconds, seed + i
// each); after each one FaultedFlight::check() must hold (simulation.h: coverage, accounting
// per fault kind, masking, bounds). The report, one JSON object: lines processed and written,
// gaps and frames in them, per fault kind the totals, peak RSS (getrusage) and the RSS after
// the first and the last segment (no growth over hours), per-line latency p50 / p99 / p99.9 /
// max (dequeue to written, LatencyHistogram: each within 1.2 % of the true value), wall time
// and the compression (simulated seconds per wall second).
//
// Products: by default the FakeSink checks every line (all products) and keeps nothing; with
// envi_directory the flight's EnviSink writes `products` (plus raw and flags, which the check
// needs) there too, and each segment's files are deleted once the segment is checked.
// Latency: on one thread (the default) it is the processing time of a line, dequeue to
// written; with three threads at maximum rate the capture runs ahead and it measures the queue
// backlog instead (brdf-sensor --bench's paced run measures threaded latency).
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <string>
#include <vector>

#include "firmware/app/simulation.h"

namespace brdf::fw {

// Schedules whose faults overlap. make_fault_schedule keeps the kinds apart so that each count
// is exact; these put them on top of one another, by hand, over a random schedule of frame
// faults (the `frame` rate of FaultRates, seed config.seed), and list what they inject so that
// FaultedFlight::check() holds the counters to it. config.lines >= 1000 (10 s at 100 lines/s).
//   nav_inside_outage   a nav outage of 1.5 s inside a PPS outage of 3 s, with garbled records
//                       at its edges (the last two records before it, the first two after) and
//                       two more inside the PPS outage. A record timed inside a nav outage is
//                       never sent, so "corruption inside an outage" is corruption up to and
//                       from its edges and inside the overlapping PPS outage: 6 garbled.
//   disk_full_at_end    the disk full for 10 write calls ending 5 calls before the last line's
//                       (the random schedule ends its spells before 90 % of the line).
//   table_burst         table events on consecutive lines: good, flipped, good, truncated,
//                       empty, good (3 swaps, 3 refusals) at 40 % of the line, and a second
//                       burst of good, flipped on the last two lines before 85 %.
//   everything          all three at once.
struct OverlapSchedule {
  std::string name;
  FaultSchedule schedule;
  std::uint64_t disk_full_calls = 0;  // write calls refused (the FakeSink windows)
};
std::vector<OverlapSchedule> overlapping_fault_schedules(const SimulationConfig& config,
                                                         double frame_rate,
                                                         std::chrono::milliseconds dequeue_timeout,
                                                         int watchdog_timeouts);

struct SoakConfig {
  std::string lut_path;
  std::string material = "0";
  double hours = 2.0;        // simulated flight time
  double segment_s = 600.0;  // simulated seconds per flight line
  std::uint32_t pixels = 384;
  double line_rate_hz = 100.0;
  double fault_rate = 0.001;  // per frame (FaultRates::all)
  std::uint64_t seed = 1;
  bool threaded = false;       // one thread: latency is the per-line processing time
  std::string envi_directory;  // empty: no ENVI files
  std::string products = "temperature,flags,glint_mask";
};

// Runs the soak; `progress` (may be null) gets one line per segment. Returns the report and
// sets `ok` when every segment kept every invariant.
std::string run_soak(const SoakConfig& config, std::FILE* progress, bool& ok);

}  // namespace brdf::fw
