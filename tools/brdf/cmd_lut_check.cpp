// `brdf lut-check`: re-measure a correction file against the reference chain.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <string>

#include "lut/bake/atmosphere.h"
#include "lut/bake/check.h"
#include "lut/bake/reference.h"
#include "lut/bake/scene.h"
#include "lut/format/crc32.h"
#include "lut/format/lut_file.h"
#include "lut/runtime/correction_table.h"
#include "lut/runtime/kernel.h"
#include "lut/util/json_writer.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {
namespace {

const char* kHelp =
    "usage: brdf lut-check S.lut [--scene S.toml] [--json OUT.json] [--seed N]\n"
    "                      [--theta-s N] [--geometries N] [--temperatures N]\n"
    "                      [--atmosphere-truth ATM.csv]\n"
    "\n"
    "Loads a correction file (full validation) and re-measures its error against the\n"
    "double-precision reference chain on fresh random geometries (seed 2 by default; the bake\n"
    "used others): the fixed-point runtime's recovered temperature and emission minus the\n"
    "reference's (model evaluation, HDR integral at each fresh view zenith, band-integrated\n"
    "Planck, band brightness temperature), from the same float32 radiances, per band, at the\n"
    "domain's corners, exact specular, the lobe's flanks and random geometries, over the\n"
    "scene's object temperatures. Samples at or above the sensor's saturation are counted, not\n"
    "compared.\n"
    "\n"
    "The scene (and through it the model files) is the one named in the file's provenance\n"
    "unless --scene is given; a scene or model file whose CRC-32 differs from the one recorded\n"
    "at bake time is reported on stderr. Bands and material names must match the file.\n"
    "Prints per-material and total worst/RMS errors; exit status 0 within the file's budget,\n"
    "3 outside it, 2 for a refused file.\n"
    "\n"
    "Error means: runtime output minus reference output from the same inputs. Temperatures in\n"
    "kelvin (the absolute recovered-temperature difference per band sample); radiance errors are\n"
    "relative (|L_e,runtime - L_e,reference| / L_e,reference of the surface emission); angles in\n"
    "the report in degrees (theta_i, theta_s local zeniths, dphi = phi_s - phi_i, 180 = forward).\n"
    "  --json OUT.json  write one object with worst_bt_error_K, rms_bt_error_K,\n"
    "                   worst_rel_radiance_error, n_samples (band samples compared), and\n"
    "                   n_saturated, budget_bt_K, budget_relative_radiance, within_budget,\n"
    "                   kernel_path (the kernel version measured: the one this CPU runs,\n"
    "                   x86-64-v4 = AVX-512 intrinsics, x86-64-v3 = AVX2 + FMA intrinsics (the\n"
    "                   two give the same bits), or portable; they differ by rounding)\n"
    "  --scene S.toml   the scene to measure against (default: the file's provenance)\n"
    "  --atmosphere-truth ATM.csv\n"
    "                   also measure the table against the at-sensor signal integrated at the\n"
    "                   file's full resolution (docs/atmosphere.md): per band\n"
    "                   int R [tau (E_sun cos(theta_i) f + (1 - rho_H) L_B(T) + rho_H L_down)\n"
    "                   + L_path] with every spectrum and Planck's curve inside the band (f and\n"
    "                   rho_H at the band centre), on the same samples; prints the recovered\n"
    "                   temperature's error against the true one (worst, RMS, 95th percentile,\n"
    "                   K) beside the band model's own (double precision) error. The exit\n"
    "                   status then also says whether that error is within the budget.\n"
    "  --seed N         seed of the fresh samples (default 2)\n"
    "  --theta-s N      fresh view zeniths per material (default 10)\n"
    "  --geometries N   geometries per view zenith (default 24)\n"
    "  --temperatures N object temperatures per geometry (default 3)\n";

std::map<std::string, std::string> parse_prov(const std::string& text) {
  std::map<std::string, std::string> kv;
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) {
    const auto eq = line.find(" = ");
    if (eq != std::string::npos) kv[line.substr(0, eq)] = line.substr(eq + 3);
  }
  return kv;
}

std::string crc_hex(const std::string& s) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "%08x",
                lut::crc32(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size())));
  return buf;
}

// The --json object: the errors measured, the budget, and the truth's errors when measured.
// Nine significant digits; a non-finite error is written as null.
std::string lut_check_json(const bake::ErrorStats& all, const bake::Scene& scene,
                           bool within_budget, const char* kernel_path,
                           const std::optional<bake::TruthStats>& truth) {
  util::JsonWriter json;
  json.begin_object(/*one_per_line=*/true)
      .field("worst_bt_error_K", all.worst_bt_K, 9)
      .field("rms_bt_error_K", all.rms_bt_K(), 9)
      .field("worst_rel_radiance_error", all.worst_rel_radiance, 9)
      .field("n_samples", all.n_samples)
      .field("n_saturated", all.n_saturated)
      .field("budget_bt_K", scene.budget_bt_K, 9)
      .field("budget_relative_radiance", scene.budget_relative_radiance, 9)
      .field("within_budget", within_budget)
      .field("kernel_path", kernel_path);
  if (truth)
    json.field("truth_worst_bt_error_K", truth->worst_K, 9)
        .field("truth_rms_bt_error_K", truth->rms_K(), 9)
        .field("truth_p95_bt_error_K", truth->percentile_K(95), 9)
        .field("truth_band_model_worst_K", truth->reference_worst_K, 9)
        .field("truth_n_samples", truth->errors_K.size());
  return json.end_object().str();
}

