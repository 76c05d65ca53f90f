// `brdf demo`: the embedded default. Runs on bundled data only (no input files).
//
// Part 2 (the whole product, end to end): a synthetic flight line (three bundled materials: a
// polished metal in glint, a rough metal, a matte paint; realistic sun and attitude; sensor
// noise), a scene LUT baked for it, the firmware kernel replayed over the cube, validated pixel
// by pixel against the double-precision reference, products, pictures and a report on disk.
//
// Part 1 (seed chapter II): Table 2.1 for a Lambertian surface, then a bundled glossy
// material (polished nickel as a Cook-Torrance surface, n + i kappa of Ni at 8 um from Ordal
// et al. 1987) evaluated over the viewing hemisphere for theta_i = 45 deg: the in-plane slice of
// the radiance fractions (Fig. 6), the part of the hemisphere where the reflected sun exceeds 10%
// of the pupil radiance (Fig. 7), and the brightness-temperature error of the Lambertian
// assumption with the same HDR (Figs. 8-9).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <ctime>
#include <map>
#include <memory>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "host/cube_io.h"
#include "host/demo_site.h"
#include "host/flight_inputs.h"
#include "host/replay.h"
#include "host/synthetic.h"
#include "host/validate.h"
#include "lut/bake/baker.h"
#include "lut/bake/scene.h"
#include "lut/runtime/correction_table.h"

