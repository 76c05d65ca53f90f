#include "lut/fit/fit_request.h"

#include <cstdarg>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <ostream>

#include "lut/fit/fit_output.h"
#include "lut/fit/merl.h"
#include "lut/fit/plot.h"
#include "lut/util/input_error.h"

namespace brdf::fit {
namespace {

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// printf-style formatting for the progress lines (%g of the floor, as they always read).
__attribute__((format(printf, 1, 2))) std::string printf_string(const char* format, ...) {
  char buffer[256];
  std::va_list values;
  va_start(values, format);
  std::vsnprintf(buffer, sizeof buffer, format, values);
  va_end(values);
  return buffer;
}

// Step 1: the measurements, from a file (CSV or MERL) or from CSV text.
MeasurementSet read_fit_data(const FitRequest& request) {
  if (request.data_path.empty())
    return parse_measurements_csv(request.csv_text, request.text_source);
  if (!ends_with(request.data_path, ".binary")) return read_measurements_csv(request.data_path);
  const MerlSampling& sampling = request.merl;
  MeasurementSet set;
  set.source = request.data_path;
  const MerlBrdf merl = read_merl_binary(request.data_path);  // read before the channel is parsed
  set.rows = merl_in_plane_samples(merl, merl_channel(sampling.channel), sampling.wavelength_um,
                                   sampling.theta_i_deg, sampling.theta_s_step_deg);
  if (set.rows.empty()) throw InputError(request.data_path + ": no measured in-plane samples");
  return set;
}

// Step 2: the reader's bad rows and those the metric cannot use, refused unless drop_bad.
void refuse_or_drop_bad_rows(MeasurementSet& set, Metric metric, bool drop_bad,
                             const FitRequestNames& names, std::ostream* log) {
  for (const auto& b : rows_unusable_for_metric(set.rows, metric)) set.bad.push_back(b);
  if (set.bad.empty()) return;
  const std::string listing = describe_bad_rows(set);
  if (log) *log << listing;
  if (!drop_bad)
    throw InputError((log ? std::string() : listing) + set.source + ": " +
                     std::to_string(set.bad.size()) +
                     " bad row(s) (listed above); fix them or pass " + names.drop_bad);
  std::vector<Measurement> usable;
  for (const auto& m : set.rows)
    if (metric == Metric::kLinear || m.brdf_per_sr > 0.0) usable.push_back(m);
  set.rows = usable;
  if (log)
    *log << names.log_prefix
         << printf_string("dropped %zu bad row(s) (%s); %zu remain\n", set.bad.size(),
                          names.drop_bad.c_str(), set.rows.size());
}

// Step 3: rows below the instrument's noise floor.
void drop_below_floor(MeasurementSet& set, double floor_per_sr, const FitRequestNames& names,
                      std::ostream* log) {
  std::vector<Measurement> above;
  for (const auto& m : set.rows)
    if (m.brdf_per_sr >= floor_per_sr) above.push_back(m);
  if (log)
    *log << names.log_prefix
         << printf_string("dropped %zu row(s) below %s %g; %zu remain\n",
                          set.rows.size() - above.size(), names.min_brdf_per_sr.c_str(),
                          floor_per_sr, above.size());
  set.rows = above;
}

// Step 4: rows within the cone around specular (the coherent spike).
void drop_specular_cone(MeasurementSet& set, double cone_deg, const FitRequestNames& names,
                        std::ostream* log) {
  if (!(cone_deg >= 0.0 && cone_deg < 90.0))
    throw InputError(names.exclude_specular_deg + " must be in [0, 90) deg");
  std::size_t excluded = 0;
  set.rows = exclude_specular_cone(set.rows, cone_deg, &excluded);
  if (log)
    *log << names.log_prefix
         << printf_string(
                "dropped %zu row(s) within %g deg of specular (%s, the coherent "
                "spike); %zu remain\n",
                excluded, cone_deg, names.exclude_specular_deg.c_str(), set.rows.size());
}

// Step 5: the spec (file or catalogue name) with the overrides applied.
FitSpec resolve_fit_spec(const FitRequest& request) {
  FitSpec spec = (ends_with(request.model, ".toml") || std::filesystem::exists(request.model))
                     ? read_fit_spec(request.model)
                     : fit_spec_for_model(request.model);
  apply_overrides(spec, parse_overrides(request.free_list, request.fix_list, request.start_list,
                                        request.bounds_list, request.law_list));
  return spec;
}

// Step 6: the solver options (the metric was resolved before the bad-row filter).
FitOptions solver_options(const FitRequest& request, Metric metric, const FitRequestNames& names) {
  FitOptions options;
  options.metric = metric;
  options.loss = loss_from_name(request.loss);
  if (!(request.loss_scale > 0)) throw InputError(names.loss_scale + " must be positive");
  options.loss_scale = request.loss_scale;
  options.use_sigma = request.use_sigma;
  options.seed = request.seed;
  if (request.starts < 1) throw InputError(names.starts + " must be >= 1");
  options.starts = request.starts;
  options.max_iterations = request.max_iterations;
  return options;
}

}  // namespace

FitRun run_fit_request(const FitRequest& request, const FitRequestNames& names, std::ostream* log) {
  FitRun run;
  run.data = read_fit_data(request);
  run.data_source = request.data_path.empty() ? request.text_source : request.data_path;
  const Metric metric = metric_from_name(request.metric);
  refuse_or_drop_bad_rows(run.data, metric, request.drop_bad, names, log);
  if (request.min_brdf_per_sr) drop_below_floor(run.data, *request.min_brdf_per_sr, names, log);
  if (request.exclude_specular_deg)
    drop_specular_cone(run.data, *request.exclude_specular_deg, names, log);
  if (run.data.rows.empty()) throw InputError(run.data.source + ": no data rows to fit");

  run.spec = resolve_fit_spec(request);
  const FitProblem problem = make_fit_problem(run.spec, run.data.rows);
  run.result = fit_model(problem, run.data.rows, solver_options(request, metric, names));
  return run;
}

std::string nk_file_relative_to(const std::string& nk_file, const std::string& out_path) {
  namespace fs = std::filesystem;
  const fs::path nk_abs = fs::absolute(nk_file).lexically_normal();
  if (out_path.empty() || out_path == "-") return nk_abs.string();
  const fs::path out_dir = fs::absolute(out_path).parent_path().lexically_normal();
  auto a = nk_abs.begin(), b = out_dir.begin();
  int common_components = 0;
  for (; a != nk_abs.end() && b != out_dir.end() && *a == *b; ++a, ++b) ++common_components;
  if (common_components < 2) return nk_abs.string();  // only "/" in common
  const fs::path relative = nk_abs.lexically_relative(out_dir);
  return relative.empty() ? nk_abs.string() : relative.string();
}

std::string fit_toml_for(const FitRun& run, const std::string& out_path) {
  const std::string& nk_file = run.spec.file.nk_file;
  return format_fit_toml(run.result, nk_file.empty() ? "" : nk_file_relative_to(nk_file, out_path),
                         run.data_source);
}

void write_fit_toml(const FitRun& run, const std::string& path) {
  const std::string text = fit_toml_for(run, path);
  std::ofstream out(path);
  if (!out) throw InputError(path + ": cannot write");
  out << text;
  if (!out) throw InputError(path + ": error writing");
}

std::vector<std::string> plot_fit_run(const FitRun& run, const std::string& prefix) {
  const auto model = fitted_model(run.result);
  return plot_fit_by_wavelength(
      run.data.rows, *model, prefix,
      run.result.spec.model + " fit (" + metric_name(run.result.metric) + " metric)");
}

}  // namespace brdf::fit
