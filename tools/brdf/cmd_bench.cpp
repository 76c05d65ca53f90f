// `brdf bench`: speed against error of correction-table configurations (one core), beside
// direct double-precision evaluation and a memory copy of the same bytes. The measurement is
// lut/bench (bench::run_bench); this file reads the options and writes what it returns.
#include <cstdio>
#include <algorithm>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "lut/bake/scene.h"
#include "lut/bench/bench.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {
namespace {

const char* kHelp =
    "usage: brdf bench --scene S.toml --json OUT.json [--png PLOT.png] [--pixels N]\n"
    "                  [--seconds S] [--mbk-model M.toml] [--quick] [--default-lut S.lut]\n"
    "                  [--variants LIST | --no-variants]\n"
    "\n"
    "A benchmark, not a test: on one core (one thread), in one run, for several table\n"
    "configurations of the scene -- 'default' (exactly what `brdf bake` picks), and variants:\n"
    "rank-1 (spectral x angular rank limited to 1), loose-x8 / tight-x0.25 (every error share\n"
    "times 8 / 0.25), bt-16-per-octave (coarse brightness tables), all-tables (no solar term\n"
    "dropped or simplified), portable-kernel and x86-64-v3-kernel (the default's table run by\n"
    "the portable kernel, or by the AVX2 one, instead of the one this CPU picks: what the\n"
    "intrinsics and the AVX-512 vectors buy, and that every path keeps the budget; a path this\n"
    "CPU does not run is skipped with a note) -- it measures\n"
    "  * throughput: pixel-band samples per second (one sample = one band of one pixel with all\n"
    "    four products: emission, temperature, glint fraction, Lambertian difference) of the\n"
    "    runtime kernel, rt::prepare_geometry + rt::Corrector::correct_pixel, over N pixels of\n"
    "    random in-domain geometry (10 % near the specular direction), materials and object\n"
    "    temperatures (default 2048 pixels); five timings, each repeating the pass for >= S\n"
    "    seconds (default 0.5), in turns with timings of the memcpy baseline (b); the best is\n"
    "    reported and the spread (worst/best) beside it;\n"
    "  * error: worst and RMS recovered-temperature error in kelvin and worst relative emission\n"
    "    radiance error, re-measured on fresh samples against the double-precision reference\n"
    "    chain (the `brdf lut-check` measurement, seed 2);\n"
    "and beside them, in the same run:\n"
    "  (a) direct double-precision evaluation per pixel of the same chain: the model's BRDF at\n"
    "      each band centre (Cook-Torrance: the scene's first cook-torrance material; MBK:\n"
    "      --mbk-model, default examples/materials/rough_nickel_mbk.toml next to the scene),\n"
    "      rho_H from a precomputed table (the default table's emissivity, interpolated in\n"
    "      double: the HDR integral itself would cost milliseconds per value), band-integrated\n"
    "      Planck constants precomputed per band, and the band brightness temperature of the\n"
    "      inversion and of the Lambertian treatment by Newton iteration on the band integral;\n"
    "  (b) memcpy of the bytes the kernel reads and writes per sample (4 in + 16 out = 20 B),\n"
    "      timed in turns with each configuration's kernel (five timings of >= S/2 seconds, the\n"
    "      best), so that their ratio does not depend on when the shared machine was fast; the\n"
    "      rate printed is the best over all configurations' turns.\n"
    "Writes OUT.json: a list of configurations, each with name, default (bool), samples_per_s,\n"
    "worst_bt_error_K, rms_bt_error_K (kelvin), worst_rel_radiance_error (relative),\n"
    "speedup_vs_direct_ct and speedup_vs_direct_mbk (kernel rate / direct rate),\n"
    "memcpy_time_ratio (kernel time / memcpy time of the same bytes timed in turns with it,\n"
    "1 = memory speed),\n"
    "timing_spread (worst / best of the five timings), table_kib, kernel_path (the kernel\n"
    "version timed and re-measured: x86-64-v4 = AVX-512 intrinsics, chosen wherever the CPU has\n"
    "them, x86-64-v3 = AVX2 + FMA intrinsics, chosen otherwise where the CPU has those,\n"
    "portable = compiler-vectorized loops); and PLOT.png, worst error against\n"
    "throughput (log-log) with the baselines and the budget.\n"
    "  --quick   fewer check samples, and (unless --variants says otherwise) only the default,\n"
    "            rank-1 and loose-x8 (a smoke run)\n"
    "  --variants LIST  the variants to measure beside the default, comma-separated names from\n"
    "            the list above, or 'all' (default: all; with --quick: rank-1,loose-x8)\n"
    "  --default-lut S.lut  take the default configuration from a file `brdf bake` wrote for\n"
    "            this scene instead of baking it again (bands and material names must match)\n"
    "  --no-variants  measure the default configuration only\n";

// The comma-separated --variants list; "all" (or no list) is every variant.
std::optional<std::vector<std::string>> variant_list(const Args& args) {
  const auto v = args.get("variants");
  if (args.has("no-variants")) {
    if (v) throw UsageError("--no-variants and --variants exclude each other");
    return std::vector<std::string>{};
  }
  if (!v) return std::nullopt;
  if (*v == "all") return bench::variant_names();
  std::vector<std::string> names;
  for (std::size_t at = 0; at < v->size();) {
    const std::size_t comma = std::min(v->find(',', at), v->size());
    names.push_back(v->substr(at, comma - at));
    at = comma + 1;
  }
  return names;
}

int run_bench(int argc, char** argv) {
  Args args(argc, argv,
            {"scene", "json", "png", "pixels", "seconds", "mbk-model", "default-lut", "variants"},
            {"quick", "no-variants"});
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const std::string json_path = args.require("json");
  const bake::Scene scene = bake::read_scene(args.require("scene"));
  bench::BenchOptions o;
  o.pixels = static_cast<std::size_t>(args.integer("pixels", 2048));
  o.min_seconds = args.number("seconds", 0.5);
  o.quick = args.has("quick");
  o.variants = variant_list(args);
  o.default_lut = args.get("default-lut");
  o.mbk_model_path = args.get("mbk-model")
                         .value_or(scene.source.substr(0, scene.source.find_last_of('/') + 1) +
                                   "../materials/rough_nickel_mbk.toml");
  o.log = &std::cerr;
  bench::BenchResult r;
  try {
    r = bench::run_bench(scene, o);
  } catch (const bench::BenchError& e) { throw UsageError(e.what()); }
  std::fputs(bench::format_bench_table(r).c_str(), stdout);
  std::ofstream js(json_path);
  if (!js) throw UsageError("cannot write " + json_path);
  js << bench::bench_json(r);
  if (auto png = args.get("png")) {
    try {
      bench::write_bench_png(r, *png);
    } catch (const bench::BenchError& e) { throw UsageError(e.what()); }
  }
  return 0;
}

const Registration reg{
    {"bench", "speed against error of table configurations (JSON, PNG)", &run_bench}};

}  // namespace
}  // namespace brdf::cli