#include "lut/io/model_toml.h"
#include "lut/physics/errors.h"
#include "lut/physics/constants.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "lut/physics/radiometry.h"
#include "lut/physics/reflectance.h"
#include "lut/physics/scene.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {
namespace {

// Polished nickel at 8 um: n, kappa from Ni-Ordal (refractiveindex.info) at 8.0 um; rho_s = 1/4
// undoes eq 72's factor 4 so the surface term alone conserves energy.
const char* kBundledMaterial =
    "model = \"cook-torrance\"\n"
    "rho_s = 0.25\n"
    "rho_d = 0.0\n"
    "m = 0.08\n"
    "n = 7.12\n"
    "kappa = 29.0\n";

// The demo scene's materials (constant n + i kappa at 10 um so that nothing outside the
// repository is needed): nickel (Ordal et al. 1987), aluminium (Rakic 1998), approximately.
const char* kDemoPolished =
    "# Polished nickel: Cook-Torrance (eq 72), Beckmann m = 0.05 rad (a 3 deg lobe)\n"
    "model = \"cook-torrance\"\nrho_s = 0.25\nrho_d = 0.0\nm = 0.05\nn = 7.12\nkappa = 29.0\n";
const char* kDemoRough =
    "# Rough aluminium: Cook-Torrance (eq 72), Beckmann m = 0.3 rad (17 deg)\n"
    "model = \"cook-torrance\"\nrho_s = 0.25\nrho_d = 0.0\nm = 0.3\nn = 25.0\nkappa = 90.0\n";
const char* kDemoPaint =
    "# Matte LWIR paint: Sandford-Robertson (eq 73)\n"
    "model = \"sandford-robertson\"\nrho_v = 0.02\nepsilon0 = 0.92\nb = 0.1\nc = 0.3\n";

const char* kHelp =
    "usage: brdf demo [--out DIR] [--lines N] [--samples N] [--bands N] [--seed S]\n"
    "\n"
    "Runs the product on its embedded default, with no input files.\n"
    "\n"
    "1. Seed chapter II: Table 2.1 (Lambertian radiance fractions at 8 um, theta_i = 45 deg),\n"
    "   then a bundled glossy material (polished nickel, Cook-Torrance, m = 0.08,\n"
    "   n + i kappa = 7.12 + 29i at 8 um) over the viewing hemisphere: the in-plane radiance\n"
    "   fractions (seed Fig. 6), the solid angle where reflected sunlight exceeds 10% of the "
    "pupil\n"
    "   radiance (Fig. 7), and the brightness-temperature error a Lambertian assumption with the\n"
    "   same hemispherical reflectance makes (Figs. 8-9). Scene: T_sun = 5800 K, T_object = 300 "
    "K,\n"
    "   T_atm = 250 K, tau = 1, L_path = 0.\n"
    "2. End to end: writes a scene (three materials: polished nickel, rough aluminium, matte\n"
    "   paint; bands 7.6-12.3 um) and a synthetic flight line (35 N 117 W, 2024-06-21 near noon,\n"
    "   1500 m, heading east, 40 deg FOV, attitude wander and noise, NEdT 0.05 K), bakes the\n"
    "   scene's correction table (brdf bake) for the materials and terrain of a synthetic site\n"
    "   under the line (site/: a DEM GeoTIFF with a Gaussian hill and a planar pyramid, heights\n"
    "   above the WGS-84 ellipsoid by construction; a material map with glossy nickel panels on\n"
    "   the pyramid's sun-facing south face, aluminium roofs, paint and a pond of `none`; the\n"
    "   classes CSV; the pack made by brdf site's library; pictures of the materials and the\n"
    "   shaded DEM), so that each material's domain comes from the facets where it lies; then\n"
    "   replays the cube through the firmware kernel and\n"
    "   validates it against the double-precision reference (brdf validate), then compares the\n"
    "   recovered temperatures with the scene's truth, for the BRDF correction and for the\n"
    "   Lambertian assumption. Everything goes to DIR (default: a fresh ./brdf-demo-out):\n"
    "   site/, scene/, flight/ (cube, nav, materials, truth), demo.lut, products/ (ENVI products, "
    "PNG\n"
    "   pictures) and report.md.\n"
    "\n"
    "  --lines N (160)  --samples N (96)  --bands N (16)  --seed S (20240621)\n"
    "Exit status 0 when the validation is within the table's declared budget, 1 otherwise.\n";

void print_chapter_ii() {
  const phys::SceneConditions cond;
  std::printf("== Seed Table 2.1 ==\n%s\n", phys::format_table_2_1(cond).c_str());

  const auto spec = io::parse_model_toml(kBundledMaterial, "bundled polished nickel", ".");
  const auto model = phys::make_model(spec);
  const double wl = 8.0, ti_deg = 45.0;
  std::printf(
      "== Bundled material: polished nickel (cook-torrance, m = 0.08) at %.1f um, "
      "theta_i = %.0f deg ==\n",
      wl, ti_deg);

  // The material is isotropic, so rho_H(w_s) depends on theta_s only: one HDR integral per
  // theta_s, reused for every azimuth.
  std::map<double, double> rho_H_cache;
  auto evaluate = [&](double ts_deg, double ps_deg, double& rho_H, phys::SceneRadiance& brdf,
                      phys::SceneRadiance& lamb) {
    const auto g = phys::scatter_geometry_deg(ti_deg, 0.0, ts_deg, ps_deg);
    auto it = rho_H_cache.find(ts_deg);
    if (it == rho_H_cache.end())
      it = rho_H_cache.emplace(ts_deg, phys::hdr(*model, ts_deg * phys::kDegToRad, 0.0, wl).value)
               .first;
    rho_H = it->second;
    brdf = phys::scene_radiance(*model, g, wl, rho_H, cond);
    // The Lambertian assumption with the same HDR: f = rho_H / pi.
    lamb = phys::scene_radiance_from_brdf(rho_H / phys::kPi, g.cos_theta_i, rho_H, wl, cond);
  };

  std::printf("\nIn-plane slice (phi_s = 180 deg forward, 0 deg back), like seed Fig. 6:\n");
  std::printf("  theta_s  rho_H    L_S/L_P  L_e/L_P  L_d/L_P   T_b(BRDF)  T_b(Lamb)   dT_b\n");
  for (int k = -80; k <= 80; k += 10) {
    const double ts = std::abs(k), ps = k >= 0 ? 180.0 : 0.0;
    double rho_H;
    phys::SceneRadiance b, l;
    evaluate(ts, ps, rho_H, b, l);
    std::printf("  %+6d  %7.4f  %7.4f  %7.4f  %7.4f  %9.2f  %9.2f  %+7.2f\n", k, rho_H,
                b.L_sun / b.L_total, b.L_emit / b.L_total, b.L_down / b.L_total, b.T_b_K, l.T_b_K,
                b.T_b_K - l.T_b_K);
  }

  // Hemisphere: solid angle with L_S/L_P > 0.1 (Fig. 7) and the Lambertian BT error (Figs. 8-9).
  const int n_theta = 36, n_phi = 72;
  double omega_glint = 0, omega_total = 0, worst_dT = 0, worst_ts = 0, worst_ps = 0;
  for (int a = 0; a < n_theta; ++a) {
    const double ts = (a + 0.5) * 90.0 / n_theta;
    const double dw = (90.0 / n_theta * phys::kDegToRad) * (360.0 / n_phi * phys::kDegToRad) *
                      std::sin(ts * phys::kDegToRad);
    for (int b = 0; b < n_phi; ++b) {
      const double ps = (b + 0.5) * 360.0 / n_phi;
      double rho_H;
      phys::SceneRadiance br, l;
      evaluate(ts, ps, rho_H, br, l);
      omega_total += dw;
      if (br.L_sun / br.L_total > 0.1) omega_glint += dw;
      const double dT = br.T_b_K - l.T_b_K;
      if (std::abs(dT) > std::abs(worst_dT)) {
        worst_dT = dT;
        worst_ts = ts;
        worst_ps = ps;
      }
    }
  }
  std::printf("\nHemisphere (%d x %d directions):\n", n_theta, n_phi);
  std::printf("  solid angle where L_S/L_P > 0.1 (seed Fig. 7): %.4f sr of %.4f sr (%.1f%%)\n",
              omega_glint, omega_total, 100.0 * omega_glint / omega_total);
  std::printf(
      "  largest BT error of the Lambertian assumption: %+.1f K at theta_s = %.2f deg, "
      "phi_s = %.1f deg\n",
      worst_dT, worst_ts, worst_ps);
}

std::string fresh_directory(const std::string& base) {
  namespace fs = std::filesystem;
  if (!fs::exists(base)) return base;
  for (int k = 2;; ++k) {
    const std::string d = base + "-" + std::to_string(k);
    if (!fs::exists(d)) return d;
  }
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream f(path);
  if (!f) throw phys::InputError(path + ": cannot write");
  f << text;
}

// RMS over a material's valid pixel-band samples of (recovered - true) temperature.
struct TruthError {
  double sum_sq_brdf = 0, sum_sq_lamb = 0, worst_lamb = 0;
  std::uint64_t n = 0;
};

// The demo's steps, in order: its options, chapter II, the scene written out, the bake, the
// reference's rho_H interpolant, the flight, the replay with its validation, the comparison
// with the truth, the report. Each phase's wall and CPU seconds are kept for the last line.

struct DemoOptions {
  std::size_t lines = 160, samples = 96;
  long bands = 16;
  std::uint64_t seed = 20240621;
  std::optional<std::string> out;
};

DemoOptions parse_demo_options(const Args& args) {
  const long lines = args.integer("lines", 160), samples = args.integer("samples", 96),
             nbands = args.integer("bands", 16), seed = args.integer("seed", 20240621);
  if (lines < 8 || samples < 16 || nbands < 1 || nbands > 200)
    throw UsageError("--lines >= 8, --samples >= 16 and --bands in 1..200, please");
  DemoOptions o;
  o.lines = static_cast<std::size_t>(lines);
  o.samples = static_cast<std::size_t>(samples);
  o.bands = nbands;
  o.seed = static_cast<std::uint64_t>(seed);
  o.out = args.get("out");
  return o;
}

// Wall seconds since the demo started and process CPU seconds (all threads: the cost of a
// phase whatever else the machine runs).
struct DemoClock {
  std::chrono::steady_clock::time_point start = std::chrono::steady_clock::now();
  double cpu0 = cpu();
  double elapsed() const {
    return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  }
  static double cpu() { return static_cast<double>(std::clock()) / CLOCKS_PER_SEC; }
};

// The scene (bundled text, written out so that the table's provenance points at real files);
// returns the scene file's absolute path.
// The synthetic site under the flight line, centred on the line's middle (site/).
host::DemoSite write_site_for_flight(const std::string& out,
                                     const host::SyntheticFlightConfig& fc) {
  host::DemoSiteConfig sc;
  // The line runs east from (lat, lon) for lines x period x speed metres.
  const double along_m = static_cast<double>(fc.lines) * fc.line_period_s * fc.speed_m_s;
  sc.lat_deg = fc.lat_deg;
  sc.lon_deg = fc.lon_deg + 0.5 * along_m / (6378137.0 * std::cos(fc.lat_deg * phys::kDegToRad)) *
                                phys::kRadToDeg;
  sc.tool_version = bake::product_tool_version();
  const host::DemoSite site = host::write_demo_site(out + "/site", sc);
  std::printf("site: %u x %u cells of %.1f m about %.5f N %.5f E (%s) in %.1f s: %s\n",
              site.report.nx, site.report.ny, site.report.cell_m, site.report.lat0_deg,
              site.report.lon0_deg, site.report.datum.c_str(), site.seconds, site.pack.c_str());
  return site;
}

std::string write_demo_scene(const std::string& out, long nbands,
                             const host::SyntheticFlightConfig& fc,
                             const host::FlightGeometrySummary& fg) {
  namespace fs = std::filesystem;
  write_text(out + "/scene/materials/polished_nickel.toml", kDemoPolished);
  write_text(out + "/scene/materials/rough_aluminium.toml", kDemoRough);
  write_text(out + "/scene/materials/matte_paint.toml", kDemoPaint);
  char scene[2048];
  std::snprintf(
      scene, sizeof scene,
      "# brdf demo: the synthetic flight line's scene.\n"
      "name = \"demo-flight\"\n\n[sensor]\nband_first_um = 7.6\nband_last_um = 12.3\n"
      "band_count = %ld\nfwhm_um = 0.1\nsaturation_K = 400\n\n"
      "[sun]\nzenith_deg = [%.3f, %.3f]\n\n"
      "[view]\nfov_deg = %.1f\nroll_max_deg = %.2f\npitch_max_deg = %.2f\n\n"
      "[site]\nfile = \"../site/demo.site\"\n\n"
      "[temperature]\nobject_K = [280, 325]\ntable_K = [200, 420]\n\n"
      "[budget]\nbt_K = 0.01\nrelative_radiance = 1e-3\nglint_threshold = 0.1\n\n"
      "[[material]]\nname = \"polished-nickel\"\nmodel = \"materials/polished_nickel.toml\"\n\n"
      "[[material]]\nname = \"rough-aluminium\"\nmodel = \"materials/rough_aluminium.toml\"\n\n"
      "[[material]]\nname = \"matte-paint\"\nmodel = \"materials/matte_paint.toml\"\n",
      nbands, fg.sun_zenith_deg - 0.2, fg.sun_zenith_deg + 0.2, fc.fov_deg,
      fc.attitude_amplitude_deg + 0.3, 0.5 * fc.attitude_amplitude_deg + 0.3);
  const std::string scene_path = fs::absolute(out + "/scene/demo_scene.toml").string();
  write_text(scene_path, scene);
  return scene_path;
}

// brdf bake of the scene into OUT/demo.lut, with what it kept and achieved.
bake::BakeResult bake_demo_table(const bake::Scene& sc, const std::string& lut_path) {
  bake::BakeOptions bo;
  bake::BakeResult br = bake::bake(sc, bo);
  bake::write_lut(br, sc, lut_path, bo.tool_version);
  std::printf("baked %s in %.1f s: %llu bytes of tables, achieved worst %.3g K, RMS %.3g K (%s)\n",
              lut_path.c_str(), br.seconds,
              static_cast<unsigned long long>(bake::table_bytes(br.table)), br.error.worst_bt_K,
              br.error.rms_bt_K(), br.meets_budget ? "meets the budget" : "OVER the budget");
  for (const auto& m : br.materials)
    std::printf("  %-16s solar: %s; emissivity: %s\n", m.name.c_str(), m.solar.c_str(),
                m.emissivity.c_str());
  return br;
}

// Per material, the recovered temperatures of the products against the flight's truth, for the
// BRDF correction and (temperature + lambertian_delta) for the Lambertian assumption.
std::vector<TruthError> errors_against_truth(const std::string& products_dir,
                                             const host::SyntheticFlight& fl,
                                             const host::SyntheticFlightConfig& fc,
                                             std::size_t materials) {
  std::vector<TruthError> te(materials);
  host::CubeReader t(products_dir + "/demo_temperature.bil");
  host::CubeReader d(products_dir + "/demo_lambertian_delta.bil");
  host::AuxRaster truth(fl.truth, fc.samples, fc.lines, "truth");
  host::AuxRaster mats(fl.materials, fc.samples, fc.lines, "materials");
  const std::size_t nb = t.bands(), ns = fc.samples;
  std::vector<float> temperature_K(ns * nb), lambertian_delta_K(ns * nb);
  std::vector<double> truth_K, material;
  for (std::size_t l = 0; l < fc.lines; ++l) {
    t.read_lines(l, 1, temperature_K);
    d.read_lines(l, 1, lambertian_delta_K);
    truth.read_lines(l, 1, truth_K);
    mats.read_lines(l, 1, material);
    for (std::size_t x = 0; x < ns; ++x) {
      TruthError& e = te[static_cast<std::size_t>(material[x])];
      for (std::size_t b = 0; b < nb; ++b) {
        const double T = static_cast<double>(temperature_K[x * nb + b]),
                     D = static_cast<double>(lambertian_delta_K[x * nb + b]);
        if (!std::isfinite(T) || !std::isfinite(D)) continue;
        e.sum_sq_brdf += (T - truth_K[x]) * (T - truth_K[x]);
        e.sum_sq_lamb += (T + D - truth_K[x]) * (T + D - truth_K[x]);
        e.worst_lamb = std::max(e.worst_lamb, std::abs(T + D - truth_K[x]));
        ++e.n;
      }
    }
  }
  return te;
}

// Prints the comparison with the truth; returns its lines for the report.
std::vector<std::string> print_truth_comparison(const std::vector<TruthError>& te,
                                                const bake::Scene& sc, double nedt_K) {
  std::printf(
      "\nrecovered temperature against the scene's truth (sensor noise NEdT %.2f K "
      "included):\n  %-16s %14s %18s %18s\n",
      nedt_K, "material", "BRDF: RMS (K)", "Lambertian: RMS", "Lambertian: worst");
  std::vector<std::string> notes;
  for (std::size_t m = 0; m < te.size(); ++m) {
    const TruthError& e = te[m];
    if (e.n == 0) continue;
    const double rms_brdf_K = std::sqrt(e.sum_sq_brdf / static_cast<double>(e.n)),
                 rms_lambertian_K = std::sqrt(e.sum_sq_lamb / static_cast<double>(e.n));
    std::printf("  %-16s %14.3f %18.3f %18.3f\n", sc.materials[m].name.c_str(), rms_brdf_K,
                rms_lambertian_K, e.worst_lamb);
    char note[200];
    std::snprintf(
        note, sizeof note,
        "against the truth, %s: BRDF-corrected RMS %.3f K, Lambertian assumption RMS %.3f K "
        "(worst %.2f K)",
        sc.materials[m].name.c_str(), rms_brdf_K, rms_lambertian_K, e.worst_lamb);
    notes.push_back(note);
  }
  return notes;
}

int run_demo(int argc, char** argv) {
  Args args(argc, argv, {"out", "lines", "samples", "bands", "seed"}, {});
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const DemoOptions opt = parse_demo_options(args);
  const DemoClock clock;

  std::printf("== Part 1: seed chapter II ==\n\n");
  print_chapter_ii();
  std::fflush(stdout);
  const double t_part1 = clock.elapsed(), c_part1 = DemoClock::cpu() - clock.cpu0;

  namespace fs = std::filesystem;
  const std::string out = opt.out.value_or(fresh_directory("brdf-demo-out"));
  fs::create_directories(out + "/scene/materials");
  std::printf("\n== Part 2: a synthetic flight line, end to end (output in %s) ==\n\n",
              out.c_str());

  host::SyntheticFlightConfig fc;
  fc.lines = opt.lines;
  fc.samples = opt.samples;
  fc.seed = opt.seed;
  const host::FlightGeometrySummary fg = host::summarize_flight(fc);
  std::printf(
      "flight: %zu lines x %zu samples, sun zenith %.2f deg, azimuth %.1f deg; the sun's "
      "specular point is at sample %zu\n",
      fc.lines, fc.samples, fg.sun_zenith_deg, fg.sun_azimuth_deg, fg.glint_sample);
  const host::DemoSite site = write_site_for_flight(out, fc);
  const std::string scene_path = write_demo_scene(out, opt.bands, fc, fg);
  const bake::Scene sc = bake::read_scene(scene_path);
  for (const auto& line : sc.site->lines) std::printf("  %s\n", line.c_str());

  const double t_bake0 = clock.elapsed(), c_bake0 = DemoClock::cpu();
  const std::string lut_path = out + "/demo.lut";
  const bake::BakeResult br = bake_demo_table(sc, lut_path);
  const double t_bake = clock.elapsed() - t_bake0, c_bake = DemoClock::cpu() - c_bake0;

  // The reference's rho_H(theta_s) over the table's range, built once for the flight's
  // rendering and the validation (exact HDR integrals at Chebyshev nodes, host/validate.h).
  const double c_rho0 = DemoClock::cpu();
  const bake::Reference ref(sc);
  const unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  const host::ReferenceRho rho(ref, br.table.theta_s_lo, br.table.theta_s_hi,
                               std::vector<bool>(sc.materials.size(), true), 1e-8, threads);
  std::printf("reference rho_H(theta_s) interpolant: %d nodes, measured error %.2g, %.1f s\n",
              rho.nodes(), rho.measured_error(), rho.seconds());
  const double c_rho = DemoClock::cpu() - c_rho0;

  const double c_flight0 = DemoClock::cpu();
  const host::SyntheticFlight fl = host::write_synthetic_flight(
      out + "/flight", "demo", fc, ref, br.table.theta_s_lo, br.table.theta_s_hi, threads, &rho);
  std::printf("synthetic flight rendered with the reference chain in %.1f s: %s\n", fl.seconds,
              fl.cube.c_str());
  std::fflush(stdout);
  const double c_flight = DemoClock::cpu() - c_flight0;

  // Replay + validation.
  host::ReplayInputs in;
  in.cube = fl.cube;
  in.lut = lut_path;
  in.nav = fl.nav;
  in.materials = fl.materials;
  in.sensor.fov_deg = fc.fov_deg;
  host::ReplayOptions ro;
  ro.out_dir = out + "/products";
  ro.prefix = "demo";
  host::ValidationOptions vo;
  vo.scene = scene_path;
  vo.rho = &rho;
  host::ReplayStats rs;
  const double t_validate0 = clock.elapsed(), c_validate0 = DemoClock::cpu();
  const host::ValidationResult vr = host::validate(in, ro, vo, &rs);
  const double t_validate = clock.elapsed() - t_validate0,
               c_validate = DemoClock::cpu() - c_validate0;
  std::fputs(host::format_replay_summary(rs).c_str(), stdout);
  std::fputs(host::format_validation_summary(vr).c_str(), stdout);

  std::vector<std::string> notes = print_truth_comparison(
      errors_against_truth(ro.out_dir, fl, fc, sc.materials.size()), sc, fc.nedt_K);
  notes.push_back("site: " + site.pack + " (pictures " + site.material_png + ", " +
                  site.shaded_dem_png + "); the table's domains from it:");
  for (const auto& line : sc.site->lines) notes.push_back(line);
  const std::string report = out + "/report.md";
  host::write_report(report, "brdf demo: a synthetic flight line, end to end", in, rs, &vr, notes);
  std::printf(
      "\nreport: %s\nsite and its pictures: %s/site/\nscene: %s\ntable: %s\nflight: "
      "%s/flight/\nproducts and pictures: %s/\n",
      report.c_str(), out.c_str(), scene_path.c_str(), lut_path.c_str(), out.c_str(),
      ro.out_dir.c_str());
  std::printf(
      "demo finished in %.1f s (%.1f s of CPU on %u threads); wall / CPU seconds: chapter II "
      "%.1f / %.1f, bake %.1f / %.1f, rho_H interpolant %.1f / %.1f, flight %.1f / %.1f, "
      "replay + validation + pictures %.1f / %.1f (reference chain %.1f s and kernel %.2f s "
      "summed over the worker threads)\n",
      clock.elapsed(), DemoClock::cpu() - clock.cpu0, threads, t_part1, c_part1, t_bake, c_bake,
      rho.seconds(), c_rho, fl.seconds, c_flight, t_validate, c_validate, vr.reference_seconds,
      rs.seconds_kernel);
  return vr.passed ? 0 : 1;
}

const Registration reg{
    {"demo", "run the embedded default end to end (no input files needed)", &run_demo}};

}  // namespace
}  // namespace brdf::cli
