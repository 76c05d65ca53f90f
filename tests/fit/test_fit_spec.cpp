// Fit specs: what is fixed and what is fitted, [param.NAME] tables, overrides, messages.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "lut/fit/fit_spec.h"
#include "lut/physics/errors.h"

namespace brdf::fit {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const phys::InputError& e) { return e.what(); }
  return "(no error)";
}

std::vector<Measurement> two_wavelengths() {
  std::vector<Measurement> d(2);
  d[0] = {3.39, 20, 0, 20, 180, 1.0, 0.1, 2};
  d[1] = {10.6, 20, 0, 20, 180, 1.0, 0.1, 3};
  return d;
}

const ParameterPlan& plan_of(const FitProblem& p, const std::string& name) {
  for (const auto& q : p.params)
    if (q.name == name) return q;
  throw std::runtime_error("no plan for " + name);
}

bool planned(const FitProblem& p, const std::string& name) {
  for (const auto& q : p.params)
    if (q.name == name) return true;
  return false;
}

TEST(FitSpec, ParametersInTheModelFileAreFixedTheOthersFitted) {
  const auto spec =
      parse_fit_spec("model = \"cook-torrance\"\nn = 4.06\nkappa = 12.5\n", "s.toml", ".");
  const auto problem = make_fit_problem(spec, two_wavelengths());
  EXPECT_EQ(problem.base.params.at("n"), 4.06);
  EXPECT_TRUE(planned(problem, "rho_s"));
  EXPECT_TRUE(planned(problem, "m"));
  EXPECT_TRUE(planned(problem, "rho_d"));
  EXPECT_FALSE(planned(problem, "n"));
  // Bounds from the documented ranges; log space for non-negative parameters.
  const auto& m = plan_of(problem, "m").coefficients.front();
  EXPECT_TRUE(m.log_space);
  EXPECT_EQ(m.upper, phys::find_model("cook-torrance")->info.params[1].max_value);
  // A model name alone fits everything (n and kappa included).
  const auto all = make_fit_problem(fit_spec_for_model("cook-torrance"), two_wavelengths());
  EXPECT_TRUE(planned(all, "n"));
  EXPECT_TRUE(planned(all, "kappa"));
}

TEST(FitSpec, ParamTablesChooseLawsStartsAndBounds) {
  const auto spec = parse_fit_spec(
      "model = \"cook-torrance-q\"\nn = 4\nkappa = 10\n"
      "[param.m]\nlaw = \"power\"\nstart = 0.2\nmin = 0.01\nmax = 1\nlambda0_um = 10\n"
      "exponent = { start = -0.5, min = -2, max = 2 }\n"
      "[param.rho_s]\nlaw = \"table\"\nstart = 0.7\noutside = \"hold\"\n",
      "s.toml", ".");
  const auto problem = make_fit_problem(spec, two_wavelengths());
  const auto& m = plan_of(problem, "m");
  EXPECT_EQ(m.law, LawChoice::kPower);
  EXPECT_EQ(m.lambda0_um, 10.0);
  ASSERT_EQ(m.coefficients.size(), 2u);
  EXPECT_EQ(m.coefficients[0].start, 0.2);
  EXPECT_EQ(m.coefficients[0].lower, 0.01);
  EXPECT_EQ(m.coefficients[1].name, "exponent");
  EXPECT_EQ(m.coefficients[1].start, -0.5);
  EXPECT_EQ(m.coefficients[1].lower, -2.0);
  EXPECT_FALSE(m.coefficients[1].log_space);
  const auto& rho = plan_of(problem, "rho_s");
  EXPECT_EQ(rho.law, LawChoice::kTable);
  EXPECT_EQ(rho.nodes_um, (std::vector<double>{3.39, 10.6}));
  EXPECT_EQ(rho.coefficients.size(), 2u);
  EXPECT_EQ(rho.coefficients[1].start, 0.7);
  EXPECT_EQ(rho.outside, phys::TableOutside::kHold);

  // value = v holds the parameter (all table nodes) fixed at v.
  const auto fixed = make_fit_problem(
      parse_fit_spec("model = \"lambertian\"\n[param.rho_d]\nlaw = \"table\"\nvalue = 0.3\n",
                     "f.toml", "."),
      two_wavelengths());
  for (const auto& c : plan_of(fixed, "rho_d").coefficients) {
    EXPECT_TRUE(c.fixed);
    EXPECT_EQ(c.start, 0.3);
  }
  // sigma-g-rough: l_c held at 10 um unless freed; sigma_s started from the slope.
  const auto rough = make_fit_problem(
      parse_fit_spec("model = \"cook-torrance-q\"\n[param.m]\nlaw = \"sigma-g-rough\"\n"
                     "lc_um = { value = 40 }\nsigma_s_um = 3\n",
                     "r.toml", "."),
      two_wavelengths());
  const auto& mr = plan_of(rough, "m");
  EXPECT_EQ(mr.coefficients[0].name, "sigma_s_um");
  EXPECT_EQ(mr.coefficients[0].start, 3.0);
  EXPECT_TRUE(mr.coefficients[1].fixed);
  EXPECT_EQ(mr.coefficients[1].start, 40.0);
  EXPECT_DOUBLE_EQ(mr.scale, std::sqrt(2.0));
}

