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
#include <cstdint>
#include <cstdio>
#include <string>

namespace brdf::fw {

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
