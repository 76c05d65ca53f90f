// The seed's findings about fitting spectral BRDF data (chapters V and VI), reproduced on
// synthetic CASI-like scans (lut/fit/synth.h) of known surfaces. Each test prints its numbers;
// the tolerances state how much of the effect must be seen.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "lut/fit/fitter.h"
#include "lut/fit/synth.h"
#include "lut/physics/constants.h"
#include "lut/physics/geometry.h"
#include "lut/physics/reflectance.h"
#include "lut/physics/spectral_interp.h"
#include "lut/physics/spectral_model.h"

namespace brdf::fit {
namespace {

// The truths below were measured with the first release's K (eq 114, g frozen): kept, the
// findings concern Cook-Torrance fits to an MBK-shaped lobe, not K.
phys::ModelSpec frozen_g(phys::ModelSpec s) {
  s.flags["renormalize"] = true;
  return s;
}

phys::ModelSpec spec(const std::string& model, std::map<std::string, double> params) {
  phys::ModelSpec s;
  s.model = model;
  s.params = std::move(params);
  return s;
}

// Ni at 3.39 um (the seed's Figure 71), held fixed in every fit as the seed did.
const std::map<std::string, double> kNi = {{"n", 4.0605}, {"kappa", 12.497}};

std::map<std::string, double> with(std::map<std::string, double> a,
                                   const std::map<std::string, double>& b) {
  a.insert(b.begin(), b.end());
  return a;
}

std::vector<Measurement> scan(const phys::BrdfModel& truth, double wavelength_um,
                              std::uint64_t seed, double floor = 0.0) {
  ScanPlan plan;  // theta_i = 20, 30, 40, 50 deg, theta_s to 65 deg, Table 4.1 noise
  plan.wavelengths_um = {wavelength_um};
  plan.seed = seed;
  std::vector<Measurement> out;
  for (const auto& m : synthesize_scan(truth, plan))
    if (m.brdf_per_sr > floor) out.push_back(m);
  return out;
}

FitResult fit_log(const phys::ModelSpec& base, const std::vector<Measurement>& data) {
  FitOptions opt;  // ln metric (eq 137), weighted by sigma
  opt.starts = 3;
  return fit_model(plan_fit(base, data), data, opt);
}

// Seed sections 5.2 and 6.2: "the more diffuse a material was, the better it would fit to the
// standard Cook-Torrance model ... as the BRDF became even more specular, the overall fit would
// become worse" (Figs 49 vs 50-51; explained by eq 146 vs eq 152). Truth: the MBK series
// (eq 113) for Ni, very rough (sigma_s = 10 um, l_c = 100 um: g0 ~ 1200 at 3.39 um) and polished
// (sigma_s = 0.071 um, the seed's polished Ni, l_c = 50 um: g0 < 0.07), at 3.39 and 10.6 um.
// Measured here: rms relative residual d/sqrt(N) 0.20-0.22 (rough; the noise alone gives ~0.09)
// against 1.2-1.5 (polished). Required: rough < 0.3 and polished > 4x rough at each wavelength.
TEST(SeedFindings, CookTorranceFitsVeryRoughWellAndPolishedBadly) {
  for (double w : {3.39, 10.6}) {
    const auto rough = phys::make_model(
        frozen_g(spec("mbk", with({{"sigma_s_um", 10.0}, {"lc_um", 100.0}}, kNi))));
    const auto polished = phys::make_model(
        frozen_g(spec("mbk", with({{"sigma_s_um", 0.071}, {"lc_um", 50.0}}, kNi))));
    const auto ct = spec("cook-torrance", kNi);
    const FitResult r = fit_log(ct, scan(*rough, w, 1));
    const FitResult p = fit_log(ct, scan(*polished, w, 1));
    std::printf(
        "lambda %.2f um: Cook-Torrance d (eq 157) rough %.2f (rms %.3f, N %zu), "
        "polished %.2f (rms %.3f, N %zu)\n",
        w, r.total.d, r.total.rms_relative, r.n_points, p.total.d, p.total.rms_relative,
        p.n_points);
    EXPECT_LT(r.total.rms_relative, 0.3) << w;
    EXPECT_GT(p.total.rms_relative, 4.0 * r.total.rms_relative) << w;
  }
}

// Seed Table 6.1 and Figs 74-81: replacing F, sigma, G and the cos^4 normalization by Q (eq 156)
// lowers d for rough samples at every wavelength, "little change at small angle ... noticeably
// better at large angle". Seed (Rough Al, ln metric): d = 3.23 -> 3.10 (3.39 um), 4.09 -> 3.62
// (6.4 um), 7.36 -> 7.16 (10.6 um); Infragold 4.43 -> 3.82 (3.39 um) ... (1% to 25% lower).
// Truth: the MBK series for a rough Ni surface (sigma_s = 10 um, l_c = 30 um: a broad lobe,
// slope ~0.67) without a diffuse term, fitted without rho_d as the seed did; samples below
// 3e-4 1/sr (the noise floor) dropped. Measured: d 2.76 -> 2.18 (3.39), 2.77 -> 2.17 (6.4),
// 2.81 -> 2.17 (10.6), i.e. 21-23% lower; the noise alone gives ~2.0. Required: >= 10% lower
// at each wavelength, and a larger relative gain at |theta_s| >= 45 deg than at |theta_s| <= 20.
TEST(SeedFindings, Eq156LowersFitErrorForRoughSurfacesMostAtLargeAngles) {
  const auto truth =
      phys::make_model(frozen_g(spec("mbk", with({{"sigma_s_um", 10.0}, {"lc_um", 30.0}}, kNi))));
  for (double w : {3.39, 6.4, 10.6}) {
    const auto data = scan(*truth, w, 2, 3e-4);
    const FitResult ct = fit_log(spec("cook-torrance", with({{"rho_d", 0.0}}, kNi)), data);
    const FitResult q = fit_log(spec("cook-torrance-q", kNi), data);
    std::vector<size_t> small, large;
    for (size_t k = 0; k < data.size(); ++k) {
      if (data[k].theta_s_deg <= 20.0) small.push_back(k);
      if (data[k].theta_s_deg >= 45.0) large.push_back(k);
    }
    const auto ct_s = residual_stats(data, ct.fitted_brdf, Metric::kLog, small);
    const auto q_s = residual_stats(data, q.fitted_brdf, Metric::kLog, small);
    const auto ct_l = residual_stats(data, ct.fitted_brdf, Metric::kLog, large);
    const auto q_l = residual_stats(data, q.fitted_brdf, Metric::kLog, large);
    std::printf(
        "lambda %5.2f um: d Cook-Torrance %.2f, eq 156 %.2f (%.0f%% lower); "
        "|theta_s| <= 20: %.2f -> %.2f, >= 45: %.2f -> %.2f\n",
        w, ct.total.d, q.total.d, 100 * (1 - q.total.d / ct.total.d), ct_s.d, q_s.d, ct_l.d, q_l.d);
    EXPECT_LT(q.total.d, 0.9 * ct.total.d) << w;
    EXPECT_LT(q_l.d / ct_l.d, q_s.d / ct_s.d) << w;
  }
}

// Seed Figs 34-37 (and 12-15 for NEF data): eq 93 linear interpolation between 3.39 and
// 10.6 um predicts the BRDF at 8.0 um worst near the specular peak. Truth: Cook-Torrance (eq 72)
// for Ni with a constant diffuse part (rho_d = 0.05) and a lobe whose width follows the
// polished law of eq 153 (m = sqrt(2) lambda / (pi l_c sqrt 2), l_c = 40 um: m = 0.027 at
// 3.39 um, 0.064 at 8 um, 0.084 at 10.6 um), theta_i = 40 deg as in Figs 34-35; eq 93 with the
// fixed reference theta_i' = 20 deg and the true DHR at 8 um. Relative error eps of eq 94.
// Measured: max |eps| 5.3 within 25 deg of specular, 1e-5 beyond 40 deg. Required: > 0.5
// near the peak, < 0.05 in the far wings. A joint spectral fit of the same two scans (law
// sigma-g-polished for m, eq 153) predicts 8 um to within 10% near the peak (measured 0.7%).
TEST(SeedFindings, Eq93InterpolationErrsMostNearTheSpecularPeak) {
  phys::SpectralParameter m{"m", {}};
  m.law.kind = phys::SpectralLawKind::kSigmaGPolished;
  m.law.coefficients = {40.0};
  m.law.scale = std::sqrt(2.0);
  const phys::SpectralModel truth(
      spec("cook-torrance", with({{"rho_s", 0.25}, {"rho_d", 0.05}}, kNi)), {m});
  const auto target_dhr = [&](double ti, double pi, double w) {
    return phys::dhr(truth, ti, pi, w).value;
  };
  const auto interp = phys::SpectralInterpolator::from_model(truth, {3.39, 10.6}, target_dhr);

  // The spectral fit from noisy scans at the two laser wavelengths.
  std::vector<Measurement> data = scan(truth, 3.39, 3);
  for (const auto& r : scan(truth, 10.6, 4)) data.push_back(r);
  FitOptions opt;
  opt.starts = 2;
  const FitResult fit = fit_model(
      plan_fit(spec("cook-torrance", kNi), data, {{"m", LawChoice::kSigmaGPolished}}), data, opt);
  const auto fitted = fitted_model(fit);

  double near = 0, far = 0, fit_near = 0;
  for (double ts = -60; ts <= 65; ts += 1) {
    const auto g = phys::scatter_geometry_deg(40, 0, std::fabs(ts), ts >= 0 ? 180 : 0);
    const double f = truth.eval(g, 8.0);
    // eq 94
    const double eps = (f - interp.eq93(g, 8.0)) / f;
    const double eps_fit = (f - fitted->eval(g, 8.0)) / f;
    const double offset = std::fabs(ts - 40);
    if (offset <= 25) {
      near = std::max(near, std::fabs(eps));
      fit_near = std::max(fit_near, std::fabs(eps_fit));
    }
    if (offset >= 40) far = std::max(far, std::fabs(eps));
  }
  std::printf(
      "eq 93 at 8 um, theta_i = 40: max |eps| %.3f within 25 deg of specular, %.2e beyond "
      "40 deg; spectral fit (eq 153 law): %.3f near the peak (l_c = %.2f +- %.2f um)\n",
      near, far, fit_near, fit.coefficients[1].value, fit.coefficients[1].sigma);
  EXPECT_GT(near, 0.5);
  EXPECT_LT(far, 0.05);
  EXPECT_LT(fit_near, 0.1);
}

}  // namespace
}  // namespace brdf::fit
