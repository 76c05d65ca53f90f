#include "lut/fit/fitter.h"

#include <ceres/ceres.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <memory>
#include <numeric>

#include "lut/fit/synth.h"
#include "lut/physics/constants.h"
#include "lut/util/input_error.h"
#include "lut/physics/geometry.h"

namespace brdf::fit {

// ---------------------------------------------------------------------------------------------
// Names

const char* metric_name(Metric m) { return m == Metric::kLinear ? "linear" : "log"; }

const char* loss_name(RobustLoss l) {
  switch (l) {
    case RobustLoss::kHuber: return "huber";
    case RobustLoss::kCauchy: return "cauchy";
    case RobustLoss::kNone:
    default: return "none";
  }
}

const char* law_choice_name(LawChoice c) {
  switch (c) {
    case LawChoice::kTable: return "table";
    case LawChoice::kPower: return "power";
    case LawChoice::kSigmaGRough: return "sigma-g-rough";
    case LawChoice::kSigmaGPolished: return "sigma-g-polished";
    case LawChoice::kShared:
    default: return "shared";
  }
}

Metric metric_from_name(const std::string& s) {
  if (s == "linear") return Metric::kLinear;
  if (s == "log") return Metric::kLog;
  throw InputError("metric '" + s + "' is not one of: linear, log");
}

RobustLoss loss_from_name(const std::string& s) {
  if (s == "none") return RobustLoss::kNone;
  if (s == "huber") return RobustLoss::kHuber;
  if (s == "cauchy") return RobustLoss::kCauchy;
  throw InputError("loss '" + s + "' is not one of: none, huber, cauchy");
}

LawChoice law_choice_from_name(const std::string& s) {
  for (auto c : {LawChoice::kShared, LawChoice::kTable, LawChoice::kPower, LawChoice::kSigmaGRough,
                 LawChoice::kSigmaGPolished})
    if (s == law_choice_name(c)) return c;
  throw InputError("law '" + s +
                   "' is not one of: shared, table, power, sigma-g-rough, sigma-g-polished");
}

namespace {

// A log-space coefficient whose lower bound is 0 is bounded below by this fraction of its
// start: ln(0) does not exist, and 1e-9 of a reflectance or width is zero for any data.
constexpr double kLogFloorFraction = 1e-9;
// Guard for ln(f_model) at f_model = 0 (see fitter.h).
constexpr double kTinyBrdf = 1e-300;
// Central-difference step factor, about eps^(1/3).
constexpr double kDiffStep = 6e-6;
// Multi-start box half-widths around the start: a factor (log space) or units (linear).
constexpr double kLogStartSpan = 30.0;

double geometric_mean(const std::vector<double>& w) {
  double s = 0;
  for (double x : w) s += std::log(x);
  return std::exp(s / static_cast<double>(w.size()));
}

Coefficient positive_coefficient(const std::string& name, double start, double lower,
                                 double upper) {
  Coefficient c;
  c.name = name;
  c.start = start;
  c.lower = lower;
  c.upper = upper;
  return c;
}

// Fills log_space and makes the start feasible.
void finish_coefficient(Coefficient& c) {
  c.log_space = c.lower >= 0.0;
  if (c.log_space && !(c.start > 0.0)) {
    c.start = std::isfinite(c.upper) ? std::min(1e-2, 0.5 * c.upper) : 1e-2;
  }
  if (c.start < c.lower) c.start = c.lower;
  if (c.start > c.upper) c.start = c.upper;
}

phys::SpectralLaw law_of(const ParameterPlan& p, const std::vector<double>& values) {
  phys::SpectralLaw law;
  law.coefficients = values;
  switch (p.law) {
    case LawChoice::kTable:
      law.kind = phys::SpectralLawKind::kTable;
      law.nodes_um = p.nodes_um;
      law.outside = p.outside;
      break;
    case LawChoice::kPower:
      law.kind = phys::SpectralLawKind::kPower;
      law.lambda0_um = p.lambda0_um;
      break;
    case LawChoice::kSigmaGRough:
      law.kind = phys::SpectralLawKind::kSigmaGRough;
      law.scale = p.scale;
      break;
    case LawChoice::kSigmaGPolished:
    case LawChoice::kShared:
    default:
      law.kind = phys::SpectralLawKind::kSigmaGPolished;
      law.scale = p.scale;
      break;
  }
  return law;
}

// A wavelength group of the data.
struct WavelengthGroup {
  double wavelength_um = 0;
  std::vector<size_t> rows;
};

// Everything the residual function needs, precomputed once per fit.
class Evaluator {
 public:
  Evaluator(const FitProblem& problem, const std::vector<Measurement>& data,
            const FitOptions& options)
      : problem_(problem), data_(data), options_(options) {
    for (size_t k = 0; k < data.size(); ++k) {
      const auto& m = data[k];
      geometry_.push_back(
          phys::scatter_geometry_deg(m.theta_i_deg, m.phi_i_deg, m.theta_s_deg, m.phi_s_deg));
      auto it = std::find_if(groups_.begin(), groups_.end(), [&](const WavelengthGroup& g) {
        return g.wavelength_um == m.wavelength_um;
      });
      if (it == groups_.end()) {
        groups_.push_back({m.wavelength_um, {}});
        it = groups_.end() - 1;
      }
      it->rows.push_back(k);
      const bool has_sigma = options.use_sigma && std::isfinite(m.sigma_per_sr);
      weighted_ = weighted_ || has_sigma;
      if (options.metric == Metric::kLinear) {
        target_.push_back(m.brdf_per_sr);
        scale_.push_back(has_sigma ? m.sigma_per_sr : 1.0);
      } else {
        target_.push_back(std::log(m.brdf_per_sr));
        scale_.push_back(has_sigma ? m.sigma_per_sr / m.brdf_per_sr : 1.0);
      }
    }
    for (size_t p = 0; p < problem.params.size(); ++p)
      for (size_t c = 0; c < problem.params[p].coefficients.size(); ++c)
        if (!problem.params[p].coefficients[c].fixed) free_.push_back({p, c});
    switch (options.loss) {
      case RobustLoss::kHuber:
        loss_ = std::make_unique<ceres::HuberLoss>(options.loss_scale);
        break;
      case RobustLoss::kCauchy:
        loss_ = std::make_unique<ceres::CauchyLoss>(options.loss_scale);
        break;
      case RobustLoss::kNone: break;
    }
  }

