#pragma once
// Nonlinear least-squares fits of catalogue models to measured BRDF samples (seed eq 137),
// jointly across wavelengths, with Ceres Solver (Levenberg-Marquardt, dense QR).
//
// Unknowns. Every model parameter that the base spec does not hold fixed follows a law in
// wavelength (spectral_laws.h), and the law's coefficients are the unknowns:
//   shared            one value for all wavelengths (the common case, a constant)
//   table             one value per data wavelength ("free per wavelength"), linear in between
//   power             value at lambda0 and exponent
//   sigma-g-rough     eq 147 (sigma_s_um, lc_um; only their ratio is identifiable: lc_um is
//                     held fixed unless freed)
//   sigma-g-polished  eq 153 (lc_um)
// Each coefficient has a start, bounds (Ceres SetParameterLowerBound/UpperBound) and may be
// fixed. Coefficients with a non-negative lower bound are solved for in log space (x = ln p,
// bounded below by a small positive value when the bound is 0): widths and reflectances span
// decades and must stay positive.
//
// Residuals (eq 137): r = g(f_model) - g(f_meas), g(x) = x ("linear") or ln x ("log"), divided
// by the measurement's 1-sigma in that metric when sigma is given and weighting is on
// (linear: sigma; log: sigma / f_meas, the relative uncertainty). A robust loss (Huber or
// Cauchy, scale c) replaces r^2 by rho(r^2); it is applied as the residual
// sign(r) sqrt(rho(r^2)), whose squares sum to the robust objective exactly, so the solver
// minimizes sum rho(r_k^2) with Gauss-Newton on those residuals.
// Guard: ln(f_model) with f_model = 0 (beyond a lobe's support, or underflow in the far wings of
// a polished model) is taken as ln(1e-300): a large but finite residual.
//
// Derivatives: central differences of the whole residual vector in the solver's variables, step
// h = 6e-6 max(|x|, 1) (about eps^(1/3)); one-sided when one side leaves the model's parameter
// range; a coefficient is "unconstrained" (held at its start and reported) when its column of
// the Jacobian at the start is zero, e.g. a parameter the chosen composition does not use.
//
// Local minima: multi-start. Start 0 is the given/automatic start; starts 1..K-1 are a Latin
// hypercube in the bounds (log space for log coefficients; a bound that is infinite or more than
// 30x (or 1 unit for linear coefficients) from the start is replaced by that distance), drawn
// from RandomStream(seed): the same seed gives the same fit. The start with the lowest final
// cost wins (ties: the lower index).
//
// Uncertainties: cov = s^2 (J^T J)^-1 at the optimum, J the Jacobian of the residuals in the
// solver's variables, s^2 = sum r^2 / (N - P); sigma of a log-space coefficient is p sigma_x.
// A rank-deficient J^T J (eigenvalue < 1e-12 of the largest) gives sigma = inf for coefficients
// in its null space. Coefficients at an active bound are flagged; their sigma is the
// unconstrained curvature's and only indicative.
#include <cstdint>
#include <limits>
#include <string>
#include <vector>

#include "lut/fit/measurements.h"
#include "lut/physics/model.h"
#include "lut/physics/spectral_model.h"

