#pragma once
// The BRDF model interface, the parameter tables that describe each model, and the factory.
//
// A model is an immutable value: eval() is const, pure and re-entrant. Every model is
// described by a ModelInfo whose parameter table {name, units, default, range, description}
// drives TOML parsing, validation and `brdf eval --help` alike.
//
// Units: f_r in 1/sr, wavelengths in micrometres, angles in radians (ScatterGeometry).
#include <functional>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "lut/physics/geometry.h"
#include "lut/physics/refractive_index.h"

namespace brdf::phys {

struct ParamInfo {
  std::string name;   // snake case, after the seed's symbol (rho_s, sigma_s_um, ...)
  std::string units;  // "1", "1/sr", "um", "rad", ...
  double default_value = 0;
  double min_value = 0;  // allowed range [min, max]; exclusive ends flagged below
  double max_value = 0;
  bool min_exclusive = false;
  bool max_exclusive = false;
  std::string description;
};

struct OptionInfo {
  std::string name;                  // e.g. "distribution", "normalization", "form"
  std::vector<std::string> choices;  // allowed string values
  std::string default_value;
  std::string description;
};

// A boolean given for a string option (a key that used to be a flag) stands for one of its
// choices, e.g. MBK's renormalize = true -> "frozen-g".
struct BoolOptionAlias {
  std::string option, if_true, if_false;
};

struct ModelInfo {
  std::string name;      // kebab case, as in `model = "cook-torrance"`
  std::string equation;  // seed equation reference, e.g. "eq 72"
  std::string summary;   // one line for --help
  std::vector<ParamInfo> params;
  std::vector<OptionInfo> options;            // string-valued keys
  std::vector<OptionInfo> flags;              // boolean keys ("true"/"false")
  std::vector<BoolOptionAlias> bool_aliases;  // booleans still read for these options
  bool uses_index = false;                    // takes n, kappa (or nk_file)
  bool reciprocal = true;                     // promises f(w_i, w_s) = f(w_s, w_i)
  bool energy_conserving = false;             // promises DHR <= 1 for parameters in range
  std::string notes;                          // conventions decided where the seed is ambiguous
};

// What a model file (TOML) says, before validation.
struct ModelSpec {
  std::string model;
  std::map<std::string, double> params;
  std::map<std::string, std::string> options;
  std::map<std::string, bool> flags;
  std::optional<RefractiveIndex> index;  // set when the file gives nk_file
  std::string source;                    // file name for messages ("" = inline)
};

// A validated spec: every parameter, option and flag present (defaults filled in), and the
// index resolved (from nk_file, or constant from n/kappa).
struct ResolvedSpec {
  const ModelInfo* info = nullptr;
  std::map<std::string, double> params;
  std::map<std::string, std::string> options;
  std::map<std::string, bool> flags;
  RefractiveIndex index = RefractiveIndex::constant(1.0, 0.0);
  double param(const std::string& name) const { return params.at(name); }
  const std::string& option(const std::string& name) const { return options.at(name); }
  bool flag(const std::string& name) const { return flags.at(name); }
};

class BrdfModel {
 public:
  virtual ~BrdfModel() = default;
  // f_r(w_i, w_s, lambda) in 1/sr. Always finite and >= 0 for directions with z >= 0:
  // near the horizon terms may be large but never inf/NaN; exactly at the horizon
  // (cos theta = 0) a surface term whose cross-section factor diverges returns 0 ("no surface
  // reflection at 90 deg", seed section 3.4) while diffuse/volumetric terms keep their limits.
  virtual double eval(const ScatterGeometry& g, double wavelength_um) const = 0;
  virtual const ModelInfo& info() const = 0;
  // Characteristic width (radians of theta_h) of the specular lobe at this wavelength and
  // incidence, or 0 when the model has no lobe (Lambertian). Integrators use it to place nodes;
  // it need not be exact (within a factor of 3 is enough).
  virtual double lobe_width_rad(double wavelength_um, double theta_i_rad) const = 0;
  // The share of the incident power reflected coherently into the mirror direction at incidence
  // theta (a delta in the BRDF, not part of eval()): 0 for every model except the MBK family,
  // exp(-g_s) F(theta) there (wave_optics.h). The delta is symmetric in (w_i, w_s), so the same
  // function of theta_s is its share of the HDR. dhr()/hdr() of reflectance.h add it.
  virtual double coherent_reflectance(double /*theta_rad*/, double /*wavelength_um*/) const {
    return 0.0;
  }
};

// Signature of a family's builder: gets a ResolvedSpec for one of its models.
using ModelBuilder = std::function<std::unique_ptr<BrdfModel>(const ResolvedSpec&)>;

struct ModelEntry {
  ModelInfo info;
  ModelBuilder build;
};

// Model families register here (defined in their own .cpp files).
std::vector<ModelEntry> lambertian_and_microfacet_entries();  // lut/physics/microfacet_models.cpp
std::vector<ModelEntry> wave_optics_entries();                // lut/physics/wave_optics_models.cpp
std::vector<ModelEntry> polarimetric_model_entries();         // models introduced as pBRDFs (hyde);
                                                              // lut/physics/polarimetric_models.cpp

// The whole catalogue, in --help order.
const std::vector<ModelEntry>& model_catalogue();
const ModelEntry* find_model(std::string_view name);

// Validate and resolve: unknown model/parameter/option, a value outside the documented range,
// NaN, n/kappa given together with nk_file, are InputError with a one-line message such as
//   "model 'cook-torrance': parameter 'm' = -0.1 is outside its range (0, 10] (rms slope, 1)".
ResolvedSpec resolve_spec(const ModelSpec& spec);

// resolve_spec + build.
std::unique_ptr<BrdfModel> make_model(const ModelSpec& spec);

}  // namespace brdf::phys
