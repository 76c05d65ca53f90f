// `brdf bake`: scene -> correction table file (lut/bake).
#include <cstdio>
#include <iostream>
#include <optional>
#include <string>

#include "lut/bake/atmosphere.h"
#include "lut/bake/baker.h"
#include "lut/bake/scene.h"
#include "lut/format/errors.h"
#include "lut/format/signature.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {
namespace {

const char* kHelp =
    "usage: brdf bake --scene S.toml --out S.lut [--sign KEY] [--quiet] [--max-rank N] [--seed N]\n"
    "                 [--check-theta-s N] [--check-geometries N] [--check-temperatures N]\n"
    "       brdf bake --scene S.toml --reuse OLD.lut --out S.lut [--quick] [--sign KEY] ...\n"
    "\n"
    "Bakes one scene's correction tables: derives the geometry domain from the scene (sun\n"
    "zenith range or time window and place, field of view and attitude limits, facet tilts),\n"
    "decides per material what the scene needs (drops the solar term where it cannot reach the\n"
    "budget, no angular table for an angle-independent BRDF, a constant emissivity where it does\n"
    "not vary over the view range), grows each table until its share of the error budget holds,\n"
    "and measures the result end to end: the fixed-point runtime minus the double-precision\n"
    "reference chain (model, HDR integral, band Planck, band brightness temperature) from the\n"
    "same float32 radiances, at the domain's corners, the exact specular direction and random\n"
    "geometries, over the scene's object temperatures.\n"
    "\n"
    "Prints what it kept, dropped and why, the table sizes, and the achieved worst and RMS\n"
    "errors (stdout); progress on stderr unless --quiet. Exit status 0 when the budget is met,\n"
    "3 when it is not (the file is still written, with meets_budget = false in its PROV).\n"
    "\n"
    "Scene file keys: see docs/lut-format.md and examples/scenes/ (strict: unknown keys are\n"
    "errors). Angles in degrees, wavelengths in um, radiance in W m^-2 sr^-1 um^-1, K.\n"
    "[atmosphere] file = \"atm.csv\" (docs/atmosphere.md; relative to the scene file) takes the\n"
    "atmosphere at full spectral resolution: per band the path term int R L_path, the\n"
    "downwelling int R tau L_down and the solar term int R tau E_sun exactly, and the emission\n"
    "through an atmosphere-weighted band Planck table B~_b(T) = int R tau L_B(T) (exact at every\n"
    "temperature; the plain band Planck table stays for at-sensor brightness temperatures).\n"
    "The products then mean, per band b with the table's one transmission tau_b (minimax):\n"
    "  emission  L_e = eps B~_b(T) / tau_b: the surface emission as the sensor sees it through\n"
    "            the band's own transmission, divided by tau_b (without a file: eps L_B,b(T));\n"
    "  glint     tau_b L_S / L_p = int R tau E_sun cos(theta_i) f / L_p: the share of the\n"
    "            at-sensor band radiance that is reflected sunlight (unchanged).\n"
    "What remains is eps and f varying inside a band (taken at the band centre): the report\n"
    "estimates it per material from the model at centre +- FWHM. The bake also reports the\n"
    "table's error against that file's full-resolution truth.\n"
    "[site] file = \"survey.site\" (a site pack from `brdf site`; relative to the scene file;\n"
    "instead of [terrain]) sets each material's domain from the facet normals of the cells where\n"
    "it lies, with the sun's zenith range and (for a time window) azimuth arc and any heading:\n"
    "the largest tilt of its cells, not a quantile (a quantile would flag the pixels on the\n"
    "steepest cells; the 99th percentile is printed beside it), plus 0.02 deg; the table's domain\n"
    "is the envelope of its materials' (one domain per table). A material no cell holds is not\n"
    "baked; a pack naming a material the scene lacks is an error (exit status 2). The report\n"
    "prints one line per material: the domain chosen and why (docs/site.md).\n"
    "Coherent glint (format 2.0): a material with a coherent part (the MBK family) mirrors the\n"
    "sun's disc. The table then holds per band C_b(theta_i) = exp(-g_s) F (averaged over the\n"
    "band's response, 33 nodes over the theta_i range), tau L_sun,b (L_sun = E_sun / Omega_sun,\n"
    "the scene's sun), the pixel's IFOV ([sensor] ifov_mrad, full angle; default [view] fov_deg\n"
    "/ [sensor] pixels, pixels default 384, the board's frame width) and the facet normal's\n"
    "uncertainty ([terrain] normal_margin_deg, default 0.25 deg: the mirror image's radius is\n"
    "the sun's 0.2666 deg plus twice it). The kernel flags a pixel whose cone (IFOV / 2) overlaps\n"
    "that image (kFlagCoherentGlint, bit 19) and treats as saturated every band where the\n"
    "predicted tau L_sun C_b x overlap / pixel solid angle plus L_path reaches saturation (an\n"
    "upper bound: the margin widens the image). The check does the same in double.\n"
    "\n"
    "Atmosphere-only re-bake (--reuse OLD.lut): a new atmosphere (a second flight, a new\n"
    "radiosonde) for a table baked from the same bands, materials and model files, geometry\n"
    "domain, glint threshold, table temperatures and budget (anything else is refused with one\n"
    "line naming the first difference, exit status 2). No BRDF table is recomputed: the\n"
    "atmosphere columns and the brightness tables are rebuilt, the emissivity tables kept, a\n"
    "Lambertian solar term scaled by E'_b / E_b, a log2 solar table shifted by log2(E'_b / E_b)\n"
    "with its floor re-derived (the bias that leaves is reported in K); a material whose solar\n"
    "term crosses the drop threshold needs a full bake (refused). The end-to-end check runs\n"
    "after, unless --quick (then PROV says meets_budget = not measured; brdf lut-check measures).\n"
    "  --reuse OLD.lut       re-bake the atmosphere of OLD.lut for S.toml (above)\n"
    "  --quick               with --reuse: skip the end-to-end check\n"
    "  --sign KEY            sign the table with the secret key file KEY (`brdf keygen`;\n"
    "                        mode 0600 required); read before the bake starts\n"
    "  --max-rank N          largest spectral x angular rank tried (default 12, at most 16)\n"
    "  --check-theta-s N     fresh view zeniths in the end-to-end check (default 10)\n"
    "  --check-geometries N  geometries per view zenith (default 24)\n"
    "  --check-temperatures N object temperatures per geometry (default 3)\n"
    "  --seed N              seed of the check's random samples (default 1)\n";

int run_bake(int argc, char** argv) {
  Args args(argc, argv,
            {"scene", "out", "sign", "max-rank", "seed", "check-theta-s", "check-geometries",
             "check-temperatures", "reuse"},
            {"quiet", "quick"});
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const std::string scene_path = args.require("scene");
  const std::string out = args.require("out");
  bake::BakeOptions opt;
  opt.max_rank = static_cast<std::uint32_t>(args.integer("max-rank", 12));
  if (opt.max_rank < 1 || opt.max_rank > 16) throw UsageError("--max-rank must be 1..16");
  opt.check.seed = static_cast<std::uint64_t>(args.integer("seed", 1));
  opt.check.theta_s_samples = static_cast<int>(args.integer("check-theta-s", 10));
  opt.check.geometries_per_theta_s = static_cast<int>(args.integer("check-geometries", 24));
  opt.check.temperatures = static_cast<int>(args.integer("check-temperatures", 3));
  if (opt.check.theta_s_samples < 2 || opt.check.geometries_per_theta_s < 1 ||
      opt.check.temperatures < 1)
    throw UsageError("check sample counts must be positive (theta_s at least 2)");
  if (!args.has("quiet")) opt.log = &std::cerr;
  // The signing key is checked before the bake, which may take minutes.
  std::optional<lut::SecretKey> key;
  if (const auto sign_path = args.get("sign")) {
    try {
      key.emplace(lut::SecretKey::read(*sign_path));
    } catch (const lut::SignatureError& e) {
      std::fprintf(stderr, "brdf bake: %s\n", e.what());
      return 2;
    }
  }
  if (args.has("quick") && !args.get("reuse")) throw UsageError("--quick needs --reuse");
  const bake::Scene scene = bake::read_scene(scene_path);
  bake::BakeResult r;
  if (const auto reuse = args.get("reuse")) {
    try {
      r = bake::rebake_atmosphere(scene, lut::LutFile::read(*reuse), opt, !args.has("quick"));
    } catch (const lut::FormatError& e) {  // an unreadable or invalid OLD table
      std::fprintf(stderr, "brdf bake: %s\n", e.what());
      return 2;
    }
  } else {
    r = bake::bake(scene, opt);
  }
  try {
    if (key) {
      // The unsigned table never appears under the output name.
      const std::string unsigned_path = out + ".unsigned";
      bake::write_lut(r, scene, unsigned_path, opt.tool_version);
      try {
        lut::sign_file(unsigned_path, out, *key);
      } catch (...) {
        std::remove(unsigned_path.c_str());
        throw;
      }
      std::remove(unsigned_path.c_str());
    } else {
      bake::write_lut(r, scene, out, opt.tool_version);
    }
  } catch (const lut::FormatError& e) {
    std::fprintf(stderr, "brdf bake: %s\n", e.what());
    return 1;
  }
  std::fputs(r.report.c_str(), stdout);
  if (scene.atmosphere && r.measured) {
    // The scene names a spectral atmosphere: the table also against its full-resolution truth.
    std::fputs(bake::describe_atmosphere(scene).c_str(), stdout);
    const bake::AtmosphereTruth truth(scene.atmosphere, scene);
    bake::CheckOptions topt = opt.check;
    topt.truth = &truth;
    const bake::ErrorStats t = bake::measure_table(bake::Reference(scene), r.table, topt);
    std::printf("same-inputs error: %s\natmosphere truth: %s\n", bake::describe(r.error).c_str(),
                bake::describe(t.truth).c_str());
  }
  if (key)
    std::printf("wrote %s (signed, key id %s)\n", out.c_str(), key->public_key().id_hex().c_str());
  else
    std::printf("wrote %s\n", out.c_str());
  return !r.measured || r.meets_budget ? 0 : 3;
}

const Registration reg{{"bake", "bake a scene's fixed-point correction tables (.lut)", &run_bake}};

}  // namespace
}  // namespace brdf::cli
