#include "lut/fit/fit_output.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace brdf::fit {

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

std::string num(double v) { return io::format_toml_number(v); }

template <class F>
std::string array_of(const std::vector<ResidualStats>& groups, F field) {
  std::string out = "[";
  for (size_t i = 0; i < groups.size(); ++i) out += (i ? ", " : "") + field(groups[i]);
  return out + "]";
}

std::string strings(const std::vector<std::string>& xs) {
  std::string out = "[";
  for (size_t i = 0; i < xs.size(); ++i) out += (i ? ", " : "") + quoted(xs[i]);
  return out + "]";
}

void group_arrays(std::ostringstream& os, const std::string& key_name, const std::string& suffix,
                  const std::vector<ResidualStats>& g) {
  os << key_name << " = " << array_of(g, [](const ResidualStats& s) { return num(s.key); }) << "\n";
  os << "n_by_" << suffix << " = "
     << array_of(g, [](const ResidualStats& s) { return std::to_string(s.n); }) << "\n";
  os << "d_by_" << suffix << " = " << array_of(g, [](const ResidualStats& s) { return num(s.d); })
     << "\n";
  os << "rms_relative_by_" << suffix << " = "
     << array_of(g, [](const ResidualStats& s) { return num(s.rms_relative); }) << "\n";
  os << "max_relative_by_" << suffix << " = "
     << array_of(g, [](const ResidualStats& s) { return num(s.max_abs_relative); }) << "\n";
  os << "bias_by_" << suffix << " = "
     << array_of(g, [](const ResidualStats& s) { return num(s.mean_metric_residual); }) << "\n";
  os << "r2_by_" << suffix << " = " << array_of(g, [](const ResidualStats& s) { return num(s.r2); })
     << "\n";
}

}  // namespace

io::ModelFile fitted_model_file(const FitResult& r) {
  io::ModelFile f;
  f.spec = r.spec;
  f.spectral = r.laws;
  return f;
}

std::string format_fit_toml(const FitResult& r, const std::string& nk_file_as_written,
                            const std::string& data_source) {
  std::ostringstream os;
  os << "# Fitted by `brdf fit` (" << metric_name(r.metric)
     << " metric, eq 137); statistics in [fit].\n";
  os << io::format_model_toml(fitted_model_file(r), nk_file_as_written);
  os << "\n[fit]\n";
  os << "metric = " << quoted(metric_name(r.metric)) << "\n";
  os << "loss = " << quoted(loss_name(r.loss)) << "\n";
  if (r.loss != RobustLoss::kNone) os << "loss_scale = " << num(r.loss_scale) << "\n";
  os << "weighted = " << (r.weighted ? "true" : "false") << "\n";
  os << "d = " << num(r.total.d) << "\n";
  os << "d_rms = " << num(r.total.rms_relative) << "\n";
  os << "r2 = " << num(r.total.r2) << "\n";
  if (std::isfinite(r.chi2_reduced)) os << "chi2_reduced = " << num(r.chi2_reduced) << "\n";
  os << "n_points = " << r.n_points << "\n";
  os << "n_free = " << r.n_free << "\n";
  os << "seed = " << r.seed << "\n";
  os << "starts = " << r.starts << "\n";
  os << "best_start = " << r.best_start << "\n";
  os << "converged = " << (r.converged ? "true" : "false") << "\n";
  if (!data_source.empty()) os << "data = " << quoted(data_source) << "\n";
  std::vector<std::string> held, at_bound;
  for (const auto& plan : r.problem.params) {
    std::vector<const FittedCoefficient*> cs;
    for (const auto& c : r.coefficients)
      if (c.parameter == plan.name) cs.push_back(&c);
    for (const auto* c : cs) {
      if (c->unconstrained)
        held.push_back(c->parameter + (plan.law == LawChoice::kShared ? "" : "." + c->name));
      if (c->at_bound)
        at_bound.push_back(c->parameter + (plan.law == LawChoice::kShared ? "" : "." + c->name));
    }
    if (plan.law == LawChoice::kShared) {
      os << "sigma_" << plan.name << " = " << num(cs.front()->sigma) << "\n";
    } else if (plan.law == LawChoice::kTable) {
      os << "sigma_" << plan.name << " = [";
      for (size_t i = 0; i < cs.size(); ++i) os << (i ? ", " : "") << num(cs[i]->sigma);
      os << "]\n";
    } else {
      for (const auto* c : cs)
        os << "sigma_" << plan.name << "_" << c->name << " = " << num(c->sigma) << "\n";
    }
  }
  os << "held = " << strings(held) << "\n";
  os << "at_bound = " << strings(at_bound) << "\n";
  group_arrays(os, "wavelength_um", "wavelength", r.by_wavelength);
  group_arrays(os, "theta_i_deg", "theta_i", r.by_theta_i);
  return os.str();
}