TEST(FitSpec, SpectralLawsInTheSpecAreHeldFixed) {
  const auto spec = parse_fit_spec(
      "model = \"cook-torrance-q\"\nn = 4\nkappa = 10\n"
      "[spectral.m]\nlaw = \"sigma-g-polished\"\nlc_um = 12\n",
      "s.toml", ".");
  const auto problem = make_fit_problem(spec, two_wavelengths());
  const auto& m = plan_of(problem, "m");
  EXPECT_EQ(m.law, LawChoice::kSigmaGPolished);
  ASSERT_EQ(m.coefficients.size(), 1u);
  EXPECT_TRUE(m.coefficients[0].fixed);
  EXPECT_EQ(m.coefficients[0].start, 12.0);
  // --free turns the fixed law into a fitted one, starting from its coefficients.
  FitSpec freed = spec;
  apply_overrides(freed, parse_overrides("m", "", "", "", ""));
  const auto freed_problem = make_fit_problem(freed, two_wavelengths());
  const auto& mf = plan_of(freed_problem, "m");
  EXPECT_FALSE(mf.coefficients[0].fixed);
  EXPECT_EQ(mf.coefficients[0].start, 12.0);
}

TEST(FitSpec, CommandLineOverrides) {
  FitSpec spec =
      parse_fit_spec("model = \"cook-torrance\"\nn = 4.06\nkappa = 12.5\n", "s.toml", ".");
  apply_overrides(spec, parse_overrides("n", "rho_d=0,kappa", "m=0.3", "m=0.1:0.5", "rho_s=power"));
  const auto problem = make_fit_problem(spec, two_wavelengths());
  EXPECT_EQ(problem.base.params.at("rho_d"), 0.0);  // --fix rho_d=0
  EXPECT_FALSE(planned(problem, "rho_d"));
  EXPECT_EQ(plan_of(problem, "n").coefficients[0].start, 4.06);  // --free n
  EXPECT_FALSE(plan_of(problem, "n").coefficients[0].fixed);
  // --fix kappa (no value) on a fixed parameter keeps it fixed in the spec.
  EXPECT_EQ(problem.base.params.at("kappa"), 12.5);
  const auto& m = plan_of(problem, "m").coefficients[0];
  EXPECT_EQ(m.start, 0.3);
  EXPECT_EQ(m.lower, 0.1);
  EXPECT_EQ(m.upper, 0.5);
  EXPECT_EQ(plan_of(problem, "rho_s").law, LawChoice::kPower);
  EXPECT_EQ(error_of([] { (void)parse_overrides("", "", "m", "", ""); }),
            "--start m: expected NAME=VALUE");
  EXPECT_EQ(error_of([] { (void)parse_overrides("", "", "", "m=1", ""); }),
            "--bounds m=1: expected NAME=LO:HI");
  EXPECT_EQ(error_of([] { (void)parse_overrides("", "", "", "", "m=cubic"); }),
            "law 'cubic' is not one of: shared, table, power, sigma-g-rough, sigma-g-polished");
}

TEST(FitSpec, MessagesNameTheFileLineAndProblem) {
  const std::string head = "model = \"cook-torrance-q\"\nn = 4\nkappa = 10\n";
  EXPECT_EQ(error_of([&] { (void)parse_fit_spec(head + "[param.m]\nstep = 2\n", "s.toml", "."); }),
            "s.toml:5: [param.m]: unknown key 'step' (allowed: law, start, value, min, max, fixed, "
            "lambda0_um, exponent, sigma_s_um, lc_um, scale, outside)");
  EXPECT_EQ(error_of([&] {
              (void)parse_fit_spec(head + "[param.m]\nexponent = { slope = 2 }\n", "s.toml", ".");
            }),
            "s.toml:5: [param.m]: unknown key 'slope' in 'exponent' (allowed: start, value, min, "
            "max, fixed)");
  EXPECT_EQ(
      error_of([&] {
        (void)make_fit_problem(parse_fit_spec(head + "[param.n]\nstart = 3\n", "s.toml", "."),
                               two_wavelengths());
      }),
      "s.toml:4: [param.n]: 'n' is held fixed by the spec (remove it there, or use --free n)");
  EXPECT_EQ(error_of([&] {
              (void)make_fit_problem(parse_fit_spec(head + "[param.q]\nstart = 3\n", "s.toml", "."),
                                     two_wavelengths());
            }),
            "s.toml:4: [param.q]: model 'cook-torrance-q' has no parameter 'q'");
  EXPECT_EQ(error_of([&] {
              (void)make_fit_problem(
                  parse_fit_spec(head + "[param.m]\nstart = 20\n", "s.toml", "."),
                  two_wavelengths());
            }),
            "s.toml:4: [param.m]: start 20.0 is outside [0.0, 10.0]");
  EXPECT_EQ(error_of([&] {
              (void)make_fit_problem(
                  parse_fit_spec(head + "[param.m]\nlaw = \"sigma-g-polished\"\nstart = 0.2\n",
                                 "s.toml", "."),
                  two_wavelengths());
            }),
            "s.toml:4: [param.m]: law 'sigma-g-polished' has no 'value'; give its coefficients "
            "(sigma_s_um, lc_um) instead of start/value/min/max/fixed");
  EXPECT_EQ(error_of([&] {
              (void)make_fit_problem(
                  parse_fit_spec(head + "[param.m]\nlaw = \"power\"\nlc_um = 3\n", "s.toml", "."),
                  two_wavelengths());
            }),
            "s.toml:4: [param.m]: law 'power' has no coefficient 'lc_um'");
  EXPECT_EQ(error_of([] { (void)fit_spec_for_model("cook-torance"); }).substr(0, 30),
            "unknown model 'cook-torance' (");
}

}  // namespace
}  // namespace brdf::fit
