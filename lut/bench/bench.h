#pragma once
// Speed against error of correction-table configurations, on one core, in one run (`brdf
// bench`): for each configuration (the default bake of a scene and named variants of the baker's
// options or of the kernel path) the runtime kernel's throughput over a random in-domain
// workload, timed in turns with a memcpy of the same bytes, and its error re-measured on fresh
// samples against the double-precision reference chain; beside them, in the same run, the
// direct double-precision evaluation of the same chain for a Cook-Torrance and an MBK model.
// A benchmark, never a test: nothing here asserts a time.
#include <cstddef>
#include <iosfwd>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "lut/bake/scene.h"
#include "lut/runtime/kernel.h"

namespace brdf::bench {

// Bad bench input (unknown variant, a default table of another scene, a scene without a
// Cook-Torrance material for the direct baseline). The message is complete.
class BenchError : public std::runtime_error {
 public:
  explicit BenchError(const std::string& what) : std::runtime_error(what) {}
};

// The variants beside the default, in --help order.
const std::vector<std::string>& variant_names();

struct BenchOptions {
  std::size_t pixels = 2048;  // workload pixels (>= 16)
  double min_seconds = 0.5;   // each kernel timing repeats its pass for at least this long
  bool quick = false;         // fewer check samples (a smoke run)
  // Variants measured beside the default; unset: all (with quick: rank-1, loose-x8).
  std::optional<std::vector<std::string>> variants;
  std::string mbk_model_path;              // the direct MBK baseline's model file
  std::optional<std::string> default_lut;  // the default configuration from this file
  std::ostream* log = nullptr;             // progress lines ("bench: baking ...")
};

// One configuration's measurements.
struct ConfigurationResult {
  std::string name;
  bool is_default = false;
  rt::KernelPath path = rt::KernelPath::kPortable;
  double samples_per_s = 0;  // pixel-band samples per second, one core, best of five timings
  double timing_spread = 1;  // worst / best of the five timings
  double worst_bt_error_K = 0, rms_bt_error_K = 0, worst_rel_radiance_error = 0;
  long n_check_samples = 0;
  double speedup_vs_direct_ct = 0, speedup_vs_direct_mbk = 0;
  double memcpy_time_ratio = 0;  // kernel time / memcpy time of the same bytes (in turns)
  double table_kib = 0;
};

struct BenchResult {
  std::size_t pixels = 0, bands = 0;
  double memcpy_bytes_per_s = 0, memcpy_samples_per_s = 0;  // best over every turn, 20 B/sample
  std::string ct_model, mbk_model;                          // catalogue names
  double direct_ct_samples_per_s = 0, direct_mbk_samples_per_s = 0;
  double budget_bt_K = 0;
  std::vector<ConfigurationResult> configurations;  // the default first
  std::vector<std::string> notes;                   // e.g. a kernel path this CPU cannot run
};

// Runs the benchmark. Throws BenchError for bad input, and what the baker throws.
BenchResult run_bench(const bake::Scene& scene, const BenchOptions& options);

// The table printed by `brdf bench` (header lines, one row per configuration).
std::string format_bench_table(const BenchResult& r);

// The JSON file of `brdf bench --json`: a list of configurations (name, default,
// samples_per_s, worst_bt_error_K, rms_bt_error_K, worst_rel_radiance_error,
// speedup_vs_direct_ct, speedup_vs_direct_mbk, memcpy_time_ratio, timing_spread,
// n_check_samples, table_kib, kernel_path).
std::string bench_json(const BenchResult& r);

// PLOT.png: worst error against throughput (log-log), the baselines, the budget and the two
// speed targets (1e8 samples/s, a tenth of the memcpy rate). OpenCV; throws BenchError when the
// file cannot be written.
void write_bench_png(const BenchResult& r, const std::string& path);

}  // namespace brdf::bench