std::string format_fit_report(const FitResult& r) {
  std::ostringstream os;
  char line[256];
  os << "model " << r.spec.model << ": " << r.n_points << " points, " << r.n_free
     << " free coefficients, " << metric_name(r.metric) << " metric (eq 137)"
     << (r.weighted ? ", weighted by sigma" : ", unweighted") << ", loss " << loss_name(r.loss)
     << "\n";
  os << "best of " << r.start_costs.size() << " start(s): #" << r.best_start << ", cost "
     << num(r.cost) << ", " << r.iterations << " iterations, "
     << (r.converged ? "converged" : "not converged") << " (" << r.termination << ")\n";
  std::snprintf(line, sizeof line, "d (eq 157) = %.6g   rms relative = %.4g   R^2 = %.6f",
                r.total.d, r.total.rms_relative, r.total.r2);
  os << line;
  if (std::isfinite(r.chi2_reduced)) {
    std::snprintf(line, sizeof line, "   chi2/dof = %.4g", r.chi2_reduced);
    os << line;
  }
  os << "\n\n";
  std::snprintf(line, sizeof line, "  %-12s %-16s %-11s %-14s %-12s %s\n", "parameter", "law",
                "coefficient", "value", "sigma", "");
  os << line;
  for (const auto& plan : r.problem.params) {
    for (const auto& c : r.coefficients) {
      if (c.parameter != plan.name) continue;
      std::string note = c.fixed           ? "fixed"
                         : c.unconstrained ? "held (no effect on the model)"
                         : c.at_bound      ? "at a bound"
                                           : "";
      std::snprintf(line, sizeof line, "  %-12s %-16s %-11s %-14.8g %-12.4g %s\n",
                    plan.name.c_str(), law_choice_name(plan.law), c.name.c_str(), c.value, c.sigma,
                    note.c_str());
      os << line;
    }
  }
  for (const auto& [k, v] : r.spec.params) {
    bool fitted = false;
    for (const auto& plan : r.problem.params) fitted = fitted || plan.name == k;
    if (fitted) continue;
    std::snprintf(line, sizeof line, "  %-12s %-16s %-11s %-14.8g %-12s %s\n", k.c_str(), "fixed",
                  "value", v, "-", "(given)");
    os << line;
  }
  auto table = [&](const char* title, const char* key, const std::vector<ResidualStats>& g) {
    os << "\n" << title << "\n";
    std::snprintf(line, sizeof line, "  %-10s %6s %10s %10s %10s %10s %10s\n", key, "n", "d",
                  "rms_rel", "max_rel", "bias", "R^2");
    os << line;
    for (const auto& s : g) {
      std::snprintf(line, sizeof line, "  %-10.4g %6zu %10.4g %10.4g %10.4g %10.3g %10.5f\n", s.key,
                    s.n, s.d, s.rms_relative, s.max_abs_relative, s.mean_metric_residual, s.r2);
      os << line;
    }
  };
  table("by wavelength:", "lambda_um", r.by_wavelength);
  table("by incident angle:", "theta_i", r.by_theta_i);
  return os.str();
}

}  // namespace brdf::fit
