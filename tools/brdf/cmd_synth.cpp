// `brdf synth`: a synthetic CASI-like measurement of any model, with Table 4.1 uncertainties.
#include <cstdio>
#include <fstream>
#include <iostream>
#include <sstream>
#include <string>

#include "lut/fit/measurements.h"
#include "lut/fit/synth.h"
#include "lut/io/csv.h"
#include "lut/io/model_toml.h"
#include "lut/physics/errors.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {
namespace {

const char* kSynthHelp =
    "usage: brdf synth --model M.toml [--wavelengths-um LIST] [--theta-i-deg LIST] [--seed N]\n"
    "                  [--out D.csv] [--theta-s-max-deg A] [--coarse-step-deg S]\n"
    "                  [--occultation-deg W] [--noise-floor-per-sr F] [--no-noise]\n"
    "\n"
    "Samples a model file (any `brdf eval` model file, spectral laws included) the way the CASI\n"
    "scatterometer of the seed's chapters IV-V measures, and writes a measurement CSV that\n"
    "`brdf fit` reads:\n"
    "  wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg,brdf_per_sr,sigma_per_sr\n"
    "\n"
    "Scan: for each wavelength (default 3.39,8,10.6 um) and incident angle (default 20,30,40,50\n"
    "deg; phi_i = 0), in-plane theta_s on both sides of the normal (forward side phi_s = 180 deg,\n"
    "backscatter side phi_s = 0) up to --theta-s-max-deg (default 65, the seed's largest) every\n"
    "--coarse-step-deg (default 1), plus fine steps near specular: offsets 0, 0.011, 0.022, 0.05,\n"
    "0.1, 0.2, 0.35, 0.5, 0.75, 1, 1.5, 2, 3, 4 deg either side. The receiver occultation zone,\n"
    "within --occultation-deg (default 3) of backscatter -theta_i, is skipped.\n"
    "\n"
    "Uncertainty: eq 136 with the seed's CASI values (m = 2, R = 50 +- 0.5 cm, dy = 30 um,\n"
    "NL = 0.02, dr/r = 0.03 within 0.38 deg of specular else 0.02, dtheta_s = 0.5 deg), the\n"
    "solid-angle term 2 dR/R and sqrt(2) for f = f_s + f_p (eq 135): Table 4.1 to 0.001\n"
    "(0.167 at 0.011 deg from specular, 0.075 at 1 deg, 0.079 at theta_s = 65 deg); the noise\n"
    "floor F (default 1e-4 1/sr) in quadrature: sigma = sqrt((u f)^2 + F^2).\n"
    "Noise: f (1 + u z1) + F z2 with standard normal z (reported no lower than F), from a\n"
    "platform-independent generator seeded by --seed (default 1). --no-noise writes exact model\n"
    "values (sigma still given).\n";

int run_synth(int argc, char** argv) {
  Args args(argc, argv,
            {"model", "wavelengths-um", "theta-i-deg", "seed", "out", "theta-s-max-deg",
             "coarse-step-deg", "occultation-deg", "noise-floor-per-sr"},
            {"no-noise"});
  if (args.help()) {
    std::fputs(kSynthHelp, stdout);
    return 0;
  }
  const std::string model_path = args.require("model");
  const auto model = io::load_model(model_path);
  fit::ScanPlan plan;
  if (args.has("wavelengths-um")) plan.wavelengths_um = args.number_list("wavelengths-um");
  if (args.has("theta-i-deg")) plan.theta_i_deg = args.number_list("theta-i-deg");
  for (double w : plan.wavelengths_um)
    if (!(w > 0)) throw UsageError("--wavelengths-um: wavelengths must be positive");
  for (double t : plan.theta_i_deg)
    if (!(t >= 0 && t < 90)) throw UsageError("--theta-i-deg: angles must be in [0, 90)");
  plan.seed = static_cast<std::uint64_t>(args.integer("seed", 1));
  plan.theta_s_max_deg = args.number("theta-s-max-deg", plan.theta_s_max_deg);
  if (!(plan.theta_s_max_deg > 0 && plan.theta_s_max_deg < 90))
    throw UsageError("--theta-s-max-deg must be in (0, 90)");
  plan.coarse_step_deg = args.number("coarse-step-deg", plan.coarse_step_deg);
  if (!(plan.coarse_step_deg > 0)) throw UsageError("--coarse-step-deg must be positive");
  plan.occultation_half_width_deg = args.number("occultation-deg", plan.occultation_half_width_deg);
  plan.noise_floor_per_sr = args.number("noise-floor-per-sr", plan.noise_floor_per_sr);
  if (!(plan.noise_floor_per_sr >= 0)) throw UsageError("--noise-floor-per-sr must be >= 0");
  plan.noise = !args.has("no-noise");

  const auto rows = fit::synthesize_scan(*model, plan);
  std::ostringstream seed_text;
  seed_text << plan.seed;
  const std::vector<std::string> comment = {
      "synthetic CASI-like scan of " + model_path + " (brdf synth, seed " + seed_text.str() +
          (plan.noise ? ", noise per eq 136 / Table 4.1" : ", no noise") + ")",
      "sigma_per_sr: 1-sigma, sqrt((u_rel f)^2 + floor^2); floor " +
          io::format_double(plan.noise_floor_per_sr) + " 1/sr"};
  const auto out = args.get("out");
  if (!out || *out == "-") {
    fit::write_measurements_csv(std::cout, rows, true, comment);
  } else {
    std::ofstream f(*out);
    if (!f) throw phys::InputError(*out + ": cannot write");
    fit::write_measurements_csv(f, rows, true, comment);
    if (!f) throw phys::InputError(*out + ": error writing");
  }
  std::fprintf(stderr, "brdf synth: %zu samples (%zu wavelengths x %zu incident angles)\n",
               rows.size(), plan.wavelengths_um.size(), plan.theta_i_deg.size());
  return 0;
}

const Registration reg{
    {"synth", "synthetic CASI-like BRDF scan of a model (for fits)", &run_synth}};

}  // namespace
}  // namespace brdf::cli