  size_t n_residuals() const { return data_.size(); }
  size_t n_free() const { return free_.size(); }
  bool weighted() const { return weighted_; }
  const std::vector<std::pair<size_t, size_t>>& free() const { return free_; }

  const Coefficient& coefficient(size_t j) const {
    return problem_.params[free_[j].first].coefficients[free_[j].second];
  }

  // Solver variable of a coefficient value, and back.
  double to_solver(size_t j, double value) const {
    return coefficient(j).log_space ? std::log(value) : value;
  }
  double from_solver(size_t j, double x) const {
    return coefficient(j).log_space ? std::exp(x) : x;
  }
  double solver_lower(size_t j) const {
    const Coefficient& c = coefficient(j);
    if (!c.log_space) return c.lower;
    return std::log(c.lower > 0.0 ? c.lower : kLogFloorFraction * c.start);
  }
  double solver_upper(size_t j) const {
    const Coefficient& c = coefficient(j);
    if (!c.log_space) return c.upper;
    return std::isfinite(c.upper) ? std::log(c.upper) : kInf;
  }

  // Coefficient values of every parameter for solver variables x.
  std::vector<std::vector<double>> values(const double* x) const {
    std::vector<std::vector<double>> v(problem_.params.size());
    for (size_t p = 0; p < problem_.params.size(); ++p)
      for (const auto& c : problem_.params[p].coefficients) v[p].push_back(c.start);
    for (size_t j = 0; j < free_.size(); ++j)
      v[free_[j].first][free_[j].second] = from_solver(j, x[j]);
    return v;
  }

  // The model at one wavelength; nullptr when a value is outside its parameter's range.
  std::unique_ptr<phys::BrdfModel> model_at(const std::vector<std::vector<double>>& v,
                                            double wavelength_um, std::string* why) const {
    phys::ModelSpec s = problem_.base;
    try {
      for (size_t p = 0; p < problem_.params.size(); ++p) {
        const ParameterPlan& plan = problem_.params[p];
        s.params[plan.name] =
            plan.law == LawChoice::kShared ? v[p][0] : law_of(plan, v[p]).at(wavelength_um);
      }
      return phys::make_model(s);
    } catch (const InputError& e) {
      if (why) *why = e.what();
      return nullptr;
    }
  }

  // Model values at every data point; false when the model cannot be built or evaluated.
  bool model_values(const double* x, double* f, std::string* why = nullptr) const {
    const auto v = values(x);
    for (const auto& g : groups_) {
      const auto model = model_at(v, g.wavelength_um, why);
      if (!model) return false;
      try {
        for (size_t k : g.rows) f[k] = model->eval(geometry_[k], g.wavelength_um);
      } catch (const InputError& e) {
        if (why) *why = e.what();
        return false;
      }
    }
    for (size_t k = 0; k < data_.size(); ++k)
      if (!std::isfinite(f[k])) {
        if (why) *why = "the model is not finite at data line " + std::to_string(data_[k].line);
        return false;
      }
    return true;
  }

