// `brdf bench`'s measurements (lut/bench/bench.h): the workload, the timings in turns with the
// memcpy baseline, the direct double-precision chain, the configurations and their reports.
#include "lut/bench/bench.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <ostream>
#include <random>
#include <span>
#include <string>
#include <vector>

#include "lut/bake/baker.h"
#include "lut/bake/check.h"
#include "lut/bake/reference.h"
#include "lut/io/model_toml.h"
#include "lut/physics/constants.h"
#include "lut/physics/radiometry.h"
#include "lut/runtime/interpolation.h"
#include "lut/runtime/kernel.h"
#include "lut/util/json_writer.h"

namespace brdf::bench {
namespace {

double now_s() {
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

struct Workload {
  std::size_t pixels = 0, bands = 0;
  std::vector<std::array<double, 3>> wi, ws;
  std::vector<std::uint32_t> material;
  std::vector<float> radiance;  // pixels x bands
};

Workload make_workload(const bake::Reference& ref, const rt::CorrectionTable& t,
                       std::size_t pixels) {
  Workload w;
  w.pixels = pixels;
  w.bands = ref.bands();
  const rt::Corrector k(t);
  std::mt19937_64 rng(2024);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<float> ls(w.bands), eps(w.bands);
  for (std::size_t p = 0; p < pixels; ++p) {
    const double ti = t.theta_i_lo + (t.theta_i_hi - t.theta_i_lo) * u(rng);
    const bool near_spec = u(rng) < 0.1 && ti <= t.theta_s_hi;
    const double ts = near_spec ? ti : t.theta_s_hi * std::sqrt(u(rng));
    const double ph = near_spec ? phys::kPi * (1 - 0.02 * u(rng)) : phys::kTwoPi * u(rng);
    w.wi.push_back({std::sin(ti), 0.0, std::cos(ti)});
    w.ws.push_back({std::sin(ts) * std::cos(ph), std::sin(ts) * std::sin(ph), std::cos(ts)});
    const auto m = static_cast<std::uint32_t>(u(rng) * static_cast<double>(t.materials.size())) %
                   static_cast<std::uint32_t>(t.materials.size());
    w.material.push_back(m);
    const rt::PixelGeometry g = rt::prepare_geometry(w.wi.back().data(), w.ws.back().data());
    k.solar_radiance(g, m, ls);
    k.emissivity(g, m, eps);
    const double T = ref.scene().object_T_lo_K +
                     (ref.scene().object_T_hi_K - ref.scene().object_T_lo_K) * u(rng);
    for (std::size_t b = 0; b < w.bands; ++b)
      w.radiance.push_back(
          static_cast<float>(ref.forward(b, ls[b], 1.0 - static_cast<double>(eps[b]), T)));
  }
  return w;
}

// Seconds per pass of `run`, repeated for at least `at_least` seconds.
template <class F>
double seconds_per_pass(F&& run, double at_least) {
  long reps = 0;
  const double t0 = now_s();
  double t1 = t0;
  do {
    run();
    ++reps;
    t1 = now_s();
  } while (t1 - t0 < at_least);
  return (t1 - t0) / static_cast<double>(reps);
}

// Seconds per pass of `run`: three timings, each repeating it for at least `min_s`; the best,
// and the spread (worst / best) in *spread.
template <class F>
double time_per_pass(F&& run, double min_s, double* spread = nullptr) {
  double best = 1e300, worst = 0;
  for (int trial = 0; trial < 3; ++trial) {
    const double per = seconds_per_pass(run, min_s);
    best = std::min(best, per);
    worst = std::max(worst, per);
  }
  if (spread != nullptr) *spread = worst / best;
  return best;
}

// Seconds per pass of `a` and of `b`, timed in alternation: `rounds` rounds, each repeating a
// for >= min_s, then b for >= min_s / 2; the best of each, and a's spread (worst / best). Taken
// in turns, the ratio of the two does not depend on when the machine (shared, its speed drifting
// by up to 1.5x from one minute to the next) was fast.
struct AlternatingTiming {
  double a_s = 0, b_s = 0, a_spread = 1;
};
template <class A, class B>
AlternatingTiming time_alternating(A&& a, B&& b, double min_s, int rounds = 5) {
  AlternatingTiming r{1e300, 1e300, 1};
  double a_worst = 0;
  for (int i = 0; i < rounds; ++i) {
    const double ta = seconds_per_pass(a, min_s);
    r.a_s = std::min(r.a_s, ta);
    a_worst = std::max(a_worst, ta);
    r.b_s = std::min(r.b_s, seconds_per_pass(b, 0.5 * min_s));
  }
  r.a_spread = a_worst / r.a_s;
  return r;
}

// The kernel's seconds per pass over the workload, timed in alternation with `copy` (the memcpy
// baseline): AlternatingTiming a = kernel, b = copy.
template <class Copy>
AlternatingTiming kernel_seconds(const rt::CorrectionTable& t, rt::KernelPath path,
                                 const Workload& w, double min_s, std::vector<float>& sink,
                                 Copy&& copy) {
  const rt::Corrector k(t, path);
  const std::size_t nb = w.bands;
  std::vector<float> e(w.pixels * nb), tt(w.pixels * nb), gl(w.pixels * nb), d(w.pixels * nb);
  std::vector<std::uint32_t> flags(w.pixels);
  const AlternatingTiming s = time_alternating(
      [&] {
        for (std::size_t p = 0; p < w.pixels; ++p) {
          const rt::PixelGeometry g = rt::prepare_geometry(w.wi[p].data(), w.ws[p].data());
          const std::size_t o = p * nb;
          flags[p] = k.correct_pixel(
              std::span<const float>(w.radiance.data() + o, nb), g, w.material[p],
              {std::span<float>(e.data() + o, nb), std::span<float>(tt.data() + o, nb),
               std::span<float>(gl.data() + o, nb), std::span<float>(d.data() + o, nb)});
        }
      },
      copy, min_s);
  sink.assign(tt.begin(), tt.begin() + static_cast<std::ptrdiff_t>(nb));
  return s;
}

// Direct double-precision chain for one model over `pixels` pixels of the workload; returns
// seconds per pixel-band sample.
double direct_seconds_per_sample(const phys::BrdfModel& model, const bake::Reference& ref,
                                 const rt::CorrectionTable& t, std::size_t material_for_eps,
                                 const Workload& w, std::size_t pixels, double min_s) {
  const std::size_t nb = w.bands;
  const rt::MaterialTable& mt = t.materials[material_for_eps];
  std::vector<double> eps_values(std::size_t{mt.eps.rows} * nb);
  for (std::uint32_t r = 0; r < mt.eps.rows; ++r)
    for (std::size_t b = 0; b < nb; ++b)
      eps_values[r * nb + b] = mt.eps.value(r, static_cast<std::uint32_t>(b));
  std::vector<double> out(4 * nb);
  double sink = 0;
  const double s = time_per_pass(
      [&] {
        for (std::size_t p = 0; p < pixels; ++p) {
          const phys::Vec3 wi{w.wi[p][0], w.wi[p][1], w.wi[p][2]},
              ws{w.ws[p][0], w.ws[p][1], w.ws[p][2]};
          const phys::ScatterGeometry g = phys::make_scatter_geometry(wi, ws);
          const double ts = std::acos(std::clamp(ws.z, -1.0, 1.0));
          const rt::Stencil st = mt.emissivity == rt::EmissivityKind::kTable
                                     ? rt::axis_stencil(mt.axis_theta_s, ts)
                                     : rt::Stencil{0, 1, {1, 0, 0, 0}, false};
          for (std::size_t b = 0; b < nb; ++b) {
            const bake::BandConstants& c = ref.band(b);
            double eps = 0;
            for (std::uint32_t j = 0; j < st.count; ++j)
              eps += st.w[j] * eps_values[(st.first + j) * nb + b];
            const double rho = 1 - eps;
            const double ls = c.sun * g.cos_theta_i * model.eval(g, c.band.center_um);
            const double lp = w.radiance[p * nb + b];
            const bake::Reference::Inverse inv = ref.invert(b, lp, ls, rho, g.cos_theta_i);
            out[b] = inv.emission;
            out[nb + b] = inv.temperature_K;
            out[2 * nb + b] = inv.glint;
            out[3 * nb + b] = inv.lambertian_delta_K;
          }
          sink += out[nb];
        }
      },
      min_s);
  if (sink == 12345.678) std::puts("");  // keep the work observable
  return s / static_cast<double>(pixels * nb);
}

// A configuration: a change of the baker's options, or the default's table on another kernel
// path.
struct Config {
  std::string name;
  bake::BakeOptions opt;
  bool is_default = false;
  rt::KernelPath path = rt::best_kernel_path();
  bool default_table = false;  // the default's table, not a bake of its own
};

// The variants, by name, in variant_names() order.
std::vector<Config> all_variants(const bake::BakeOptions& base) {
  const auto variant = [&](const char* name, auto&& change) {
    Config c{name, base};
    change(c.opt);
    return c;
  };
  return {
      variant("rank-1", [](bake::BakeOptions& o) { o.max_rank = 1; }),
      variant("loose-x8", [](bake::BakeOptions& o) { o.share_scale = 8.0; }),
      variant("tight-x0.25", [](bake::BakeOptions& o) { o.share_scale = 0.25; }),
      variant("bt-16-per-octave", [](bake::BakeOptions& o) { o.force_bt_shift = 19; }),
      variant("all-tables", [](bake::BakeOptions& o) { o.force_table = true; }),
      Config{"portable-kernel", base, false, rt::KernelPath::kPortable, true},
      Config{"x86-64-v3-kernel", base, false, rt::KernelPath::kX86V3, true},
  };
}

// The default, then the wanted variants (each once, in the order asked), less those whose
// kernel path this CPU (or this build) does not run: those are said in *notes and left out.
std::vector<Config> chosen_configurations(const BenchOptions& o, const bake::BakeOptions& base,
                                          std::vector<std::string>* notes) {
  std::vector<Config> configs{{"default", base, true}};
  const std::vector<Config> variants = all_variants(base);
  std::vector<std::string> wanted;
  if (o.variants)
    wanted = *o.variants;
  else if (o.quick)
    wanted = {"rank-1", "loose-x8"};
  else
    wanted = variant_names();
  for (const std::string& name : wanted) {
    const auto it = std::find_if(variants.begin(), variants.end(),
                                 [&](const Config& c) { return c.name == name; });
    if (it == variants.end()) {
      std::string known;
      for (const auto& n : variant_names()) known += n + ", ";
      throw BenchError("--variants: unknown variant '" + name + "' (" + known + "or all)");
    }
    if (std::none_of(configs.begin(), configs.end(),
                     [&](const Config& c) { return c.name == name; }))
      configs.push_back(*it);
  }
  for (auto it = configs.begin(); it != configs.end();) {
    if (rt::kernel_path_available(it->path)) {
      ++it;
      continue;
    }
    notes->push_back("skipping '" + it->name + "': this CPU does not run the " +
                     rt::kernel_path_name(it->path) + " kernel");
    it = configs.erase(it);
  }
  return configs;
}

// The default configuration from a file `brdf bake` wrote for this scene (no re-bake).
bake::BakeResult default_from_file(const bake::Scene& scene, const std::string& path) {
  bake::BakeResult r;
  r.table = rt::load_table_file(path);
  if (r.table.bands() != scene.bands.size() || r.table.materials.size() != scene.materials.size())
    throw BenchError(path + " was not baked from " + scene.source + " (bands or materials differ)");
  for (std::size_t m = 0; m < scene.materials.size(); ++m)
    if (r.table.materials[m].name != scene.materials[m].name)
      throw BenchError(path + ": material " + std::to_string(m) + " is not '" +
                       scene.materials[m].name + "'");
  return r;
}

// Each configuration's table, in order: baked, read from --default-lut, or the default's.
std::vector<bake::BakeResult> configuration_tables(const bake::Scene& scene,
                                                   const bake::Reference& ref,
                                                   const std::vector<Config>& configs,
                                                   const BenchOptions& o) {
  std::vector<bake::BakeResult> results;
  for (const Config& c : configs) {
    if (c.is_default && o.default_lut) {
      if (o.log) *o.log << "bench: configuration 'default' from " << *o.default_lut << "\n";
      results.push_back(default_from_file(scene, *o.default_lut));
    } else if (c.default_table) {  // the default's table, run by another kernel path
      results.push_back(results.front());
    } else {
      if (o.log) *o.log << "bench: baking configuration '" << c.name << "'\n";
      results.push_back(bake::bake(scene, c.opt, ref));
    }
  }
  return results;
}

// The scene's first cook-torrance material: the direct Cook-Torrance baseline.
std::size_t cook_torrance_material(const bake::Scene& scene) {
  for (std::size_t m = 0; m < scene.materials.size(); ++m)
    if (scene.materials[m].model->info().name.rfind("cook-torrance", 0) == 0) return m;
  throw BenchError(scene.source + " has no cook-torrance material for the direct baseline");
}

// The memcpy baseline: 4 bytes in and 16 bytes out per sample.
struct MemcpyBaseline {
  explicit MemcpyBaseline(std::size_t samples) : src(samples * 20, 1), dst(samples * 20, 0) {}
  void operator()() {
    std::memcpy(dst.data(), src.data(), src.size());
    asm volatile("" ::: "memory");
  }
  std::vector<unsigned char> src, dst;
};

// One configuration's row: its kernel timed in turns with the copy, its error re-measured on
// fresh samples (seed 2, as `brdf lut-check`), not the bake's own acceptance check.
ConfigurationResult measure_configuration(const Config& c, const rt::CorrectionTable& t,
                                          const bake::Reference& ref, const Workload& w,
                                          const BenchOptions& o, MemcpyBaseline& copy,
                                          double* memcpy_s) {
  std::vector<float> sink;
  const AlternatingTiming timing = kernel_seconds(t, c.path, w, o.min_seconds, sink, copy);
  *memcpy_s = std::min(*memcpy_s, timing.b_s);
  ConfigurationResult r;
  r.name = c.name;
  r.path = c.path;
  r.is_default = c.is_default;
  r.samples_per_s = static_cast<double>(w.pixels * w.bands) / timing.a_s;
  r.timing_spread = timing.a_spread;
  bake::CheckOptions co = o.quick ? bake::CheckOptions{3, 8, 1, 2} : bake::CheckOptions{};
  co.seed = 2;
  co.path = c.path;
  if (o.log) *o.log << "bench: re-measuring configuration '" << c.name << "'\n";
  const bake::ErrorStats e = bake::measure_table(ref, t, co);
  r.n_check_samples = e.n_samples;
  r.worst_bt_error_K = e.worst_bt_K;
  r.rms_bt_error_K = e.rms_bt_K();
  r.worst_rel_radiance_error = e.worst_rel_radiance;
  r.memcpy_time_ratio = timing.a_s / timing.b_s;  // against the copy timed in turns with it
  r.table_kib = static_cast<double>(bake::table_bytes(t)) / 1024.0;
  return r;
}

}  // namespace

const std::vector<std::string>& variant_names() {
  static const std::vector<std::string> names{"rank-1",           "loose-x8",   "tight-x0.25",
                                              "bt-16-per-octave", "all-tables", "portable-kernel",
                                              "x86-64-v3-kernel"};
  return names;
}

BenchResult run_bench(const bake::Scene& scene, const BenchOptions& o) {
  if (o.pixels < 16) throw BenchError("--pixels must be at least 16");
  const bake::Reference ref(scene);
  bake::BakeOptions base;  // the defaults of `brdf bake`
  if (o.quick) base.check = bake::CheckOptions{4, 10, 2, 1};
  base.log = o.log;
  BenchResult out;
  const std::vector<Config> configs = chosen_configurations(o, base, &out.notes);
  if (o.log)
    for (const auto& n : out.notes) *o.log << "bench: " << n << "\n";
  const std::vector<bake::BakeResult> results = configuration_tables(scene, ref, configs, o);
  const rt::CorrectionTable& def = results.front().table;
  const Workload w = make_workload(ref, def, o.pixels);
  out.pixels = w.pixels;
  out.bands = w.bands;
  out.budget_bt_K = scene.budget_bt_K;

  // (a) direct evaluation.
  const std::size_t ct_m = cook_torrance_material(scene);
  const std::size_t direct_pixels = std::min<std::size_t>(w.pixels, o.quick ? 8 : 32);
  out.ct_model = scene.materials[ct_m].model->info().name;
  if (o.log)
    *o.log << "bench: direct evaluation of '" << scene.materials[ct_m].name << "' (" << out.ct_model
           << ")\n";
  out.direct_ct_samples_per_s =
      1.0 / direct_seconds_per_sample(*scene.materials[ct_m].model, ref, def, ct_m, w,
                                      direct_pixels, o.min_seconds);
  std::vector<double> centres;
  for (const auto& b : scene.bands) centres.push_back(b.center_um);
  const auto mbk = io::make_model(io::read_model_file(o.mbk_model_path), centres);
  out.mbk_model = mbk->info().name;
  if (o.log)
    *o.log << "bench: direct evaluation of " << o.mbk_model_path << " (" << out.mbk_model << ")\n";
  out.direct_mbk_samples_per_s =
      1.0 / direct_seconds_per_sample(*mbk, ref, def, ct_m, w,
                                      std::min<std::size_t>(direct_pixels, 8), o.min_seconds);

  // (b) memcpy of the same bytes, timed in turns with each configuration's kernel; the best over
  // every configuration's turns.
  MemcpyBaseline copy(w.pixels * w.bands);
  double memcpy_s = 1e300;
  for (std::size_t i = 0; i < configs.size(); ++i) {
    ConfigurationResult r =
        measure_configuration(configs[i], results[i].table, ref, w, o, copy, &memcpy_s);
    r.speedup_vs_direct_ct = r.samples_per_s / out.direct_ct_samples_per_s;
    r.speedup_vs_direct_mbk = r.samples_per_s / out.direct_mbk_samples_per_s;
    out.configurations.push_back(r);
  }
  out.memcpy_bytes_per_s = static_cast<double>(copy.src.size()) / memcpy_s;
  out.memcpy_samples_per_s = static_cast<double>(w.pixels * w.bands) / memcpy_s;
  return out;
}

std::string format_bench_table(const BenchResult& r) {
  std::string s;
  char line[512];
  std::snprintf(line, sizeof line,
                "%zu pixels x %zu bands, one core, kernel path %s; memcpy %.3g GB/s (%.3g "
                "samples/s at 20 B)\n",
                r.pixels, r.bands, rt::kernel_path_name(rt::best_kernel_path()),
                r.memcpy_bytes_per_s / 1e9, r.memcpy_samples_per_s);
  s += line;
  std::snprintf(line, sizeof line,
                "direct double evaluation: %s %.4g samples/s, %s %.4g samples/s\n",
                r.ct_model.c_str(), r.direct_ct_samples_per_s, r.mbk_model.c_str(),
                r.direct_mbk_samples_per_s);
  s += line;
  std::snprintf(line, sizeof line, "%-18s %7s %12s %7s %11s %11s %11s %9s %10s %8s %9s  %s\n",
                "configuration", "default", "samples/s", "spread", "worst K", "rms K", "rel rad",
                "vs CT", "vs MBK", "memcpy x", "KiB", "kernel");
  s += line;
  for (const auto& c : r.configurations) {
    std::snprintf(line, sizeof line,
                  "%-18s %7s %12.4g %7.3f %11.3g %11.3g %11.3g %9.3g %10.3g %8.3g %9.1f  %s\n",
                  c.name.c_str(), c.is_default ? "yes" : "", c.samples_per_s, c.timing_spread,
                  c.worst_bt_error_K, c.rms_bt_error_K, c.worst_rel_radiance_error,
                  c.speedup_vs_direct_ct, c.speedup_vs_direct_mbk, c.memcpy_time_ratio, c.table_kib,
                  rt::kernel_path_name(c.path));
    s += line;
  }
  return s;
}

std::string bench_json(const BenchResult& r) {
  util::JsonWriter js;
  js.begin_array(/*one_per_line=*/true);
  for (const auto& c : r.configurations) {
    js.begin_object()
        .field("name", c.name)
        .field("default", c.is_default)
        .field("samples_per_s", c.samples_per_s, 6)
        .field("worst_bt_error_K", c.worst_bt_error_K, 6)
        .field("rms_bt_error_K", c.rms_bt_error_K, 6)
        .field("worst_rel_radiance_error", c.worst_rel_radiance_error, 6)
        .field("speedup_vs_direct_ct", c.speedup_vs_direct_ct, 6)
        .field("speedup_vs_direct_mbk", c.speedup_vs_direct_mbk, 6)
        .field("memcpy_time_ratio", c.memcpy_time_ratio, 6)
        .field("timing_spread", c.timing_spread, 4)
        .field("n_check_samples", c.n_check_samples)
        .field("table_kib", c.table_kib, 6)
        .field("kernel_path", rt::kernel_path_name(c.path))
        .end_object();
  }
  js.end_array();
  return js.str();
}

}  // namespace brdf::bench
