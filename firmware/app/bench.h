#pragma once
// `brdf-sensor --bench`: the real-time benchmark (not a timed test). Through the whole pipeline
// (fake V4L2 capture -> calibration -> geometry -> lut/runtime correction -> ENVI sink on tmpfs)
// for a sensor of `pixels` x the table's bands:
//   one_core   the one-thread pipeline, unpaced: sustained lines/s on one core, and the latency
//              of each line (dequeue to written) when nothing waits in a queue;
//   threaded   capture, correction and output threads, unpaced: lines/s;
//   paced      the threaded pipeline with the sensor delivering in real time at paced_rate_hz
//              (10 x the nominal 100 lines/s): latency p50/p99 under that load, and whether any
//              frame was lost.
// The capture fake repeats 64 lines rendered once, so it costs a copy and no forward model.
// With disk_mb_s > 0 every run writes through ThrottledFileIo (drivers/fake_file_io.h) held to
// that rate, as a board's eMMC or USB disk. With stall_s > 0 a fourth run, `stall`, paces the
// sensor at the nominal 100 lines/s for stall_s + 4 s, and the disk stops once for stall_s,
// 1 s into the run: it reports whether anything was lost and the deepest queue.
#include <cstdint>
#include <string>

namespace brdf::fw {

struct BenchConfig {
  std::string lut_path;
  std::string material = "0";
  std::string directory = "/dev/shm";
  std::uint32_t pixels = 384;
  std::uint64_t lines = 3000;
  double paced_rate_hz = 1000.0;
  std::uint32_t products = 0;  // Product bits (pipeline.h); 0: all
  std::uint32_t slots = 8;     // line buffers of every run
  double disk_mb_s = 0;        // throttled sink (MB = 1e6 bytes); 0: unthrottled
  double stall_s = 0;          // the stall run (0: none)
  double nominal_rate_hz = 100.0;
};

// Runs the three measurements; returns one JSON object (or {"status":"invalid",...}).
std::string run_benchmark(const BenchConfig& config);

}  // namespace brdf::fw