  // Weighted, robust residuals.
  bool residuals(const double* x, double* r, std::string* why = nullptr) const {
    std::vector<double> f(data_.size());
    if (!model_values(x, f.data(), why)) return false;
    for (size_t k = 0; k < data_.size(); ++k) {
      const double g =
          options_.metric == Metric::kLinear ? f[k] : std::log(std::max(f[k], kTinyBrdf));
      double rk = (g - target_[k]) / scale_[k];
      if (loss_) {
        // sign(r) sqrt(rho(r^2)): squares sum to the robust objective.
        double rho[3];
        loss_->Evaluate(rk * rk, rho);
        rk = std::copysign(std::sqrt(rho[0]), rk);
      }
      r[k] = rk;
    }
    return true;
  }

  // Central-difference Jacobian column j into col (size N); false if neither side is valid.
  bool jacobian_column(const double* x, const double* r0, size_t j, double* col) const {
    const size_t n = data_.size(), p = free_.size();
    std::vector<double> xp(x, x + p), xm(x, x + p), rp(n), rm(n);
    const double h = kDiffStep * std::max(std::fabs(x[j]), 1.0);
    xp[j] = x[j] + h;
    xm[j] = x[j] - h;
    const bool ok_p = residuals(xp.data(), rp.data());
    const bool ok_m = residuals(xm.data(), rm.data());
    if (ok_p && ok_m) {
      for (size_t k = 0; k < n; ++k) col[k] = (rp[k] - rm[k]) / (2.0 * h);
    } else if (ok_p) {
      for (size_t k = 0; k < n; ++k) col[k] = (rp[k] - r0[k]) / h;
    } else if (ok_m) {
      for (size_t k = 0; k < n; ++k) col[k] = (r0[k] - rm[k]) / h;
    } else {
      return false;
    }
    return true;
  }

 private:
  const FitProblem& problem_;
  const std::vector<Measurement>& data_;
  FitOptions options_;
  std::vector<phys::ScatterGeometry> geometry_;
  std::vector<WavelengthGroup> groups_;
  std::vector<double> target_, scale_;
  std::vector<std::pair<size_t, size_t>> free_;
  std::unique_ptr<ceres::LossFunction> loss_;
  bool weighted_ = false;
};

// All residuals as one Ceres cost function over one-dimensional parameter blocks.
class AllPointsCost final : public ceres::CostFunction {
 public:
  explicit AllPointsCost(const Evaluator& e) : e_(e) {
    set_num_residuals(static_cast<int>(e.n_residuals()));
    for (size_t j = 0; j < e.n_free(); ++j) mutable_parameter_block_sizes()->push_back(1);
  }

  bool Evaluate(double const* const* parameters, double* residuals,
                double** jacobians) const override {
    const size_t p = e_.n_free();
    std::vector<double> x(p);
    for (size_t j = 0; j < p; ++j) x[j] = parameters[j][0];
    if (!e_.residuals(x.data(), residuals)) return false;
    if (jacobians == nullptr) return true;
    for (size_t j = 0; j < p; ++j)
      if (jacobians[j] != nullptr && !e_.jacobian_column(x.data(), residuals, j, jacobians[j]))
        return false;
    return true;
  }

