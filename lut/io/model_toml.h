#pragma once
// Model files: a TOML table naming a model of the catalogue and its parameters.
//
//   model = "cook-torrance"    # kebab-case name (see `brdf eval --help`)
//   rho_s = 0.4                # numbers: parameters, named after the seed's symbols
//   m = 0.12
//   n = 4.06                   # or: nk_file = "Ni-Ordal.yml" (path relative to this file)
//   kappa = 12.5
//   distribution = "beckmann"  # strings: options of compositional models
//   renormalize = true         # booleans: flags (mbk)
//   [fit]                      # optional statistics written by `brdf fit` (not parameters)
//
// Spectral laws: a parameter may instead follow a law in wavelength, in a [spectral.NAME]
// table (NAME a parameter of the model, not also given as a number above). Laws
// (lut/physics/spectral_laws.h):
//
//   [spectral.rho_s]           # free per wavelength: linear interpolation between nodes
//   law = "table"
//   wavelength_um = [3.39, 5.2, 10.6]
//   value = [0.61, 0.64, 0.70]
//   outside = "error"          # optional: "error" (default, no extrapolation) or "hold"
//
//   [spectral.m]               # power law: value (lambda / lambda0_um)^exponent
//   law = "power"
//   value = 0.1
//   lambda0_um = 10.0
//   exponent = -0.5
//
//   [spectral.m]               # eq 147 (very rough): scale * sigma_s_um sqrt(2) / lc_um
//   law = "sigma-g-rough"
//   sigma_s_um = 4.3
//   lc_um = 40.0
//   scale = 1.4142135623730951 # optional for "m" (sqrt 2, Beckmann rms slope) and "sigma_g"
//                              # (1); required for any other parameter
//
//   [spectral.m]               # eq 153 (polished): scale * lambda / (pi lc_um sqrt 2)
//   law = "sigma-g-polished"
//   lc_um = 12.0
//
// Such a file evaluates at every wavelength where all laws and the index are defined
// (phys::SpectralModel); load it with load_model(). Every key of every table is checked:
// unknown keys are errors (never ignored); validation of names and ranges is the model
// registry's (phys::resolve_spec), so messages name the model, parameter and range.
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "lut/physics/model.h"
#include "lut/physics/spectral_model.h"

namespace brdf::io {

// Everything a model file says.
struct ModelFile {
  phys::ModelSpec spec;                            // constants, options, flags, index
  std::vector<phys::SpectralParameter> spectral;   // [spectral.NAME] laws, in name order
  std::string nk_file;                             // resolved nk_file path ("" = none)
  std::map<std::string, double> fit_numbers;       // numeric scalars of [fit] (informational)
  std::map<std::string, std::string> fit_strings;  // string scalars of [fit] (e.g. metric)
};

// Reads and validates a model file with constant parameters. Throws phys::InputError
// "FILE: ..." on any problem, including [spectral] tables (use read_model_file/load_model).
phys::ModelSpec read_model_toml(const std::string& path);

// Same, from text. `base_dir` resolves a relative nk_file; `source` names the text in messages.
phys::ModelSpec parse_model_toml(const std::string& text, const std::string& source,
                                 const std::string& base_dir);

// Reads and validates a model file, spectral laws included. Top-level tables named in
// `foreign_tables` are skipped (a caller that extends the format, e.g. the `[param]` tables of
// a fit spec, parses them itself). Throws phys::InputError "FILE[:LINE]: ...".
ModelFile read_model_file(const std::string& path,
                          const std::vector<std::string>& foreign_tables = {});
ModelFile parse_model_file(const std::string& text, const std::string& source,
                           const std::string& base_dir,
                           const std::vector<std::string>& foreign_tables = {});

// The model a file describes: a catalogue model, or a phys::SpectralModel when it has laws
// (models for `prebuild_wavelengths_um` are built at once).
std::unique_ptr<phys::BrdfModel> make_model(const ModelFile& file,
                                            std::vector<double> prebuild_wavelengths_um = {});

// read_model_file + make_model: what `brdf eval` and `brdf synth` load.
std::unique_ptr<phys::BrdfModel> load_model(const std::string& path);

// Writes a model file (without [fit]) that read_model_file reads back to the same spec and laws:
// numbers in shortest round-trip form, nk_file as `nk_file_as_written` when the spec has an
// index from a file (callers pass a path relative to where the text will be saved).
std::string format_model_toml(const ModelFile& file, const std::string& nk_file_as_written);

// Shortest text that reads back to exactly `v` (std::to_chars), as a TOML float ("1.0", "2e-05",
// "inf", "nan").
std::string format_toml_number(double v);

}  // namespace brdf::io
