#pragma once
// What to fit: a model name, or a fit spec (TOML), plus command-line overrides.
//
// The simplest spec is a model file in the `brdf eval` format (lut/io/model_toml.h): the
// parameters it gives are held fixed, the absent ones are fitted from automatic starts:
//
//   model = "cook-torrance"
//   n = 4.06                   # fixed (or nk_file = "Ni.yml": n, kappa from the material)
//   kappa = 12.5               # fixed; rho_s, m, rho_d are fitted
//
// [spectral.NAME] laws in a spec are held fixed as well. Richer specs control each fitted
// parameter in a [param.NAME] table (unknown keys are errors):
//
//   [param.m]
//   law = "power"      # shared (default) | table | power | sigma-g-rough | sigma-g-polished
//   start = 0.2        # start of the law's value (shared, table nodes, power's value)
//   min = 0.01         # bounds of that value (default: the parameter's documented range)
//   max = 1.0
//   fixed = false      # true: hold at start; `value = 0.2` means start = 0.2, fixed = true
//   lambda0_um = 10    # power: reference wavelength (default: geometric mean of the data's)
//   exponent = { start = -0.5, min = -2, max = 2 }   # or a number: its start
//   # sigma-g-rough:    sigma_s_um = {...}, lc_um = {...} (lc_um fixed at 10 unless freed:
//   #                   only sigma_s / l_c is identifiable); sigma-g-polished: lc_um = {...}
//   # sigma-g laws:     scale = 1.414  (parameter = scale * sigma_g; default for m, sigma_g)
//   # table:            outside = "hold"  (default "error": no extrapolation when evaluated)
//
// Coefficient tables take start, value, min, max, fixed (value = v is start = v, fixed).
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "lut/fit/fitter.h"
#include "lut/io/model_toml.h"

namespace brdf::fit {

struct CoefficientSpec {
  std::optional<double> start, lower, upper;
  std::optional<bool> fixed;
};

struct ParamSpec {
  std::optional<LawChoice> law;
  CoefficientSpec value;                                // the law's "value" coefficient(s)
  std::map<std::string, CoefficientSpec> coefficients;  // exponent, sigma_s_um, lc_um
  std::optional<double> lambda0_um, scale;
  std::optional<phys::TableOutside> outside;
  std::string where;  // "FILE:LINE" for messages
};

struct FitSpec {
  io::ModelFile file;                       // model, fixed parameters and laws, options, index
  std::map<std::string, ParamSpec> params;  // [param.NAME]
};

// A spec that fits every parameter of the model from automatic starts.
FitSpec fit_spec_for_model(const std::string& model_name);

// Reads a spec file (TOML). Throws InputError "FILE[:LINE]: ...".
FitSpec read_fit_spec(const std::string& path);
FitSpec parse_fit_spec(const std::string& text, const std::string& source,
                       const std::string& base_dir);

// `brdf fit` overrides, applied in this order:
//   free:   NAME          a parameter the spec fixes becomes fitted, starting from its value
//   fix:    NAME[=V]      held fixed at V (or at its start)
//   start:  NAME=V        start of the law's value
//   bounds: NAME=LO:HI    bounds of the law's value
//   law:    NAME=LAW      law choice
struct Overrides {
  std::vector<std::string> free;
  std::vector<std::pair<std::string, std::optional<double>>> fix;
  std::vector<std::pair<std::string, double>> start;
  std::vector<std::pair<std::string, std::pair<double, double>>> bounds;
  std::vector<std::pair<std::string, LawChoice>> law;
};

// Parses "a=1,b" style lists (for fix), "a=1,b=2" (start), "a=0:1" (bounds), "a=power" (law),
// "a,b" (free). UsageError-like InputError naming the option on bad text.
Overrides parse_overrides(const std::string& free_list, const std::string& fix_list,
                          const std::string& start_list, const std::string& bounds_list,
                          const std::string& law_list);

void apply_overrides(FitSpec& spec, const Overrides& o);

// The solver's problem for these data: phys/fit plan_fit, then the spec's laws and tables.
FitProblem make_fit_problem(const FitSpec& spec, const std::vector<Measurement>& data);

}  // namespace brdf::fit