int run_lut_check(int argc, char** argv) {
  Args args(argc, argv,
            {"scene", "json", "seed", "theta-s", "geometries", "temperatures", "atmosphere-truth"},
            {});
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError("expected one file name (see --help)");
  const std::string path = args.positional()[0];
  lut::LutFile file;
  rt::CorrectionTable table;
  try {
    file = lut::LutFile::read(path);
    table = rt::load_table(file);
  } catch (const lut::FormatError& e) {
    std::fprintf(stderr, "brdf lut-check: %s\n", e.what());
    return 2;
  }
  const auto prov =
      file.has("PROV") ? parse_prov(file.text("PROV")) : std::map<std::string, std::string>{};
  std::string scene_path;
  if (auto s = args.get("scene")) {
    scene_path = *s;
  } else if (auto it = prov.find("scene_file"); it != prov.end()) {
    scene_path = it->second;
  } else {
    throw UsageError(path + " names no scene file; give --scene");
  }
  const bake::Scene scene = bake::read_scene(scene_path);
  if (auto it = prov.find("scene_crc32"); it != prov.end() && it->second != crc_hex(scene.text))
    std::fprintf(stderr, "brdf lut-check: warning: %s changed since the bake (crc32 %s, was %s)\n",
                 scene_path.c_str(), crc_hex(scene.text).c_str(), it->second.c_str());
  if (auto it = prov.find("atmosphere_crc32");
      it != prov.end() && scene.atmosphere && it->second != crc_hex(scene.atmosphere_text))
    std::fprintf(stderr, "brdf lut-check: warning: atmosphere file %s changed since the bake\n",
                 scene.atmosphere_file.c_str());
  if (scene.bands.size() != table.bands())
    throw UsageError(scene_path + " has " + std::to_string(scene.bands.size()) + " bands, " + path +
                     " has " + std::to_string(table.bands()));
  for (std::size_t b = 0; b < scene.bands.size(); ++b)
    if (scene.bands[b].center_um != table.center_um[b] ||
        scene.bands[b].fwhm_um != table.fwhm_um[b])
      throw UsageError("band " + std::to_string(b) + " of " + scene_path + " differs from " + path);
  if (scene.materials.size() != table.materials.size())
    throw UsageError(scene_path + " and " + path + " have different material counts");
  for (std::size_t m = 0; m < scene.materials.size(); ++m) {
    if (scene.materials[m].name != table.materials[m].name)
      throw UsageError("material " + std::to_string(m) + " is '" + scene.materials[m].name +
                       "' in " + scene_path + " but '" + table.materials[m].name + "' in " + path);
    const auto key = "material." + std::to_string(m) + ".model_crc32";
    if (auto it = prov.find(key);
        it != prov.end() && it->second != crc_hex(scene.materials[m].model_text))
      std::fprintf(stderr, "brdf lut-check: warning: model file %s changed since the bake\n",
                   scene.materials[m].model_path.c_str());
  }
  bake::CheckOptions opt;
  opt.seed = static_cast<std::uint64_t>(args.integer("seed", 2));
  opt.theta_s_samples = static_cast<int>(args.integer("theta-s", 10));
  opt.geometries_per_theta_s = static_cast<int>(args.integer("geometries", 24));
  opt.temperatures = static_cast<int>(args.integer("temperatures", 3));
  if (opt.theta_s_samples < 2 || opt.geometries_per_theta_s < 1 || opt.temperatures < 1)
    throw UsageError("sample counts must be positive (theta-s at least 2)");
  const bake::Reference ref(scene);
  std::vector<bake::ErrorStats> per;
  const bake::ErrorStats all = bake::measure_table(ref, table, opt, &per);
  for (std::size_t m = 0; m < per.size(); ++m)
    std::printf("material '%s': %s\n", table.materials[m].name.c_str(),
                bake::describe(per[m]).c_str());
  std::printf("total: %s\n", bake::describe(all).c_str());
  const char* kernel_path = rt::kernel_path_name(rt::best_kernel_path());
  std::printf("kernel path: %s\n", kernel_path);
  const bool ok = all.worst_bt_K <= scene.budget_bt_K &&
                  all.worst_rel_radiance <= scene.budget_relative_radiance && all.n_refused == 0 &&
                  all.n_outside_flags == 0;
  std::printf("%s (budget %.3g K, %.3g relative radiance)\n",
              ok ? "within budget" : "OUTSIDE BUDGET", scene.budget_bt_K,
              scene.budget_relative_radiance);
  std::optional<bake::TruthStats> truth;
  if (auto atm = args.get("atmosphere-truth")) {
    const bake::AtmosphereTruth t(
        std::make_shared<const io::AtmosphereSpectrum>(io::read_atmosphere_csv(*atm)), scene);
    bake::CheckOptions topt = opt;
    topt.truth = &t;
    truth = bake::measure_table(ref, table, topt).truth;
    std::printf("atmosphere truth %s: %s\n", atm->c_str(), bake::describe(*truth).c_str());
    std::printf("%s against the truth (budget %.3g K)\n",
                truth->worst_K <= scene.budget_bt_K ? "within budget" : "OUTSIDE BUDGET",
                scene.budget_bt_K);
  }
  if (auto j = args.get("json")) {
    std::ofstream out(*j);
    if (!out) throw UsageError("cannot write " + *j);
    out << lut_check_json(all, scene, ok, kernel_path, truth);
  }
  const bool truth_ok = !truth || truth->worst_K <= scene.budget_bt_K;
  return ok && truth_ok ? 0 : 3;
}

const Registration reg{
    {"lut-check", "re-measure a correction table against the reference", &run_lut_check}};

}  // namespace
}  // namespace brdf::cli
