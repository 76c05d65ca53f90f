#pragma once
// A fit request and its runner: the one flow of `brdf fit` (tools/brdf/cmd_fit.cpp) and of
// brdf_lwir.fit (tools/python/brdf_module.cpp), which are thin adapters over it.
//
// The flow, in this order (each step's refusal is an InputError naming the file, row or option):
//   1. data: a measurement CSV, a MERL *.binary file (its in-plane samples, `merl`), or CSV
//      text an adapter wrote from arrays (`csv_text`, named `text_source` in messages);
//   2. bad rows (the reader's, plus f = 0 under the log metric) listed by line; refused unless
//      drop_bad, which drops them;
//   3. the noise floor: rows with f < min_brdf_per_sr dropped;
//   4. the specular cone: rows within exclude_specular_deg of the mirror direction dropped
//      (decision 5, lut/fit/measurements.h);
//   5. the spec: a fit-spec TOML (a name ending in .toml, or an existing file) or a catalogue
//      model name; then the overrides (free, fix, start, bounds, law; lut/fit/fit_spec.h);
//   6. the solver options (loss, loss scale > 0, starts >= 1) and fit_model.
// Standard library and lut/fit only.
#include <cstdint>
#include <iosfwd>
#include <optional>
#include <string>
#include <vector>

#include "lut/fit/fit_spec.h"
#include "lut/fit/fitter.h"
#include "lut/fit/measurements.h"

namespace brdf::fit {

// How the in-plane samples of a MERL file are taken (a data path ending in .binary).
struct MerlSampling {
  std::string channel = "red";  // red | green | blue
  double wavelength_um = 0.65;  // the wavelength the samples are tagged with
  std::vector<double> theta_i_deg = {20, 40, 60};
  double theta_s_step_deg = 1.0;
};

struct FitRequest {
  std::string data_path;  // CSV or MERL (*.binary); empty: csv_text
  std::string csv_text;   // measurement CSV text (lut/fit/measurements.h)
  std::string text_source = "<arrays>";
  MerlSampling merl;

  std::string model;  // catalogue name, or fit-spec TOML path
  // Overrides in the command line's list syntax ("m=0.1,rho_d", "m=0.01:1", "m=power").
  std::string free_list, fix_list, start_list, bounds_list, law_list;

  std::string metric = "log";  // linear | log
  std::string loss = "none";   // none | huber | cauchy
  double loss_scale = 1.0;     // in residual units (> 0)
  bool use_sigma = true;
  std::uint64_t seed = 1;
  int starts = 8;  // >= 1
  int max_iterations = 200;

  bool drop_bad = false;
  std::optional<double> min_brdf_per_sr;       // noise floor (1/sr)
  std::optional<double> exclude_specular_deg;  // cone half-angle (deg), in [0, 90)
};

// How an adapter spells its options, for the messages of the runner ("--drop-bad" on the
// command line, "drop_bad=True" in Python), and the prefix of its progress lines.
struct FitRequestNames {
  std::string drop_bad = "--drop-bad";
  std::string min_brdf_per_sr = "--min-brdf-per-sr";
  std::string exclude_specular_deg = "--exclude-specular-deg";
  std::string loss_scale = "--loss-scale";
  std::string starts = "--starts";
  std::string log_prefix = "brdf fit: ";
};

struct FitRun {
  MeasurementSet data;  // the rows fitted (after every filter)
  FitSpec spec;         // after the overrides
  FitResult result;
  std::string data_source;  // named in the fitted TOML's [fit] table
};

// Runs the flow above. When `log` is given, the bad rows are listed there and each filter says
// how many rows it dropped; without it the bad-row listing opens the InputError's message.
FitRun run_fit_request(const FitRequest& request, const FitRequestNames& names = {},
                       std::ostream* log = nullptr);

// nk_file as written in the fitted TOML: relative to the output file's directory when both
// share a directory below the root (a project tree moved as a whole keeps working), else
// absolute (lexically normalized). out_path "" or "-" (stdout): absolute.
std::string nk_file_relative_to(const std::string& nk_file, const std::string& out_path);

// The fitted TOML for an output at out_path ("" or "-": nk_file absolute).
std::string fit_toml_for(const FitRun& run, const std::string& out_path);

// Writes fit_toml_for(run, path) to path. InputError "PATH: cannot write" / "error writing".
void write_fit_toml(const FitRun& run, const std::string& path);

// PREFIX_<lambda>um.png per wavelength (lut/fit/plot.h): data and fitted model. Returns the
// paths written.
std::vector<std::string> plot_fit_run(const FitRun& run, const std::string& prefix);

}  // namespace brdf::fit