 private:
  const Evaluator& e_;
};

struct SolveOutcome {
  std::vector<double> x;
  double cost = kInf;
  int iterations = 0;
  std::string message;
  bool converged = false;
};

SolveOutcome solve_from(const Evaluator& e, std::vector<double> x, const FitOptions& options) {
  SolveOutcome out;
  const size_t p = e.n_free();
  {
    std::vector<double> r(e.n_residuals());
    if (!e.residuals(x.data(), r.data())) return out;  // infeasible start
  }
  ceres::Problem::Options po;
  po.cost_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  ceres::Problem problem(po);
  AllPointsCost cost(e);
  std::vector<double*> blocks;
  for (size_t j = 0; j < p; ++j) blocks.push_back(&x[j]);
  problem.AddResidualBlock(&cost, nullptr, blocks);
  for (size_t j = 0; j < p; ++j) {
    if (std::isfinite(e.solver_lower(j)))
      problem.SetParameterLowerBound(&x[j], 0, e.solver_lower(j));
    if (std::isfinite(e.solver_upper(j)))
      problem.SetParameterUpperBound(&x[j], 0, e.solver_upper(j));
  }
  ceres::Solver::Options so;
  so.minimizer_type = ceres::TRUST_REGION;
  so.trust_region_strategy_type = ceres::LEVENBERG_MARQUARDT;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = options.max_iterations;
  so.function_tolerance = options.function_tolerance;
  so.gradient_tolerance = 1e-12;
  so.parameter_tolerance = 1e-10;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  ceres::Solver::Summary summary;
  ceres::Solve(so, &problem, &summary);
  out.x = x;
  out.cost = summary.IsSolutionUsable() ? summary.final_cost : kInf;
  out.iterations = static_cast<int>(summary.iterations.size());
  out.message = summary.message;
  out.converged = summary.termination_type == ceres::CONVERGENCE;
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Planning

void set_law(ParameterPlan& p, LawChoice law, const std::vector<double>& wavelengths) {
  if (wavelengths.empty()) throw InputError("no data wavelengths to plan a spectral law on");
  // The template for "value" coefficients: the current first coefficient of a value law.
  Coefficient value = p.coefficients.empty() ? Coefficient{} : p.coefficients.front();
  value.name = "value";
  const double lambda_ref = geometric_mean(wavelengths);
  // Current start value of the parameter (for the sigma-g laws' starts).
  double start = value.start;
  if (p.law == LawChoice::kSigmaGRough || p.law == LawChoice::kSigmaGPolished) {
    std::vector<double> v;
    for (const auto& c : p.coefficients) v.push_back(c.start);
    start = law_of(p, v).at(lambda_ref);
  }
  p.law = law;
  p.coefficients.clear();
  p.nodes_um.clear();
  switch (law) {
    case LawChoice::kShared:
      value.start = start;
      p.coefficients = {value};
      break;
    case LawChoice::kTable:
      value.start = start;
      p.nodes_um = wavelengths;
      p.coefficients.assign(wavelengths.size(), value);
      break;
    case LawChoice::kPower: {
      value.start = start;
      Coefficient exponent;
      exponent.name = "exponent";
      exponent.start = 0.0;
      exponent.lower = -4.0;
      exponent.upper = 4.0;
      p.coefficients = {value, exponent};
      if (!(p.lambda0_um > 0.0)) p.lambda0_um = lambda_ref;
      break;
    }
    case LawChoice::kSigmaGRough:
    case LawChoice::kSigmaGPolished: {
      if (!(p.scale > 0.0)) p.scale = phys::default_sigma_g_scale(p.name);
      if (!(p.scale > 0.0))
        throw InputError("parameter '" + p.name + "': law '" + law_choice_name(law) +
                         "' needs a scale (parameter = scale * sigma_g; m and sigma_g have "
                         "defaults)");
      const double sigma_g = std::max(start, 1e-6) / p.scale;
      if (law == LawChoice::kSigmaGRough) {
        // eq 147 inverted at the start: sigma_s = sigma_g l_c / sqrt(2), l_c held at 10 um.
        Coefficient lc = positive_coefficient("lc_um", 10.0, 0.0, 1e4);
        lc.fixed = true;
        Coefficient ss =
            positive_coefficient("sigma_s_um", sigma_g * lc.start / std::sqrt(2.0), 0.0, 100.0);
        p.coefficients = {ss, lc};
      } else {
        // eq 153 inverted at the reference wavelength: l_c = lambda / (pi sqrt(2) sigma_g).
        p.coefficients = {positive_coefficient(
            "lc_um", lambda_ref / (phys::kPi * std::sqrt(2.0) * sigma_g), 0.0, 1e4)};
      }
      break;
    }
  }
  for (auto& c : p.coefficients) finish_coefficient(c);
}

FitProblem plan_fit(const phys::ModelSpec& base, const std::vector<Measurement>& data,
                    const std::vector<std::pair<std::string, LawChoice>>& laws) {
  const phys::ResolvedSpec resolved = phys::resolve_spec(base);
  FitProblem problem;
  problem.base = base;
  const auto wavelengths = distinct_wavelengths(data);
  double min_f = kInf;
  for (const auto& m : data) min_f = std::min(min_f, m.brdf_per_sr);
  for (const auto& info : resolved.info->params) {
    if (base.params.count(info.name)) continue;
    if (base.index.has_value() && (info.name == "n" || info.name == "kappa")) continue;
    ParameterPlan p;
    p.name = info.name;
    Coefficient c;
    c.name = "value";
    c.start = info.default_value;
    c.lower = info.min_value;
    c.upper = info.max_value;
    // Exclusive ends: nudge a linear bound inside; a log-space coefficient never reaches 0.
    if (info.min_exclusive && info.min_value != 0.0)
      c.lower = info.min_value + 1e-12 * std::max(1.0, std::fabs(info.min_value));
    if (info.max_exclusive && std::isfinite(info.max_value))
      c.upper = info.max_value - 1e-12 * std::max(1.0, std::fabs(info.max_value));
    if (info.name == "rho_d" && std::isfinite(min_f)) c.start = phys::kPi * min_f;
    finish_coefficient(c);
    p.coefficients = {c};
    problem.params.push_back(p);
  }
  for (const auto& [name, law] : laws) {
    auto it = std::find_if(problem.params.begin(), problem.params.end(),
                           [&](const ParameterPlan& p) { return p.name == name; });
    if (it == problem.params.end())
      throw InputError("law for '" + name + "': not a fitted parameter of model '" + base.model +
                       "' (it is fixed by the spec, or unknown)");
    set_law(*it, law, wavelengths);
  }
  return problem;
}

std::vector<BadRow> rows_unusable_for_metric(const std::vector<Measurement>& data, Metric metric) {
  std::vector<BadRow> out;
  if (metric != Metric::kLog) return out;
  for (const auto& m : data)
    if (!(m.brdf_per_sr > 0.0))
      out.push_back({m.line, "field 'brdf_per_sr' = 0: the log metric needs f > 0"});
  return out;
}

// ---------------------------------------------------------------------------------------------
// Statistics

ResidualStats residual_stats(const std::vector<Measurement>& data,
                             const std::vector<double>& model_brdf, Metric metric,
                             const std::vector<size_t>& subset) {
  std::vector<size_t> idx = subset;
  if (idx.empty()) {
    idx.resize(data.size());
    std::iota(idx.begin(), idx.end(), size_t{0});
  }
  ResidualStats s;
  s.n = idx.size();
  if (s.n == 0) return s;
  double sum_rel2 = 0, sum_res = 0, sum_res2 = 0, sum_g = 0;
  auto g = [&](double x) {
    return metric == Metric::kLinear ? x : std::log(std::max(x, kTinyBrdf));
  };
  for (size_t k : idx) {
    const double y = data[k].brdf_per_sr, f = model_brdf[k];
    // eq 157: relative difference with the measurement in the denominator.
    const double rel = (y - f) / y;
    sum_rel2 += rel * rel;
    s.max_abs_relative = std::max(s.max_abs_relative, std::fabs(rel));
    const double res = g(f) - g(y);
    sum_res += res;
    sum_res2 += res * res;
    sum_g += g(y);
  }
  const double n = static_cast<double>(s.n);
  s.d = std::sqrt(sum_rel2);
  s.rms_relative = s.d / std::sqrt(n);
  s.mean_metric_residual = sum_res / n;
  s.rms_metric_residual = std::sqrt(sum_res2 / n);
  const double mean_g = sum_g / n;
  double ss_tot = 0;
  for (size_t k : idx)
    ss_tot += (g(data[k].brdf_per_sr) - mean_g) * (g(data[k].brdf_per_sr) - mean_g);
  s.r2 = ss_tot > 0 ? 1.0 - sum_res2 / ss_tot : std::numeric_limits<double>::quiet_NaN();
  return s;
}

// ---------------------------------------------------------------------------------------------
// The fit, in steps

namespace {

// The inputs checked, and the free coefficients finished (log space from the lower bound).
FitProblem checked_problem(const FitProblem& problem_in, const std::vector<Measurement>& data,
                           const FitOptions& options) {
  if (data.empty()) throw InputError("no data to fit");
  if (options.starts < 1) throw InputError("the number of starts must be >= 1");
  for (const auto& b : rows_unusable_for_metric(data, options.metric))
    throw InputError("line " + std::to_string(b.line) + ": " + b.reason);
  FitProblem problem = problem_in;
  for (auto& p : problem.params)
    for (auto& c : p.coefficients) {
      if (c.lower > c.upper)
        throw InputError("parameter '" + p.name + "' " + c.name + ": lower bound " +
                         std::to_string(c.lower) + " > upper bound " + std::to_string(c.upper));
      if (c.fixed) continue;
      finish_coefficient(c);
    }
  return problem;
}

// Coefficients the data cannot see (zero Jacobian column at the start) are held fixed in
// `problem`; returns their "parameter/coefficient" tags. Throws when the start cannot be
// evaluated.
std::vector<std::string> hold_unconstrained(FitProblem& problem,
                                            const std::vector<Measurement>& data,
                                            const FitOptions& options) {
  Evaluator e0(problem, data, options);
  const size_t n = e0.n_residuals(), p = e0.n_free();
  std::vector<double> x(p), r(n), col(n);
  for (size_t j = 0; j < p; ++j) x[j] = e0.to_solver(j, e0.coefficient(j).start);
  std::string why;
  if (!e0.residuals(x.data(), r.data(), &why))
    throw InputError("the model cannot be evaluated at the start values: " + why);
  std::vector<std::pair<size_t, size_t>> hold;
  for (size_t j = 0; j < p; ++j) {
    if (!e0.jacobian_column(x.data(), r.data(), j, col.data())) continue;
    const bool zero = std::all_of(col.begin(), col.end(), [](double v) { return v == 0.0; });
    if (zero) hold.push_back(e0.free()[j]);
  }
  std::vector<std::string> unconstrained;
  for (const auto& [pi, ci] : hold) {
    problem.params[pi].coefficients[ci].fixed = true;
    unconstrained.push_back(problem.params[pi].name + "/" +
                            problem.params[pi].coefficients[ci].name);
  }
  return unconstrained;
}

// Starts: the given one, then options.starts - 1 Latin-hypercube points in the solver's
// variables (within kLogStartSpan of the start in log space, one unit or |x0| in linear space,
// clipped to the bounds), from options.seed.
std::vector<std::vector<double>> multi_starts(const Evaluator& e, const FitOptions& options) {
  const size_t p = e.n_free();
  std::vector<std::vector<double>> starts;
  std::vector<double> x0(p);
  for (size_t j = 0; j < p; ++j) x0[j] = e.to_solver(j, e.coefficient(j).start);
  starts.push_back(x0);
  const int extra = options.starts - 1;
  if (extra <= 0 || p == 0) return starts;
  RandomStream rng(options.seed);
  std::vector<std::vector<double>> lhs(static_cast<size_t>(extra), std::vector<double>(p));
  for (size_t j = 0; j < p; ++j) {
    const bool log_space = e.coefficient(j).log_space;
    const double span = log_space ? std::log(kLogStartSpan) : std::max(1.0, std::fabs(x0[j]));
    const double lo = std::max(e.solver_lower(j), x0[j] - span);
    const double hi = std::min(e.solver_upper(j), x0[j] + span);
    std::vector<size_t> perm(static_cast<size_t>(extra));
    std::iota(perm.begin(), perm.end(), size_t{0});
    for (size_t k = perm.size(); k > 1; --k) {  // Fisher-Yates
      const size_t m = std::min(k - 1, static_cast<size_t>(rng.uniform() * static_cast<double>(k)));
      std::swap(perm[k - 1], perm[m]);
    }
    for (size_t s = 0; s < static_cast<size_t>(extra); ++s) {
      const double u = (static_cast<double>(perm[s]) + rng.uniform()) / extra;
      lhs[s][j] = lo + u * (hi - lo);
    }
  }
  for (auto& s : lhs) starts.push_back(s);
  return starts;
}

// A problem with no free coefficient: its cost at the (only) point.
SolveOutcome evaluate_without_free_coefficients(const Evaluator& e) {
  SolveOutcome outcome;
  std::vector<double> r(e.n_residuals());
  outcome.x = {};
  if (e.residuals(outcome.x.data(), r.data())) {
    outcome.cost = 0;
    for (double v : r) outcome.cost += 0.5 * v * v;
    outcome.converged = true;
    outcome.message = "no free coefficients";
  }
  return outcome;
}

// Solves from every start (one evaluation when nothing is free) and keeps the lowest cost;
// every start's cost and the best start's index go into `result`.
SolveOutcome best_of_starts(const Evaluator& e, const std::vector<std::vector<double>>& starts,
                            const FitOptions& options, FitResult& result) {
  const size_t p = e.n_free();
  SolveOutcome best;
  for (size_t s = 0; s < starts.size(); ++s) {
    const SolveOutcome outcome =
        p > 0 ? solve_from(e, starts[s], options) : evaluate_without_free_coefficients(e);
    result.start_costs.push_back(outcome.cost);
    if (outcome.cost < best.cost) {
      best = outcome;
      result.best_start = static_cast<int>(s);
    }
    if (p == 0) break;
  }
  if (!std::isfinite(best.cost))
    throw InputError("the fit failed from every start (the model could not be evaluated)");
  return best;
}

// The residuals' Jacobian (n x p) at x, whose residuals are r; a column neither side of which
// can be evaluated is 0.
Eigen::MatrixXd jacobian_at(const Evaluator& e, const std::vector<double>& x,
                            const std::vector<double>& r) {
  const size_t n = e.n_residuals(), p = e.n_free();
  Eigen::MatrixXd J(n, p);
  std::vector<double> col(n);
  for (size_t j = 0; j < p; ++j) {
    if (!e.jacobian_column(x.data(), r.data(), j, col.data()))
      std::fill(col.begin(), col.end(), 0.0);
    for (size_t k = 0; k < n; ++k)
      J(static_cast<Eigen::Index>(k), static_cast<Eigen::Index>(j)) = col[k];
  }
  return J;
}

// 1-sigma of each solver variable from cov = s^2 (J^T J)^-1, s^2 = sum r^2 / (N - P), through
// the eigen-decomposition of J^T J: eigenvalues below 1e-12 of the largest are the null space,
// and a variable with a component over 1e-6 there has an infinite sigma. Infinite everywhere
// when N <= P or nothing is free.
std::vector<double> solver_sigmas(const Eigen::MatrixXd& J, const std::vector<double>& r) {
  const size_t n = static_cast<size_t>(J.rows()), p = static_cast<size_t>(J.cols());
  std::vector<double> sigma_x(p, kInf);
  if (p == 0 || n <= p) return sigma_x;
  double sum_r2 = 0;
  for (double v : r) sum_r2 += v * v;
  const double s2 = sum_r2 / static_cast<double>(n - p);
  const Eigen::MatrixXd JtJ = J.transpose() * J;
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(JtJ);
  const Eigen::VectorXd eigenvalues = es.eigenvalues();
  const Eigen::MatrixXd eigenvectors = es.eigenvectors();
  const double largest = eigenvalues.cwiseAbs().maxCoeff();
  Eigen::MatrixXd inverse =
      Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(p), static_cast<Eigen::Index>(p));
  std::vector<bool> null_space(p, false);
  for (Eigen::Index i = 0; i < eigenvalues.size(); ++i) {
    if (largest > 0 && eigenvalues(i) > 1e-12 * largest) {
      inverse += eigenvectors.col(i) * eigenvectors.col(i).transpose() / eigenvalues(i);
    } else {
      for (size_t j = 0; j < p; ++j)
        if (std::fabs(eigenvectors(static_cast<Eigen::Index>(j), i)) > 1e-6) null_space[j] = true;
    }
  }
  for (size_t j = 0; j < p; ++j) {
    const auto jj = static_cast<Eigen::Index>(j);
    sigma_x[j] = null_space[j] ? kInf : std::sqrt(s2 * inverse(jj, jj));
  }
  return sigma_x;
}

// The fitted plan (fitted values as starts), one FittedCoefficient per coefficient (value,
// sigma in value units, fixed / held / at a bound), the laws of the varying parameters and the
// spec with the shared ones as constants.
void record_fitted_parameters(const Evaluator& e, const FitProblem& problem_in,
                              const FitProblem& problem, const SolveOutcome& best,
                              const std::vector<double>& sigma_x,
                              const std::vector<std::string>& unconstrained, FitResult& result) {
  const size_t p = e.n_free();
  result.problem = problem;
  const auto values = e.values(best.x.data());
  for (size_t pi = 0; pi < problem.params.size(); ++pi)
    for (size_t ci = 0; ci < problem.params[pi].coefficients.size(); ++ci)
      result.problem.params[pi].coefficients[ci].start = values[pi][ci];
  for (size_t pi = 0; pi < problem.params.size(); ++pi) {
    const ParameterPlan& plan = result.problem.params[pi];
    for (size_t ci = 0; ci < plan.coefficients.size(); ++ci) {
      FittedCoefficient fc;
      fc.parameter = plan.name;
      fc.name = plan.coefficients[ci].name;
      fc.value = plan.coefficients[ci].start;
      fc.fixed = problem_in.params[pi].coefficients[ci].fixed;  // same layout as `problem`
      const std::string tag = plan.name + "/" + fc.name;
      fc.unconstrained =
          std::find(unconstrained.begin(), unconstrained.end(), tag) != unconstrained.end();
      fc.sigma = 0.0;
      for (size_t j = 0; j < p; ++j) {
        if (e.free()[j] != std::make_pair(pi, ci)) continue;
        fc.sigma = e.coefficient(j).log_space ? fc.value * sigma_x[j] : sigma_x[j];
        const double x = best.x[j];
        const double tol = 1e-8 * (1.0 + std::fabs(x));
        fc.at_bound =
            std::fabs(x - e.solver_lower(j)) < tol || std::fabs(x - e.solver_upper(j)) < tol;
      }
      result.coefficients.push_back(fc);
    }
    if (plan.law == LawChoice::kShared) {
      result.spec.params[plan.name] = plan.coefficients[0].start;
    } else {
      std::vector<double> v;
      for (const auto& c : plan.coefficients) v.push_back(c.start);
      result.laws.push_back({plan.name, law_of(plan, v)});
    }
  }
  phys::ModelSpec spec = problem.base;
  for (const auto& [k, v] : result.spec.params) spec.params[k] = v;
  result.spec = spec;
}

// Residual statistics of the rows whose `key` (wavelength or incident angle) is each of `keys`.
template <class Key>
std::vector<ResidualStats> residual_stats_by(const std::vector<Measurement>& data,
                                             const std::vector<double>& model_brdf, Metric metric,
                                             const std::vector<double>& keys, Key key) {
  std::vector<ResidualStats> groups;
  for (double value : keys) {
    std::vector<size_t> rows;
    for (size_t k = 0; k < data.size(); ++k)
      if (key(data[k]) == value) rows.push_back(k);
    ResidualStats stats = residual_stats(data, model_brdf, metric, rows);
    stats.key = value;
    groups.push_back(stats);
  }
  return groups;
}

std::vector<double> distinct_incident_angles_deg(const std::vector<Measurement>& data) {
  std::vector<double> theta_i_deg;
  for (const auto& m : data) theta_i_deg.push_back(m.theta_i_deg);
  std::sort(theta_i_deg.begin(), theta_i_deg.end());
  theta_i_deg.erase(std::unique(theta_i_deg.begin(), theta_i_deg.end()), theta_i_deg.end());
  return theta_i_deg;
}

// sum ((f_fit - f_meas) / sigma)^2 / (N - P) when every row has a sigma; NaN otherwise.
double reduced_chi2(const std::vector<Measurement>& data, const std::vector<double>& model_brdf,
                    size_t n_free) {
  const size_t n = data.size();
  double chi2 = 0;
  for (size_t k = 0; k < n; ++k) {
    if (!std::isfinite(data[k].sigma_per_sr)) return std::numeric_limits<double>::quiet_NaN();
    const double z = (model_brdf[k] - data[k].brdf_per_sr) / data[k].sigma_per_sr;
    chi2 += z * z;
  }
  return chi2 / static_cast<double>(n - n_free);
}

}  // namespace

FitResult fit_model(const FitProblem& problem_in, const std::vector<Measurement>& data,
                    const FitOptions& options) {
  FitProblem problem = checked_problem(problem_in, data, options);
  const std::vector<std::string> unconstrained = hold_unconstrained(problem, data, options);

  Evaluator e(problem, data, options);
  const size_t n = e.n_residuals(), p = e.n_free();
  if (n < p)
    throw InputError(std::to_string(n) + " data points cannot determine " + std::to_string(p) +
                     " free coefficients");

  FitResult result;
  const SolveOutcome best = best_of_starts(e, multi_starts(e, options), options, result);

  // Model values, Jacobian and covariance at the optimum.
  std::vector<double> r(n), f(n);
  (void)e.residuals(best.x.data(), r.data());
  (void)e.model_values(best.x.data(), f.data());
  const std::vector<double> sigma_x = solver_sigmas(jacobian_at(e, best.x, r), r);
  record_fitted_parameters(e, problem_in, problem, best, sigma_x, unconstrained, result);

  result.fitted_brdf = f;
  result.total = residual_stats(data, f, options.metric);
  result.by_wavelength = residual_stats_by(data, f, options.metric, distinct_wavelengths(data),
                                           [](const Measurement& m) { return m.wavelength_um; });
  result.by_theta_i = residual_stats_by(data, f, options.metric, distinct_incident_angles_deg(data),
                                        [](const Measurement& m) { return m.theta_i_deg; });
  if (e.weighted() && n > p) result.chi2_reduced = reduced_chi2(data, f, p);
  result.cost = best.cost;
  result.n_points = n;
  result.n_free = p;
  result.iterations = best.iterations;
  result.termination = best.message;
  result.converged = best.converged;
  result.metric = options.metric;
  result.loss = options.loss;
  result.loss_scale = options.loss_scale;
  result.weighted = e.weighted();
  result.seed = options.seed;
  result.starts = options.starts;
  return result;
}

std::unique_ptr<phys::BrdfModel> fitted_model(const FitResult& r) {
  return phys::make_spectral_model(r.spec, r.laws);
}

}  // namespace brdf::fit