namespace brdf::fit {

enum class Metric { kLinear, kLog };
enum class RobustLoss { kNone, kHuber, kCauchy };
enum class LawChoice { kShared, kTable, kPower, kSigmaGRough, kSigmaGPolished };

const char* metric_name(Metric m);              // "linear", "log"
const char* loss_name(RobustLoss l);            // "none", "huber", "cauchy"
const char* law_choice_name(LawChoice c);       // "shared", "table", "power", "sigma-g-rough", ...
Metric metric_from_name(const std::string& s);  // InputError if unknown
RobustLoss loss_from_name(const std::string& s);
LawChoice law_choice_from_name(const std::string& s);

constexpr double kInf = std::numeric_limits<double>::infinity();

struct Coefficient {
  std::string name;  // "value", "exponent", "sigma_s_um", "lc_um"
  double start = 0;
  double lower = -kInf, upper = kInf;
  bool fixed = false;
  bool log_space = false;  // set by plan_fit from the lower bound
};

struct ParameterPlan {
  std::string name;  // model parameter
  LawChoice law = LawChoice::kShared;
  // shared: {value}; table: one "value" per node; power: {value, exponent};
  // sigma-g-rough: {sigma_s_um, lc_um}; sigma-g-polished: {lc_um}.
  std::vector<Coefficient> coefficients;
  std::vector<double> nodes_um;  // table: the data wavelengths
  double lambda0_um = 0;         // power (0: geometric mean of the data wavelengths)
  double scale = 0;              // sigma-g laws (0: phys::default_sigma_g_scale)
  phys::TableOutside outside = phys::TableOutside::kError;
};

struct FitOptions {
  Metric metric = Metric::kLog;
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 1.0;  // c, in residual units (sigmas when weighted)
  bool use_sigma = true;    // weight by sigma_per_sr when the data have it
  int starts = 8;           // multi-start count (>= 1)
  std::uint64_t seed = 1;
  int max_iterations = 200;  // per start
  double function_tolerance = 1e-10;
};

struct FitProblem {
  phys::ModelSpec base;               // model, fixed parameters, options, flags, index
  std::vector<ParameterPlan> params;  // every parameter the fit determines
};

// Per-group residual statistics (a wavelength, an incident angle, or everything).
struct ResidualStats {
  double key = 0;  // wavelength_um or theta_i_deg (unused for the total)
  size_t n = 0;
  double d = 0;             // eq 157: || (f_meas - f_fit) / f_meas ||_2 over the group
  double rms_relative = 0;  // d / sqrt(n)
  double max_abs_relative = 0;
  double mean_metric_residual = 0;  // bias of g(f_fit) - g(f_meas) (unweighted)
  double rms_metric_residual = 0;
  double r2 = 0;  // 1 - SS_res / SS_tot of g() within the group (NaN if SS_tot = 0)
};

struct FittedCoefficient {
  std::string parameter, name;
  double value = 0, sigma = 0;
  bool fixed = false;          // fixed by the spec
  bool unconstrained = false;  // held: no effect on the model at the start
  bool at_bound = false;
};

struct FitResult {
  FitProblem problem;                         // the plan with fitted values as starts
  std::vector<phys::SpectralParameter> laws;  // for parameters that vary with wavelength
  phys::ModelSpec spec;                       // base + shared parameters as constants
  std::vector<FittedCoefficient> coefficients;
  ResidualStats total;
  std::vector<ResidualStats> by_wavelength, by_theta_i;
  double cost = 0;  // 1/2 sum of squared (robust, weighted) residuals
  double chi2_reduced = std::numeric_limits<double>::quiet_NaN();  // sum((f-y)/sigma)^2/(N-P)
  size_t n_points = 0, n_free = 0;
  int best_start = 0;
  std::vector<double> start_costs;  // final cost of every start (inf: failed)
  int iterations = 0;               // of the best start
  std::string termination;          // Ceres' message for the best start
  bool converged = false;
  std::vector<double> fitted_brdf;  // model at every data point
  Metric metric = Metric::kLog;
  RobustLoss loss = RobustLoss::kNone;
  double loss_scale = 1.0;
  bool weighted = false;
  std::uint64_t seed = 1;
  int starts = 1;
};

// The default plan for a model: every parameter of its ParamInfo table that `base` does not
// give (and not n/kappa when the index comes from a file), shared, starting from its default
// (rho_d from the data: pi * min f_meas, clamped to its range), bounded by its documented
// range. Then `laws` (name -> choice) are applied. Throws InputError for unknown names.
FitProblem plan_fit(const phys::ModelSpec& base, const std::vector<Measurement>& data,
                    const std::vector<std::pair<std::string, LawChoice>>& laws = {});

// Turns a parameter's plan into the given law (coefficients rebuilt from its current start).
void set_law(ParameterPlan& p, LawChoice law, const std::vector<double>& data_wavelengths_um);

// Rows the metric cannot use (log metric: f_meas <= 0), as BadRow with the reason.
std::vector<BadRow> rows_unusable_for_metric(const std::vector<Measurement>& data, Metric metric);

// Runs the fit. Throws InputError when the problem cannot be evaluated at its start (the
// message says why) or there are fewer data points than free coefficients.
FitResult fit_model(const FitProblem& problem, const std::vector<Measurement>& data,
                    const FitOptions& options = {});

// Residual statistics of any model against data (used by fit_model; also for comparing
// models fitted elsewhere).
ResidualStats residual_stats(const std::vector<Measurement>& data,
                             const std::vector<double>& model_brdf, Metric metric,
                             const std::vector<size_t>& subset = {});

// The fitted model (catalogue model, or phys::SpectralModel when a parameter has a law).
std::unique_ptr<phys::BrdfModel> fitted_model(const FitResult& r);

}  // namespace brdf::fit
