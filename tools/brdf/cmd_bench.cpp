// `brdf bench`: speed against error of correction-table configurations (one core), beside
// direct double-precision evaluation and a memory copy of the same bytes.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <iostream>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lut/bake/baker.h"
#include "lut/bake/check.h"
#include "lut/bake/reference.h"
#include "lut/bake/scene.h"
#include "lut/io/model_toml.h"
#include "lut/physics/constants.h"
#include "lut/physics/radiometry.h"
#include "lut/runtime/interpolation.h"
#include "lut/runtime/kernel.h"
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

struct Row {
  std::string name;
  bool is_default = false;
  double samples_per_s = 0, worst = 0, rms = 0, rel = 0, vs_ct = 0, vs_mbk = 0, memcpy_ratio = 0,
         kib = 0;
  double spread = 1;
  long n_samples = 0;
  rt::KernelPath path = rt::KernelPath::kPortable;
};

void plot(const std::vector<Row>& rows, double ct_rate, double mbk_rate, double memcpy_rate,
          double budget, const std::string& path) {
  const int W = 1000, H = 700, L = 110, R = 40, T = 50, B = 90;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double xmin = std::log10(std::min(mbk_rate, ct_rate)) - 0.3, xmax = std::log10(memcpy_rate) + 0.3;
  double ymin = std::log10(budget) - 2, ymax = std::log10(budget) + 2;
  for (const auto& r : rows) {
    ymin = std::min(ymin, std::log10(std::max(r.worst, 1e-9)) - 0.3);
    ymax = std::max(ymax, std::log10(std::max(r.worst, 1e-9)) + 0.3);
  }
  auto X = [&](double v) {
    return L + static_cast<int>((std::log10(v) - xmin) / (xmax - xmin) * (W - L - R));
  };
  auto Y = [&](double v) {
    return T +
           static_cast<int>((ymax - std::log10(std::max(v, 1e-9))) / (ymax - ymin) * (H - T - B));
  };
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200);
  for (int e = static_cast<int>(std::ceil(xmin)); e <= static_cast<int>(std::floor(xmax)); ++e) {
    const int x = X(std::pow(10.0, e));
    cv::line(img, {x, T}, {x, H - B}, grey, 1);
    cv::putText(img, "1e" + std::to_string(e), {x - 20, H - B + 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                black, 1);
  }
  for (int e = static_cast<int>(std::ceil(ymin)); e <= static_cast<int>(std::floor(ymax)); ++e) {
    const int y = Y(std::pow(10.0, e));
    cv::line(img, {L, y}, {W - R, y}, grey, 1);
    cv::putText(img, "1e" + std::to_string(e), {L - 60, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                black, 1);
  }
  cv::rectangle(img, {L, T}, {W - R, H - B}, black, 1);
  const int yb = Y(budget);
  cv::line(img, {L, yb}, {W - R, yb}, cv::Scalar(0, 0, 220), 1);
  cv::putText(img, "budget", {W - R - 70, yb - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 220), 1);
  const std::pair<double, std::string> lines[] = {
      {ct_rate, "direct CT"}, {mbk_rate, "direct MBK"}, {memcpy_rate, "memcpy"}};
  int label_row = 0;  // staggered: the two direct baselines are often close together
  const int label_right = W - R - 4;
  for (const auto& [rate, label] : lines) {
    const int x = X(rate);
    cv::line(img, {x, T}, {x, H - B}, cv::Scalar(160, 90, 0), 1);
    int base = 0;
    const int w = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base).width;
    cv::putText(img, label, {std::min(x + 4, label_right - w), T + 18 + 18 * label_row++},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(160, 90, 0), 1);
  }
  // The two speed targets of the default configuration, dashed: 1e8 samples/s and a tenth of
  // the memcpy rate (within 10x of its time).
  const cv::Scalar target(0, 140, 0);
  const std::pair<double, std::string> targets[] = {{1e8, "1e8/s target"},
                                                    {memcpy_rate / 10, "memcpy/10 target"}};
  for (const auto& [rate, label] : targets) {
    const int x = X(rate);
    for (int y = T; y < H - B; y += 12)
      cv::line(img, {x, y}, {x, std::min(y + 6, H - B)}, target, 1);
    int base = 0;
    const int w = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base).width;
    cv::putText(img, label, {std::min(x + 4, label_right - w), H - B - 10 - 18 * (label_row++ % 2)},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, target, 1);
  }
  // Points, then their labels where they overlap no other label or point (configurations often
  // lie close together): the first free place of a ring of candidates around the point.
  std::vector<cv::Rect> taken;
  for (const auto& r : rows) {
    const cv::Point pt{X(r.samples_per_s), Y(r.worst)};
    cv::circle(img, pt, r.is_default ? 7 : 5, r.is_default ? cv::Scalar(0, 140, 0) : black,
               cv::FILLED);
    taken.emplace_back(pt.x - 7, pt.y - 7, 15, 15);
  }
  for (const auto& r : rows) {
    const cv::Point pt{X(r.samples_per_s), Y(r.worst)};
    int base = 0;
    const cv::Size sz = cv::getTextSize(r.name, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base);
    cv::Point at{pt.x + 8, pt.y - 6};
    bool placed = false;
    for (int ring = 0; ring < 8 && !placed; ++ring)
      for (const int side : {1, -1})
        for (const int dy : {-6 - 16 * ring, 14 + 16 * ring}) {
          const cv::Point p{side > 0 ? pt.x + 8 : pt.x - 8 - sz.width, pt.y + dy};
          const cv::Rect box(p.x, p.y - sz.height, sz.width, sz.height + base);
          const bool inside =
              box.x > L && box.x + box.width < W - R && box.y > T && box.y + box.height < H - B;
          const bool free = std::none_of(taken.begin(), taken.end(),
                                         [&](const cv::Rect& t) { return (t & box).area() > 0; });
          if (!placed && inside && free) {
            at = p;
            taken.push_back(box);
            placed = true;
          }
        }
    if (placed && std::abs(at.y - pt.y) > 16)  // a label moved away: a leader line to its point
      cv::line(img, pt, {at.x + (at.x > pt.x ? 0 : sz.width), at.y - sz.height / 2}, grey, 1);
    cv::putText(img, r.name, at, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1);
  }
  cv::putText(img, "throughput (pixel-band samples/s, one core)", {W / 2 - 200, H - 30},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1);
  cv::putText(img, "worst recovered-temperature error (K)", {10, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
              black, 1);
  if (!cv::imwrite(path, img)) throw UsageError("cannot write " + path);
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
  const auto pixels = static_cast<std::size_t>(args.integer("pixels", 2048));
  const double min_s = args.number("seconds", 0.5);
  const bool quick = args.has("quick");
  if (pixels < 16) throw UsageError("--pixels must be at least 16");
  std::string mbk_path;
  if (auto m = args.get("mbk-model")) {
    mbk_path = *m;
  } else {
    std::string dir = scene.source.substr(0, scene.source.find_last_of('/') + 1);
    mbk_path = dir + "../materials/rough_nickel_mbk.toml";
  }
  const bake::Reference ref(scene);

  struct Config {
    std::string name;
    bake::BakeOptions opt;
    bool is_default = false;
    rt::KernelPath path = rt::best_kernel_path();
    bool default_table = false;  // the default's table, not a bake of its own
  };
  std::vector<Config> configs;
  bake::BakeOptions base;  // the defaults of `brdf bake`
  if (quick) base.check = bake::CheckOptions{4, 10, 2, 1};
  base.log = &std::cerr;
  configs.push_back({"default", base, true});
  // The variants, by name (each a change of the baker's options).
  const auto variant = [&](const char* name, auto&& change) {
    Config c{name, base};
    change(c.opt);
    return c;
  };
  const std::vector<Config> all_variants{
      variant("rank-1", [](bake::BakeOptions& o) { o.max_rank = 1; }),
      variant("loose-x8", [](bake::BakeOptions& o) { o.share_scale = 8.0; }),
      variant("tight-x0.25", [](bake::BakeOptions& o) { o.share_scale = 0.25; }),
      variant("bt-16-per-octave", [](bake::BakeOptions& o) { o.force_bt_shift = 19; }),
      variant("all-tables", [](bake::BakeOptions& o) { o.force_table = true; }),
      Config{"portable-kernel", base, false, rt::KernelPath::kPortable, true},
      Config{"x86-64-v3-kernel", base, false, rt::KernelPath::kX86V3, true},
  };
  std::string wanted = quick ? "rank-1,loose-x8" : "all";
  if (auto v = args.get("variants")) wanted = *v;
  if (args.has("no-variants")) {
    if (args.get("variants")) throw UsageError("--no-variants and --variants exclude each other");
    wanted.clear();
  }
  if (wanted == "all") {
    configs.insert(configs.end(), all_variants.begin(), all_variants.end());
  } else {
    for (std::size_t at = 0; at < wanted.size();) {
      const std::size_t comma = std::min(wanted.find(',', at), wanted.size());
      const std::string name = wanted.substr(at, comma - at);
      at = comma + 1;
      const auto it = std::find_if(all_variants.begin(), all_variants.end(),
                                   [&](const Config& c) { return c.name == name; });
      if (it == all_variants.end())
        throw UsageError(
            "--variants: unknown variant '" + name +
            "' (rank-1, loose-x8, tight-x0.25, bt-16-per-octave, all-tables, portable-kernel, "
            "x86-64-v3-kernel, or all)");
      if (std::none_of(configs.begin(), configs.end(),
                       [&](const Config& c) { return c.name == name; }))
        configs.push_back(*it);
    }
  }

  // A kernel path this CPU (or this build) does not run cannot be timed: said, and left out.
  for (auto it = configs.begin(); it != configs.end();) {
    if (rt::kernel_path_available(it->path)) {
      ++it;
      continue;
    }
    std::fprintf(stderr, "bench: skipping '%s': this CPU does not run the %s kernel\n",
                 it->name.c_str(), rt::kernel_path_name(it->path));
    it = configs.erase(it);
  }

  std::vector<Row> rows;
  std::vector<bake::BakeResult> results;
  for (const Config& c : configs) {
    if (c.is_default && args.get("default-lut")) {
      // The default configuration from a file `brdf bake` wrote for this scene (no re-bake).
      const std::string path = *args.get("default-lut");
      bake::BakeResult r;
      r.table = rt::load_table_file(path);
      if (r.table.bands() != scene.bands.size() ||
          r.table.materials.size() != scene.materials.size())
        throw UsageError(path + " was not baked from " + scene.source +
                         " (bands or materials differ)");
      for (std::size_t m = 0; m < scene.materials.size(); ++m)
        if (r.table.materials[m].name != scene.materials[m].name)
          throw UsageError(path + ": material " + std::to_string(m) + " is not '" +
                           scene.materials[m].name + "'");
      std::fprintf(stderr, "bench: configuration 'default' from %s\n", path.c_str());
      results.push_back(std::move(r));
      continue;
    }
    if (c.default_table) {  // the default's table, run by another kernel path
      results.push_back(results.front());
      continue;
    }
    std::fprintf(stderr, "bench: baking configuration '%s'\n", c.name.c_str());
    results.push_back(bake::bake(scene, c.opt, ref));
  }
  const rt::CorrectionTable& def = results.front().table;
  const Workload w = make_workload(ref, def, pixels);
  const double samples = static_cast<double>(w.pixels * w.bands);

  // (b) memcpy of the same bytes: 4 bytes in and 16 bytes out per sample, timed in turns with
  // each configuration's kernel (kernel_seconds).
  const std::size_t bytes = w.pixels * w.bands * 20;
  std::vector<unsigned char> src(bytes, 1), dst(bytes, 0);
  const auto copy = [&] {
    std::memcpy(dst.data(), src.data(), bytes);
    asm volatile("" ::: "memory");
  };
  double memcpy_s = 1e300;  // the best over every configuration's turns

  // (a) direct evaluation.
  std::size_t ct_m = scene.materials.size();
  for (std::size_t m = 0; m < scene.materials.size(); ++m)
    if (scene.materials[m].model->info().name.rfind("cook-torrance", 0) == 0) {
      ct_m = m;
      break;
    }
  if (ct_m == scene.materials.size())
    throw UsageError(scene.source + " has no cook-torrance material for the direct baseline");
  const std::size_t direct_pixels = std::min<std::size_t>(w.pixels, quick ? 8 : 32);
  std::fprintf(stderr, "bench: direct evaluation of '%s' (%s)\n",
               scene.materials[ct_m].name.c_str(),
               scene.materials[ct_m].model->info().name.c_str());
  const double ct_sps = 1.0 / direct_seconds_per_sample(*scene.materials[ct_m].model, ref, def,
                                                        ct_m, w, direct_pixels, min_s);
  std::vector<double> centres;
  for (const auto& b : scene.bands) centres.push_back(b.center_um);
  const auto mbk = io::make_model(io::read_model_file(mbk_path), centres);
  std::fprintf(stderr, "bench: direct evaluation of %s (%s)\n", mbk_path.c_str(),
               mbk->info().name.c_str());
  const double mbk_sps =
      1.0 / direct_seconds_per_sample(*mbk, ref, def, ct_m, w,
                                      std::min<std::size_t>(direct_pixels, 8), min_s);

  std::vector<float> sink;
  for (std::size_t i = 0; i < configs.size(); ++i) {
    const rt::CorrectionTable& t = results[i].table;
    const AlternatingTiming timing = kernel_seconds(t, configs[i].path, w, min_s, sink, copy);
    const double s = timing.a_s, spread = timing.a_spread;
    memcpy_s = std::min(memcpy_s, timing.b_s);
    Row r;
    r.name = configs[i].name;
    r.path = configs[i].path;
    r.is_default = configs[i].is_default;
    r.samples_per_s = samples / s;
    // Fresh samples (seed 2, as `brdf lut-check`), not the bake's own acceptance check.
    bake::CheckOptions co = quick ? bake::CheckOptions{3, 8, 1, 2} : bake::CheckOptions{};
    co.seed = 2;
    co.path = configs[i].path;
    std::fprintf(stderr, "bench: re-measuring configuration '%s'\n", configs[i].name.c_str());
    const bake::ErrorStats e = bake::measure_table(ref, t, co);
    r.spread = spread;
    r.n_samples = e.n_samples;
    r.worst = e.worst_bt_K;
    r.rms = e.rms_bt_K();
    r.rel = e.worst_rel_radiance;
    r.vs_ct = r.samples_per_s / ct_sps;
    r.vs_mbk = r.samples_per_s / mbk_sps;
    r.memcpy_ratio = s / timing.b_s;  // against the copy timed in turns with this kernel
    r.kib = static_cast<double>(bake::table_bytes(t)) / 1024.0;
    rows.push_back(r);
  }

  std::printf(
      "%zu pixels x %zu bands, one core, kernel path %s; memcpy %.3g GB/s (%.3g samples/s at 20 "
      "B)\n",
      w.pixels, w.bands, rt::kernel_path_name(rt::best_kernel_path()),
      static_cast<double>(bytes) / memcpy_s / 1e9, samples / memcpy_s);
  std::printf("direct double evaluation: %s %.4g samples/s, %s %.4g samples/s\n",
              scene.materials[ct_m].model->info().name.c_str(), ct_sps, mbk->info().name.c_str(),
              mbk_sps);
  std::printf("%-18s %7s %12s %7s %11s %11s %11s %9s %10s %8s %9s  %s\n", "configuration",
              "default", "samples/s", "spread", "worst K", "rms K", "rel rad", "vs CT", "vs MBK",
              "memcpy x", "KiB", "kernel");
  for (const auto& r : rows)
    std::printf("%-18s %7s %12.4g %7.3f %11.3g %11.3g %11.3g %9.3g %10.3g %8.3g %9.1f  %s\n",
                r.name.c_str(), r.is_default ? "yes" : "", r.samples_per_s, r.spread, r.worst,
                r.rms, r.rel, r.vs_ct, r.vs_mbk, r.memcpy_ratio, r.kib,
                rt::kernel_path_name(r.path));

  std::ofstream js(json_path);
  if (!js) throw UsageError("cannot write " + json_path);
  js << "[\n";
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Row& r = rows[i];
    char buf[1024];
    std::snprintf(
        buf, sizeof buf,
        "  {\"name\": \"%s\", \"default\": %s, \"samples_per_s\": %.6g, \"worst_bt_error_K\": "
        "%.6g, "
        "\"rms_bt_error_K\": %.6g, \"worst_rel_radiance_error\": %.6g, \"speedup_vs_direct_ct\": "
        "%.6g, "
        "\"speedup_vs_direct_mbk\": %.6g, \"memcpy_time_ratio\": %.6g, \"timing_spread\": %.4g, "
        "\"n_check_samples\": %ld, \"table_kib\": %.6g, \"kernel_path\": \"%s\"}%s\n",
        r.name.c_str(), r.is_default ? "true" : "false", r.samples_per_s, r.worst, r.rms, r.rel,
        r.vs_ct, r.vs_mbk, r.memcpy_ratio, r.spread, r.n_samples, r.kib,
        rt::kernel_path_name(r.path), i + 1 < rows.size() ? "," : "");
    js << buf;
  }
  js << "]\n";
  if (auto png = args.get("png"))
    plot(rows, ct_sps, mbk_sps, samples / memcpy_s, scene.budget_bt_K, *png);
  return 0;
}

const Registration reg{
    {"bench", "speed against error of table configurations (JSON, PNG)", &run_bench}};

}  // namespace
}  // namespace brdf::cli
