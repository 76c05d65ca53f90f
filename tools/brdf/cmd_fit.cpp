// `brdf fit`: fit a catalogue model to measured BRDF data, jointly across wavelengths.
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "lut/fit/fit_output.h"
#include "lut/fit/fit_request.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {
namespace {

const char* kFitHelp =
    "usage: brdf fit --data D.csv|M.binary --model NAME|SPEC.toml --out FIT.toml\n"
    "                [--metric linear|log] [--loss none|huber|cauchy] [--loss-scale C]\n"
    "                [--seed N] [--starts K] [--max-iterations N] [--no-sigma]\n"
    "                [--fix LIST] [--free LIST] [--start LIST] [--bounds LIST] [--law LIST]\n"
    "                [--drop-bad] [--min-brdf-per-sr X] [--exclude-specular-deg A]\n"
    "                [--plot PREFIX]\n"
    "                [--merl-channel red|green|blue] [--merl-wavelength-um W]\n"
    "                [--merl-theta-i-deg LIST] [--merl-theta-s-step-deg S]\n"
    "\n"
    "Nonlinear least squares (Ceres Solver, Levenberg-Marquardt) of any model of the `brdf eval`\n"
    "catalogue to measured BRDF samples, all wavelengths jointly (eq 137):\n"
    "  min_p || g(f_model(p)) - g(f_meas) ||_2,  g(x) = x (--metric linear) or ln x (log, "
    "default)\n"
    "each residual divided by the sample's 1-sigma in that metric when the data give\n"
    "sigma_per_sr (linear: sigma; log: sigma / f) unless --no-sigma. --loss huber|cauchy with\n"
    "scale C (in those residual units, default 1) down-weights outliers.\n"
    "\n"
    "DATA\n"
    "  CSV: wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg,brdf_per_sr[,sigma_per_sr]\n"
    "  ('#' comments; angles in deg; phi_i = 0, in-plane forward scatter (specular) at\n"
    "  phi_s = 180 deg; BRDF in 1/sr). Bad rows (not a number, NaN, negative BRDF, theta >= 90,\n"
    "  non-positive sigma; f = 0 with the log metric) are listed by line and the fit refuses\n"
    "  to run unless --drop-bad, which drops them and says how many. --min-brdf-per-sr X drops\n"
    "  samples below X (at or under an instrument's noise floor, ~1e-4 1/sr for CASI, the data\n"
    "  carry no shape information). --exclude-specular-deg A drops the samples within A deg of\n"
    "  the mirror direction of their incidence: a measured scan holds there the coherent\n"
    "  specular spike (exp(-g_s) F of the MBK models, convolved with the instrument's aperture),\n"
    "  which no BRDF value represents (the models' BRDF is the incoherent part). Set A to the\n"
    "  instrument's aperture half-angle plus its pointing error; the data formats carry no\n"
    "  aperture, so the default is 0 (nothing dropped).\n"
    "  MERL (*.binary): the in-plane samples of one channel (--merl-channel, default red) at\n"
    "  --merl-theta-i-deg (default 20,40,60) every --merl-theta-s-step-deg (default 1) deg,\n"
    "  nearest bin, tagged with --merl-wavelength-um (default 0.65).\n"
    "\n"
    "MODEL\n"
    "  NAME: fit every parameter of that model from automatic starts (defaults of\n"
    "  `brdf eval --help`, rho_d from the data), bounded by the documented ranges.\n"
    "  SPEC.toml: a model file in the `brdf eval` format whose parameters (and nk_file, options,\n"
    "  flags, [spectral.NAME] laws) are held fixed; the absent parameters are fitted. E.g.\n"
    "      model = \"cook-torrance\"\n"
    "      n = 4.06\n"
    "      kappa = 12.5            # fits rho_s, m and rho_d\n"
    "  [param.NAME] tables control the fitted ones (unknown keys are errors):\n"
    "      [param.m]\n"
    "      law = \"power\"           # shared (default) | table | power | sigma-g-rough |\n"
    "                              # sigma-g-polished\n"
    "      start = 0.2             # start of the law's value; `value = 0.2` holds it fixed\n"
    "      min = 0.01              # bounds (default: the documented range)\n"
    "      max = 1.0\n"
    "      lambda0_um = 10         # power: reference wavelength (default: geometric mean)\n"
    "      exponent = { start = -0.5, min = -2, max = 2 }\n"
    "  Laws in wavelength (the fitted TOML then evaluates at any wavelength in range):\n"
    "    shared            one value for every wavelength\n"
    "    table             free per wavelength; linear interpolation between the data\n"
    "                      wavelengths, no extrapolation unless outside = \"hold\"\n"
    "    power             value (lambda / lambda0_um)^exponent\n"
    "    sigma-g-rough     eq 147: scale sigma_s sqrt(2) / l_c (very rough; lambda-independent;\n"
    "                      coefficients sigma_s_um, lc_um; lc_um fixed at 10 unless given)\n"
    "    sigma-g-polished  eq 153: scale lambda / (pi l_c sqrt 2) (polished; coefficient lc_um)\n"
    "    (scale = sqrt(2) for m, the Beckmann rms slope; 1 for sigma_g; required otherwise.)\n"
    "  The MBK series itself (model = \"mbk\" with nk_file) is spectral by construction: its\n"
    "  sigma_s_um and lc_um are shared and n,k(lambda) come from the material file.\n"
    "  Command-line overrides: --free a,b (fit parameters the spec fixes), --fix a=1,b (hold),\n"
    "  --start a=0.3, --bounds a=0.1:0.9, --law m=power,rho_s=table.\n"
    "\n"
    "SOLVER\n"
    "  Coefficients with a non-negative lower bound are solved in log space. Derivatives by\n"
    "  central differences. Multi-start: start 0 is the given/automatic start, then K-1 (--starts\n"
    "  K, default 8) Latin-hypercube starts inside the bounds (log space for scale parameters,\n"
    "  within a factor 30 of the start), from --seed N (default 1): the same seed gives the same\n"
    "  fit. Parameters with no effect on the model at the start (e.g. unused by the chosen\n"
    "  composition) are held and reported.\n"
    "\n"
    "OUTPUT\n"
    "  --out FIT.toml ('-' = stdout): a model file `brdf eval` loads, shared parameters as\n"
    "  numbers, the others as [spectral.NAME] tables, e.g.\n"
    "      [spectral.m]\n"
    "      law = \"power\"\n"
    "      value = 0.1\n"
    "      lambda0_um = 10.0\n"
    "      exponent = -0.5\n"
    "      [spectral.rho_s]\n"
    "      law = \"table\"\n"
    "      wavelength_um = [3.39, 10.6]\n"
    "      value = [0.61, 0.70]\n"
    "  and a [fit] table: metric, loss, d (eq 157, ||(f_meas - f_fit)/f_meas||_2), d_rms\n"
    "  (d / sqrt(n)), r2 (in the metric's space), chi2_reduced (when sigma is given), n_points,\n"
    "  n_free, seed, starts, sigma_<name> (1-sigma from cov = s^2 (J^T J)^-1 at the optimum,\n"
    "  s^2 = sum r^2 / (N - P); sigma_<name>_<coefficient> for laws), and residual statistics\n"
    "  per wavelength and per incident angle (n, d, rms and max relative residual, bias, R^2).\n"
    "  The same report is printed (stdout, or stderr when the TOML goes to stdout).\n"
    "  --plot PREFIX: PREFIX_<lambda>um.png per wavelength, in-plane BRDF vs signed theta_s on\n"
    "  a log axis, data (with 1-sigma bars) and model, one panel per incident angle, with the\n"
    "  relative residual under each panel.\n";

// The command line's options as a fit request (lut/fit/fit_request.h runs the flow).
fit::FitRequest fit_request_from(const Args& args) {
  fit::FitRequest request;
  request.data_path = args.require("data");
  request.model = args.require("model");
  request.merl.channel = args.get("merl-channel").value_or(request.merl.channel);
  request.merl.wavelength_um = args.number("merl-wavelength-um", request.merl.wavelength_um);
  if (const std::vector<double> theta_i = args.number_list("merl-theta-i-deg"); !theta_i.empty())
    request.merl.theta_i_deg = theta_i;
  request.merl.theta_s_step_deg =
      args.number("merl-theta-s-step-deg", request.merl.theta_s_step_deg);
  request.free_list = args.get("free").value_or("");
  request.fix_list = args.get("fix").value_or("");
  request.start_list = args.get("start").value_or("");
  request.bounds_list = args.get("bounds").value_or("");
  request.law_list = args.get("law").value_or("");
  request.metric = args.get("metric").value_or(request.metric);
  request.loss = args.get("loss").value_or(request.loss);
  request.loss_scale = args.number("loss-scale", request.loss_scale);
  request.use_sigma = !args.has("no-sigma");
  request.seed = static_cast<std::uint64_t>(args.integer("seed", 1));
  request.starts = static_cast<int>(args.integer("starts", request.starts));
  request.max_iterations = static_cast<int>(args.integer("max-iterations", request.max_iterations));
  request.drop_bad = args.has("drop-bad");
  if (args.has("min-brdf-per-sr")) request.min_brdf_per_sr = args.number("min-brdf-per-sr", 0.0);
  if (args.has("exclude-specular-deg"))
    request.exclude_specular_deg = args.number("exclude-specular-deg", 0.0);
  return request;
}

int run_fit(int argc, char** argv) {
  Args args(argc, argv,
            {"data",
             "model",
             "out",
             "metric",
             "loss",
             "loss-scale",
             "seed",
             "starts",
             "max-iterations",
             "fix",
             "free",
             "start",
             "bounds",
             "law",
             "min-brdf-per-sr",
             "exclude-specular-deg",
             "plot",
             "merl-channel",
             "merl-wavelength-um",
             "merl-theta-i-deg",
             "merl-theta-s-step-deg"},
            {"no-sigma", "drop-bad"});
  if (args.help()) {
    std::fputs(kFitHelp, stdout);
    return 0;
  }
  const fit::FitRequest request = fit_request_from(args);
  const std::string out_path = args.require("out");
  const fit::FitRun run = fit::run_fit_request(request, fit::FitRequestNames{}, &std::cerr);

  const std::string report = fit::format_fit_report(run.result);
  if (out_path == "-") {
    std::fputs(fit::fit_toml_for(run, out_path).c_str(), stdout);
    std::fputs(report.c_str(), stderr);
  } else {
    fit::write_fit_toml(run, out_path);
    std::fputs(report.c_str(), stdout);
  }
  if (auto prefix = args.get("plot"))
    for (const auto& path : fit::plot_fit_run(run, *prefix))
      std::fprintf(stderr, "brdf fit: wrote %s\n", path.c_str());
  return 0;
}

const Registration reg{
    {"fit", "fit a model to measured BRDF data (all wavelengths jointly)", &run_fit}};

}  // namespace
}  // namespace brdf::cli
