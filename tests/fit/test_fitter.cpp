// Fits of synthetic scans (lut/fit/synth.h): every catalogue model round-trips, parameters come
// back within their reported uncertainties, spectral laws, multi-start reproducibility, robust
// loss, held parameters and the guards.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "lut/fit/fitter.h"
#include "lut/fit/synth.h"
#include "lut/io/model_toml.h"
#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"
#include "lut/physics/spectral_model.h"

namespace brdf::fit {
namespace {

phys::ModelSpec spec(const std::string& model, std::map<std::string, double> params) {
  phys::ModelSpec s;
  s.model = model;
  s.params = std::move(params);
  return s;
}

std::vector<Measurement> above(const std::vector<Measurement>& rows, double floor) {
  std::vector<Measurement> out;
  for (const auto& m : rows)
    if (m.brdf_per_sr > floor) out.push_back(m);
  return out;
}

const FittedCoefficient& coefficient(const FitResult& r, const std::string& param,
                                     const std::string& name = "value", size_t index = 0) {
  size_t seen = 0;
  for (const auto& c : r.coefficients)
    if (c.parameter == param && c.name == name && seen++ == index) return c;
  throw std::runtime_error("no coefficient " + param + "/" + name);
}

ScanPlan small_plan(std::vector<double> wavelengths, std::vector<double> theta_i,
                    std::uint64_t seed) {
  ScanPlan p;
  p.wavelengths_um = std::move(wavelengths);
  p.theta_i_deg = std::move(theta_i);
  p.coarse_step_deg = 2.0;
  p.seed = seed;
  return p;
}

// Every model of the catalogue: noise-free data from parameters 1.3x (or 0.8x) their defaults
// are fitted from the defaults and reproduced to 1e-6 relative rms (a round trip through the
// solver; parameters themselves need not come back where a model is degenerate, e.g. mbk-rough
// depends on sigma_s / l_c only). n, kappa are held at Ni's 3.39 um index.
TEST(FitRoundTrip, EveryCatalogueModelReproducesItsOwnData) {
  for (const auto& e : phys::model_catalogue()) {
    SCOPED_TRACE(e.info.name);
    phys::ModelSpec truth = spec(e.info.name, {});
    phys::ModelSpec base = truth;
    if (e.info.uses_index) base.params = truth.params = {{"n", 4.06}, {"kappa", 12.5}};
    // MBK: K = 1 (the energy K builds its tables anew for every trial model; a round trip
    // through the solver does not depend on K).
    if (e.info.name.rfind("mbk", 0) == 0) base.options = truth.options = {{"renormalize", "none"}};
    for (const auto& p : e.info.params) {
      if (p.name == "n" || p.name == "kappa") continue;
      for (double f : {1.3, 0.8}) {
        phys::ModelSpec t = truth;
        t.params[p.name] = p.default_value == 0.0 ? 0.01 : p.default_value * f;
        try {
          (void)phys::make_model(t);
          truth = t;
          break;
        } catch (const phys::InputError&) {}
      }
    }
    const auto model = phys::make_model(truth);
    ScanPlan plan = small_plan({10.6}, {20, 50}, 1);
    plan.noise = false;
    const auto data = above(synthesize_scan(*model, plan), 1e-6);
    FitOptions opt;
    opt.starts = 2;
    const FitResult r = fit_model(plan_fit(base, data), data, opt);
    EXPECT_LT(r.total.rms_relative, 1e-6);
    EXPECT_GT(r.total.r2, 1.0 - 1e-9);
  }
}

// Reference: the parameters the data were made from; tolerance 3 reported sigmas. Linear metric
// weighted by sigma: the Gaussian noise of synthesize_scan is unbiased in f. Over 8 noise seeds
// the rms pull (fit - truth) / sigma must be that of a standard normal: within [0.5, 1.6]
// (the 99% band of a chi distribution with 16 degrees of freedom, / sqrt(16), is [0.6, 1.45]).
TEST(FitRecovery, CookTorranceParametersWithinReportedUncertainty) {
  const auto truth = phys::make_model(
      spec("cook-torrance",
           {{"rho_s", 0.3}, {"m", 0.2}, {"rho_d", 0.02}, {"n", 4.06}, {"kappa", 12.5}}));
  double sum_pull2 = 0;
  int pulls = 0;
  for (std::uint64_t seed = 1; seed <= 8; ++seed) {
    const auto data = synthesize_scan(*truth, small_plan({10.6}, {20, 40}, seed));
    FitOptions opt;
    opt.metric = Metric::kLinear;
    opt.starts = 1;
    const FitResult r =
        fit_model(plan_fit(spec("cook-torrance", {{"n", 4.06}, {"kappa", 12.5}}), data), data, opt);
    for (const auto& [name, value] : {std::pair{"rho_s", 0.3}, {"m", 0.2}, {"rho_d", 0.02}}) {
      const auto& c = coefficient(r, name);
      EXPECT_NEAR(c.value, value, 3 * c.sigma) << name << " seed " << seed;
      if (std::string(name) != "rho_d") {
        sum_pull2 += std::pow((c.value - value) / c.sigma, 2);
        ++pulls;
      }
    }
    EXPECT_NEAR(r.chi2_reduced, 1.0, 0.3);
  }
  const double rms_pull = std::sqrt(sum_pull2 / pulls);
  EXPECT_GT(rms_pull, 0.5);
  EXPECT_LT(rms_pull, 1.6);
}

// The log metric (eq 137, g = ln) with relative noise: E[ln(1 + u z)] = -u^2/2 biases every value
// low by ~0.4% (u ~ 0.085), a known property of the log metric. Tolerance: 3 sigma plus that bias.
TEST(FitRecovery, MbkSeriesSurfaceStatisticsInLogMetric) {
  phys::ModelSpec t =
      spec("mbk", {{"sigma_s_um", 1.0}, {"lc_um", 20.0}, {"n", 4.06}, {"kappa", 12.5}});
  t.flags["renormalize"] = false;
  const auto truth = phys::make_model(t);
  const auto data = above(synthesize_scan(*truth, small_plan({3.39, 10.6}, {20, 40}, 5)), 3e-4);
  phys::ModelSpec base = spec("mbk", {{"n", 4.06}, {"kappa", 12.5}});
  base.flags["renormalize"] = false;
  FitOptions opt;
  opt.starts = 2;
  const FitResult r = fit_model(plan_fit(base, data), data, opt);
  const auto& s = coefficient(r, "sigma_s_um");
  const auto& l = coefficient(r, "lc_um");
  EXPECT_NEAR(s.value, 1.0, 3 * s.sigma + 0.004);
  EXPECT_NEAR(l.value, 20.0, 3 * l.sigma + 0.004 * 20);
  EXPECT_LT(r.total.rms_relative, 0.15);
}

// Spectral laws: data made by a SpectralModel, fitted with the same law; the law's coefficients
// come back within 3 sigma (linear metric), and the fitted model evaluates across 7.5-12.5 um.
TEST(FitSpectral, PowerLawWidthAndTabulatedReflectance) {
  phys::SpectralParameter m{"m", {}};
  m.law.kind = phys::SpectralLawKind::kPower;
  m.law.coefficients = {0.25, -0.4};
  m.law.lambda0_um = 10.0;
  phys::SpectralParameter rho{"rho_s", {}};
  rho.law.kind = phys::SpectralLawKind::kTable;
  rho.law.nodes_um = {7.5, 10.0, 12.5};
  rho.law.coefficients = {0.7, 0.8, 0.95};
  const phys::SpectralModel truth(spec("cook-torrance-q", {{"n", 4.06}, {"kappa", 12.5}}),
                                  {m, rho});
  const auto data =
      above(synthesize_scan(truth, small_plan({7.5, 10.0, 12.5}, {20, 40}, 11)), 3e-4);
  FitProblem problem = plan_fit(spec("cook-torrance-q", {{"n", 4.06}, {"kappa", 12.5}}), data,
                                {{"m", LawChoice::kPower}, {"rho_s", LawChoice::kTable}});
  for (auto& p : problem.params)
    if (p.name == "m") p.lambda0_um = 10.0;
  FitOptions opt;
  opt.metric = Metric::kLinear;
  opt.starts = 2;
  const FitResult r = fit_model(problem, data, opt);
  const auto& m0 = coefficient(r, "m", "value");
  const auto& a = coefficient(r, "m", "exponent");
  EXPECT_NEAR(m0.value, 0.25, 3 * m0.sigma);
  EXPECT_NEAR(a.value, -0.4, 3 * a.sigma);
  for (size_t k = 0; k < 3; ++k) {
    const auto& c = coefficient(r, "rho_s", "value", k);
    EXPECT_NEAR(c.value, rho.law.coefficients[k], 3 * c.sigma) << k;
  }
  ASSERT_EQ(r.laws.size(), 2u);
  const auto fitted = fitted_model(r);
  const auto g = phys::scatter_geometry_deg(30, 0, 33, 180);
  for (double w = 7.5; w <= 12.5 + 1e-12; w += 0.25) {
    const double f = fitted->eval(g, w), f0 = truth.eval(g, w);
    EXPECT_NEAR(f, f0, 0.02 * f0) << w;
  }
}

// eq 153 (polished: sigma_g proportional to lambda) and eq 147 (very rough: independent of
// lambda) as laws for the Beckmann slope m of eq 156; l_c (and sigma_s with l_c held) recovered.
TEST(FitSpectral, SigmaGLawsOfChapterVI) {
  for (auto kind : {phys::SpectralLawKind::kSigmaGPolished, phys::SpectralLawKind::kSigmaGRough}) {
    const bool polished = kind == phys::SpectralLawKind::kSigmaGPolished;
    SCOPED_TRACE(polished ? "polished" : "rough");
    phys::SpectralParameter m{"m", {}};
    m.law.kind = kind;
    m.law.coefficients = polished ? std::vector<double>{15.0} : std::vector<double>{2.0, 10.0};
    m.law.scale = std::sqrt(2.0);
    const phys::SpectralModel truth(
        spec("cook-torrance-q", {{"rho_s", 1.0}, {"n", 4.06}, {"kappa", 12.5}}), {m});
    const auto data = above(synthesize_scan(truth, small_plan({3.39, 10.6}, {20, 40}, 3)), 3e-4);
    FitOptions opt;
    opt.metric = Metric::kLinear;
    opt.starts = 2;
    const FitResult r = fit_model(
        plan_fit(spec("cook-torrance-q", {{"n", 4.06}, {"kappa", 12.5}}), data,
                 {{"m", polished ? LawChoice::kSigmaGPolished : LawChoice::kSigmaGRough}}),
        data, opt);
    const auto& c = coefficient(r, "m", polished ? "lc_um" : "sigma_s_um");
    EXPECT_NEAR(c.value, polished ? 15.0 : 2.0, 3 * c.sigma);
    if (!polished) {
      // eq 147 sees sigma_s / l_c only: l_c is held at its start (10 um) by default.
      EXPECT_EQ(coefficient(r, "m", "lc_um").value, 10.0);
    }
  }
}

// The MBK series itself across wavelengths with n,k(lambda) from a material file (Ordal's Ni):
// shared sigma_s and l_c; the fitted TOML evaluates at every band of 7.5-12.5 um.
TEST(FitSpectral, MbkSeriesWithMaterialFileEvaluatesAcrossTheLwirBand) {
  const auto dir = std::filesystem::temp_directory_path() / "brdf_fit_mbk_nk";
  std::filesystem::create_directories(dir);
  {
    std::ofstream f(dir / "truth.toml");
    f << "model = \"mbk\"\nsigma_s_um = 1.5\nlc_um = 25\nrenormalize = false\nnk_file = \""
      << BRDF_DATA_DIR << "/nk/Ni-Ordal.yml\"\n";
  }
  const auto truth_file = io::read_model_file((dir / "truth.toml").string());
  const auto truth = io::make_model(truth_file);
  const auto data = above(synthesize_scan(*truth, small_plan({8.0, 10.6}, {20, 40}, 2)), 3e-4);
  phys::ModelSpec base = truth_file.spec;
  base.params.erase("sigma_s_um");
  base.params.erase("lc_um");
  FitOptions opt;
  opt.starts = 2;
  const FitResult r = fit_model(plan_fit(base, data), data, opt);
  const auto& s = coefficient(r, "sigma_s_um");
  EXPECT_NEAR(s.value, 1.5, 3 * s.sigma + 0.004 * 1.5);  // log-metric bias, see above
  const auto fitted = fitted_model(r);
  const auto g = phys::scatter_geometry_deg(30, 0, 30.5, 180);
  for (double w = 7.5; w <= 12.5 + 1e-12; w += 0.5) {
    const double f = fitted->eval(g, w);
    EXPECT_TRUE(std::isfinite(f) && f > 0) << w;
  }
  std::filesystem::remove_all(dir);
}

TEST(FitMultiStart, SameSeedSameFitAndBestStartIsTheLowestCost) {
  const auto truth = phys::make_model(
      spec("cook-torrance-q", {{"rho_s", 0.8}, {"m", 0.1}, {"n", 4.06}, {"kappa", 12.5}}));
  const auto data = above(synthesize_scan(*truth, small_plan({10.6}, {30}, 4)), 3e-4);
  const auto problem = plan_fit(spec("cook-torrance-q", {{"n", 4.06}, {"kappa", 12.5}}), data);
  FitOptions opt;
  opt.starts = 5;
  opt.seed = 99;
  const FitResult a = fit_model(problem, data, opt), b = fit_model(problem, data, opt);
  EXPECT_EQ(a.start_costs, b.start_costs);
  EXPECT_EQ(a.spec.params, b.spec.params);
  ASSERT_EQ(a.start_costs.size(), 5u);
  for (double c : a.start_costs) EXPECT_GE(c, a.start_costs[static_cast<size_t>(a.best_start)]);
  opt.seed = 100;
  const FitResult c = fit_model(problem, data, opt);
  EXPECT_EQ(c.start_costs[0], a.start_costs[0]);  // start 0 is the given start
  EXPECT_NE(c.start_costs[1], a.start_costs[1]);  // the hypercube depends on the seed
  EXPECT_NEAR(c.spec.params.at("m"), a.spec.params.at("m"), 1e-6);
}

// 5% of the samples replaced by 5x outliers (a glint, a bad aperture). Reference: the fit of the
// same data without outliers (sigma_clean). Plain least squares moves the width by more than
// 3 sigma_clean; a Huber loss (c = 2, in sigmas) keeps it within 1 sigma_clean of the clean fit.
TEST(FitRobustLoss, HuberResistsOutliers) {
  const auto truth = phys::make_model(
      spec("cook-torrance-q", {{"rho_s", 0.8}, {"m", 0.25}, {"n", 4.06}, {"kappa", 12.5}}));
  const auto clean = above(synthesize_scan(*truth, small_plan({10.6}, {20, 40}, 8)), 3e-4);
  auto data = clean;
  for (size_t k = 0; k < data.size(); k += 20) data[k].brdf_per_sr *= 5.0;
  const auto problem = plan_fit(spec("cook-torrance-q", {{"n", 4.06}, {"kappa", 12.5}}), data);
  FitOptions opt;
  opt.starts = 1;
  const auto clean_fit = fit_model(problem, clean, opt);
  const auto& mc = coefficient(clean_fit, "m");
  const double plain = fit_model(problem, data, opt).spec.params.at("m");
  opt.loss = RobustLoss::kHuber;
  opt.loss_scale = 2.0;
  const double robust = fit_model(problem, data, opt).spec.params.at("m");
  std::printf("m: clean %.5f +- %.5f, with outliers: plain %.5f, huber %.5f\n", mc.value, mc.sigma,
              plain, robust);
  EXPECT_GT(std::fabs(plain - mc.value), 3 * mc.sigma);
  EXPECT_LT(std::fabs(robust - mc.value), mc.sigma);
}

// Parameters the chosen composition does not use (zero derivative at the start) are held and
// reported; the others are still fitted.
TEST(FitPlanning, UnusedParametersAreHeldAndReported) {
  phys::ModelSpec t = spec("microfacet", {{"n", 4.06}, {"kappa", 12.5}, {"m", 0.15}});
  const auto truth = phys::make_model(t);
  ScanPlan plan = small_plan({10.6}, {30}, 1);
  plan.noise = false;
  const auto data = above(synthesize_scan(*truth, plan), 1e-6);
  const FitResult r = fit_model(plan_fit(spec("microfacet", {{"n", 4.06}, {"kappa", 12.5}}), data),
                                data, FitOptions{});
  EXPECT_TRUE(coefficient(r, "k").unconstrained);  // cosine-lobe exponent: not in beckmann D
  EXPECT_FALSE(coefficient(r, "m").unconstrained);
  EXPECT_NEAR(r.spec.params.at("m"), 0.15, 1e-6);
}

TEST(FitPlanning, ErrorsSayWhatIsWrong) {
  std::vector<Measurement> one(1);
  one[0] = {10.6, 20, 0, 20, 180, 1.0, 0.1, 7};
  // Log metric and a zero sample.
  std::vector<Measurement> zero = one;
  zero[0].brdf_per_sr = 0.0;
  EXPECT_EQ(rows_unusable_for_metric(zero, Metric::kLog).size(), 1u);
  EXPECT_TRUE(rows_unusable_for_metric(zero, Metric::kLinear).empty());
  try {
    (void)fit_model(plan_fit(spec("lambertian", {}), zero), zero, FitOptions{});
    FAIL();
  } catch (const phys::InputError& e) {
    EXPECT_STREQ(e.what(), "line 7: field 'brdf_per_sr' = 0: the log metric needs f > 0");
  }
  // Fewer points than unknowns.
  try {
    (void)fit_model(plan_fit(spec("cook-torrance-q", {{"n", 4}, {"kappa", 10}}), one), one,
                    FitOptions{});
    FAIL();
  } catch (const phys::InputError& e) {
    EXPECT_STREQ(e.what(), "1 data points cannot determine 2 free coefficients");
  }
  EXPECT_THROW((void)plan_fit(spec("lambertian", {}), one, {{"m", LawChoice::kPower}}),
               phys::InputError);
}

// Guard: ln(f_model) at f_model = 0 is taken at 1e-300, so a sample the model cannot reach
// (here: beyond the far wing of a polished lobe, where the series underflows to 0) gives a large
// but finite residual, and the fit still runs.
TEST(FitGuards, ZeroModelValueUnderTheLogMetricIsFinite) {
  const auto model = phys::make_model(
      spec("mbk-polished", {{"sigma_s_um", 0.01}, {"lc_um", 1000}, {"n", 4}, {"kappa", 10}}));
  ASSERT_EQ(model->eval(phys::scatter_geometry_deg(20, 0, 60, 0), 3.39), 0.0);
  std::vector<Measurement> data(3);
  data[0] = {3.39, 20, 0, 20, 180, 1e3, 1e2, 1};
  data[1] = {3.39, 20, 0, 20.01, 180, 5e2, 50, 2};
  data[2] = {3.39, 20, 0, 60, 0, 1e-4, 1e-4, 3};
  const FitResult r = fit_model(plan_fit(spec("lambertian", {}), data), data, FitOptions{});
  EXPECT_TRUE(std::isfinite(r.cost));
  FitProblem p = plan_fit(spec("mbk-polished", {{"n", 4}, {"kappa", 10}, {"lc_um", 1000}}), data);
  p.params[0].coefficients[0].start = 0.01;
  p.params[0].coefficients[0].fixed = true;
  FitOptions opt;
  opt.use_sigma = false;
  // No free coefficient: the cost at the start, which includes ln(1e-300) - ln(1e-4).
  const FitResult z = fit_model(p, data, opt);
  EXPECT_TRUE(std::isfinite(z.cost));
  EXPECT_GT(z.cost, 0.5 * std::pow(std::log(1e-300) - std::log(1e-4), 2) * 0.99);
}

}  // namespace
}  // namespace brdf::fit
