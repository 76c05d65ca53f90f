// Decision 5: a measured scan of an MBK surface holds the coherent specular spike
// exp(-g_s) F convolved with the instrument's aperture, which the models' BRDF (the incoherent
// part) cannot represent; `--exclude-specular-deg` / exclude_specular_cone removes it.
// Reference: the parameters the synthetic scan was made from (MBK series, K = 1), the spike
// added here as exp(-g_s) F times a Gaussian aperture of 0.25 deg (per steradian, on the
// projected solid angle).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <map>
#include <string>

#include "lut/fit/fitter.h"
#include "lut/fit/measurements.h"
#include "lut/fit/synth.h"
#include "lut/physics/constants.h"
#include "lut/physics/model.h"
#include "lut/physics/wave_optics.h"

namespace brdf::fit {
namespace {

phys::ModelSpec mbk_spec(std::map<std::string, double> params) {
  phys::ModelSpec s;
  s.model = "mbk";
  s.params = std::move(params);
  s.options = {{"renormalize", "none"}};
  return s;
}

Measurement row(double theta_i_deg, double theta_s_deg, double phi_s_deg) {
  Measurement m;
  m.wavelength_um = 10.0;
  m.theta_i_deg = theta_i_deg;
  m.theta_s_deg = theta_s_deg;
  m.phi_s_deg = phi_s_deg;
  m.brdf_per_sr = 1.0;
  return m;
}

TEST(FitSpecularExclusion, AngleFromSpecularIsExactOnAndOffTheMirror) {
  EXPECT_NEAR(angle_from_specular_deg(row(30.0, 30.0, 180.0)), 0.0, 1e-12);
  EXPECT_NEAR(angle_from_specular_deg(row(30.0, 30.5, 180.0)), 0.5, 1e-12);
  EXPECT_NEAR(angle_from_specular_deg(row(30.0, 30.0, 0.0)), 60.0, 1e-12);
  std::size_t n = 0;
  const std::vector<Measurement> rows = {row(30.0, 30.0, 180.0), row(30.0, 31.5, 180.0),
                                         row(30.0, 20.0, 180.0)};
  EXPECT_EQ(exclude_specular_cone(rows, 1.0, &n).size(), 2u);
  EXPECT_EQ(n, 1u);
  EXPECT_EQ(exclude_specular_cone(rows, 0.0, &n).size(), 3u);
  EXPECT_EQ(n, 0u);
}

TEST(FitSpecularExclusion, ScanWithTheCoherentSpikeFitsOnlyWhenTheConeIsExcluded) {
  // sigma_s 0.5 um, l_c 20 um at 10.6 um: g_s = 0.26-0.31 at 20-40 deg, so the spike carries
  // ~0.7 F, peak ~6e3 1/sr against a lobe of ~10 1/sr; the cone, 1.5 deg = 6 aperture sigmas,
  // leaves exp(-18) of the peak (1e-4 1/sr).
  const std::map<std::string, double> truth_p = {
      {"sigma_s_um", 0.5}, {"lc_um", 20.0}, {"n", 4.06}, {"kappa", 12.5}};
  const auto truth = phys::make_model(mbk_spec(truth_p));
  ScanPlan plan;
  plan.wavelengths_um = {10.6};
  plan.theta_i_deg = {20, 40};
  plan.coarse_step_deg = 2.0;
  plan.seed = 3;
  std::vector<Measurement> data;
  const double sigma_ap = 0.25 * phys::kDegToRad;
  for (Measurement m : synthesize_scan(*truth, plan)) {
    if (!(m.brdf_per_sr > 3e-4)) continue;
    const double d = angle_from_specular_deg(m) * phys::kDegToRad;
    const double w = phys::mbk_coherent_reflectance(0.5, m.wavelength_um,
                                                    m.theta_i_deg * phys::kDegToRad, {4.06, 12.5});
    m.brdf_per_sr +=
        w * std::exp(-0.5 * d * d / (sigma_ap * sigma_ap)) /
        (2.0 * phys::kPi * sigma_ap * sigma_ap * std::cos(m.theta_s_deg * phys::kDegToRad));
    data.push_back(m);
  }
  FitOptions opt;
  opt.starts = 2;
  const phys::ModelSpec base = mbk_spec({{"n", 4.06}, {"kappa", 12.5}});
  std::size_t excluded = 0;
  const std::vector<Measurement> clean = exclude_specular_cone(data, 1.5, &excluded);
  EXPECT_GT(excluded, 10u);
  auto coefficient = [](const FitResult& r, const std::string& name) {
    for (const auto& c : r.coefficients)
      if (c.parameter == name) return c;
    return FittedCoefficient{};
  };
  auto value = [&](const FitResult& r, const std::string& name) {
    return coefficient(r, name).value;
  };
  const FitResult with = fit_model(plan_fit(base, clean), clean, opt);
  const FitResult without = fit_model(plan_fit(base, data), data, opt);
  std::printf(
      "excluded: sigma_s %.4f +- %.4f, l_c %.3f +- %.3f, rms %.4f; kept: sigma_s %.4f, "
      "l_c %.3f, rms %.4f\n",
      value(with, "sigma_s_um"), coefficient(with, "sigma_s_um").sigma, value(with, "lc_um"),
      coefficient(with, "lc_um").sigma, with.total.rms_relative, value(without, "sigma_s_um"),
      value(without, "lc_um"), without.total.rms_relative);
  // Excluded: the truth within 3 reported sigmas plus the log metric's bias (0.4%); kept: far.
  EXPECT_NEAR(value(with, "sigma_s_um"), 0.5, 3 * coefficient(with, "sigma_s_um").sigma + 0.002);
  EXPECT_NEAR(value(with, "lc_um"), 20.0, 3 * coefficient(with, "lc_um").sigma + 0.08);
  EXPECT_GT(std::fabs(value(without, "lc_um") - 20.0) / 20.0 +
                std::fabs(value(without, "sigma_s_um") - 0.5) / 0.5,
            0.1);
  EXPECT_GT(without.total.rms_relative, 5.0 * with.total.rms_relative);
}

}  // namespace
}  // namespace brdf::fit
