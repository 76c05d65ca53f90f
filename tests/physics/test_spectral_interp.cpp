// Spectral interpolation, eqs 92 and 93 (fixed and variable theta_i'), on models whose
// wavelength dependence is known in closed form.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "lut/physics/reflectance.h"
#include "lut/physics/spectral_interp.h"

namespace brdf::phys {
namespace {

const ModelInfo& test_info() {
  static const ModelInfo info = [] {
    ModelInfo i;
    i.name = "test-spectral";
    return i;
  }();
  return info;
}

double deg(double d) { return d * kDegToRad; }

// Separable: f = s(lambda) g(w_i, w_s), g a normalized Phong lobe (n = 1e4) about the mirror
// direction plus a diffuse part. DHR = s(lambda) (kd + ks) exactly while the lobe is above
// the horizon (theta_i <= 80 deg: the lobe beyond the horizon is below exp(-38)).
class SeparableModel final : public BrdfModel {
 public:
  static double scale(double lambda) {
    return 1.0 / (1.0 + 0.1 * (lambda - 10.0) * (lambda - 10.0));
  }
  static constexpr double kd = 0.2, ks = 0.6, n = 1e4;
  double eval(const ScatterGeometry& g, double lambda) const override {
    double f = kd / kPi;
    if (g.cos_theta_s > 0.0) {
      const double ca = dot(g.ws, mirror_direction(g.wi));
      if (ca > 0.0) f += ks * (n + 1.0) / (2.0 * kPi) * std::pow(ca, n) / g.cos_theta_s;
    }
    return scale(lambda) * f;
  }
  const ModelInfo& info() const override { return test_info(); }
  double lobe_width_rad(double, double) const override { return 1.0 / std::sqrt(2.0 * n); }
};

// Shape changes with wavelength: f = (a(lambda) + b(lambda) cos(theta_i) cos(theta_s)) / pi,
// DHR(theta_i, lambda) = a(lambda) + (2/3) b(lambda) cos(theta_i) (eq 28 in closed form).
class TwoComponentModel final : public BrdfModel {
 public:
  static double a(double l) { return 0.3 + 0.02 * (l - 8.0); }
  static double b(double l) { return 0.4 + 0.05 * std::sin(l); }
  static double brdf(double l, double ci, double cs) { return (a(l) + b(l) * ci * cs) / kPi; }
  static double dhr_exact(double l, double ci) { return a(l) + 2.0 / 3.0 * b(l) * ci; }
  double eval(const ScatterGeometry& g, double l) const override {
    return brdf(l, g.cos_theta_i, g.cos_theta_s);
  }
  const ModelInfo& info() const override { return test_info(); }
  double lobe_width_rad(double, double) const override { return 0.0; }
};

const std::vector<ScatterGeometry>& test_geometries() {
  static const std::vector<ScatterGeometry> gs = {
      scatter_geometry_deg(10.0, 0.0, 10.0, 180.0),  // specular
      scatter_geometry_deg(30.0, 0.0, 30.3, 179.5),  // inside the lobe
      scatter_geometry_deg(60.0, 0.0, 40.0, 120.0),  // off the lobe
      scatter_geometry_deg(0.0, 0.0, 45.0, 90.0), scatter_geometry_deg(75.0, 0.0, 75.0, 180.0)};
  return gs;
}

// Reference: for a BRDF of wavelength-independent shape both schemes are exact (the DHR
// normalization divides s(lambda) out). Truth: the model at the target wavelength. Tolerance
// 1e-9 relative (the DHR integrals' tolerance).
TEST(SpectralInterp, ExactForWavelengthIndependentShape) {
  const SeparableModel model;
  const DhrSpectrum truth_dhr = [](double, double, double l) {
    return SeparableModel::scale(l) * (SeparableModel::kd + SeparableModel::ks);
  };
  for (ReferenceIncidence mode : {ReferenceIncidence::fixed, ReferenceIncidence::variable}) {
    const auto interp =
        SpectralInterpolator::from_model(model, {8.0, 10.6, 12.0}, truth_dhr, Eq93Reference{mode});
    for (const auto& g : test_geometries()) {
      for (double l : {8.0, 9.9, 11.3}) {
        const double f = model.eval(g, l);
        EXPECT_NEAR(interp.eq93(g, l) / f, 1.0, 1e-9) << "eq 93 at " << l;
        EXPECT_NEAR(interp.eq92(g, l) / f, 1.0, 1e-9) << "eq 92 at " << l;
      }
    }
  }
}

// Reference: eqs 92 and 93 written out by hand with the closed-form BRDF and DHR of the
// two-component model (whose shape does change with wavelength); the interpolator uses
// numerical DHR integrals of the model. Tolerance 1e-9 relative. The fixed (20 deg) and
// variable (theta_i) references differ where theta_i is far from 20 deg.
TEST(SpectralInterp, MatchesEquations92And93ByHand) {
  const TwoComponentModel model;
  const DhrSpectrum truth_dhr = [](double theta, double, double l) {
    return TwoComponentModel::dhr_exact(l, std::cos(theta));
  };
  const auto fixed = SpectralInterpolator::from_model(model, {8.0, 12.0}, truth_dhr);
  const auto variable = SpectralInterpolator::from_model(
      model, {8.0, 12.0}, truth_dhr, Eq93Reference{ReferenceIncidence::variable});
  const double lk = 8.0, lj = 12.0, c20 = std::cos(deg(20.0));
  for (const auto& g : test_geometries()) {
    const double ci = g.cos_theta_i, cs = g.cos_theta_s;
    for (double l : {8.5, 9.0, 10.0, 11.5}) {
      const double wk = (lj - l) / (lj - lk), wj = (l - lk) / (lj - lk);
      const auto eq93_at = [&](double c_ref) {
        return TwoComponentModel::dhr_exact(l, c_ref) *
               (wk * TwoComponentModel::brdf(lk, ci, cs) / TwoComponentModel::dhr_exact(lk, c_ref) +
                wj * TwoComponentModel::brdf(lj, ci, cs) / TwoComponentModel::dhr_exact(lj, c_ref));
      };
      EXPECT_NEAR(fixed.eq93(g, l) / eq93_at(c20), 1.0, 1e-9);
      EXPECT_NEAR(variable.eq93(g, l) / eq93_at(ci), 1.0, 1e-9);
      const double l0 = (l - lk <= lj - l) ? lk : lj;
      const double eq92 = TwoComponentModel::dhr_exact(l, ci) /
                          TwoComponentModel::dhr_exact(l0, ci) *
                          TwoComponentModel::brdf(l0, ci, cs);
      EXPECT_NEAR(fixed.eq92(g, l) / eq92, 1.0, 1e-9);
    }
  }
  const ScatterGeometry steep = scatter_geometry_deg(75.0, 0.0, 30.0, 180.0);
  EXPECT_GT(std::fabs(fixed.eq93(steep, 10.0) / variable.eq93(steep, 10.0) - 1.0), 1e-3);
  // At a known wavelength eq 93 returns the known BRDF rescaled to the target DHR there
  // (here the model's own DHR, so the BRDF itself).
  for (const auto& g : test_geometries())
    EXPECT_NEAR(variable.eq93(g, 12.0) / model.eval(g, 12.0), 1.0, 1e-9);
}

// Over callables: a BRDF tabulated only at 8 and 12 um (asking for any other wavelength is
// an error) still interpolates, so the target wavelength is never evaluated. The pure formulas
// reduce to plain linear interpolation when the DHRs are equal.
TEST(SpectralInterp, WorksOverCallablesKnownOnlyAtTheirWavelengths) {
  const BrdfAtWavelength tabulated = [](const ScatterGeometry& g, double l) {
    if (l != 8.0 && l != 12.0) throw InputError("not tabulated");
    return TwoComponentModel::brdf(l, g.cos_theta_i, g.cos_theta_s);
  };
  const DhrSpectrum known = [](double theta, double, double l) {
    if (l != 8.0 && l != 12.0) throw InputError("not tabulated");
    return TwoComponentModel::dhr_exact(l, std::cos(theta));
  };
  const DhrSpectrum target = [](double theta, double, double l) {
    return TwoComponentModel::dhr_exact(l, std::cos(theta));
  };
  const SpectralInterpolator interp(tabulated, known, {8.0, 12.0}, target);
  const ScatterGeometry g = scatter_geometry_deg(30.0, 0.0, 20.0, 150.0);
  EXPECT_NO_THROW(interp.eq93(g, 9.3));
  EXPECT_NO_THROW(interp.eq92(g, 11.1));
  EXPECT_NO_THROW(interp.eq92(g, 3.0));  // eq 92 from the nearest, at any wavelength

  EXPECT_DOUBLE_EQ(eq93_interpolated_brdf(9.0, 8.0, 2.0, 0.5, 12.0, 4.0, 0.5, 0.5), 2.5);
  EXPECT_DOUBLE_EQ(eq92_scaled_brdf(3.0, 0.6, 0.4), 4.5);
  // Zero DHR: the BRDF is zero there, no division by zero.
  EXPECT_EQ(eq92_scaled_brdf(0.0, 0.6, 0.0), 0.0);
  EXPECT_DOUBLE_EQ(eq93_interpolated_brdf(10.0, 8.0, 0.0, 0.0, 12.0, 1.0, 0.5, 0.5), 0.5);
}

// eq 92 picks the nearest known wavelength (the shorter on a tie).
TEST(SpectralInterp, Eq92UsesTheNearestKnownWavelength) {
  std::vector<double> asked;
  const BrdfAtWavelength f = [&](const ScatterGeometry&, double l) {
    asked.push_back(l);
    return 1.0;
  };
  const DhrSpectrum one = [](double, double, double) { return 1.0; };
  const SpectralInterpolator interp(f, one, {8.0, 10.0, 12.0}, one);
  const ScatterGeometry g = scatter_geometry_deg(20.0, 0.0, 20.0, 180.0);
  for (double l : {7.0, 8.9, 9.0, 10.9, 11.1, 13.0}) interp.eq92(g, l);
  EXPECT_EQ(asked, (std::vector<double>{8.0, 8.0, 8.0, 10.0, 12.0, 12.0}));
}

TEST(SpectralInterp, RejectsInvalidUse) {
  const DhrSpectrum one = [](double, double, double) { return 1.0; };
  const BrdfAtWavelength f = [](const ScatterGeometry&, double) { return 1.0; };
  EXPECT_THROW(SpectralInterpolator(f, one, {}, one), InputError);
  EXPECT_THROW(SpectralInterpolator(f, one, {10.0, 8.0}, one), InputError);
  EXPECT_THROW(SpectralInterpolator(f, one, {8.0, 8.0}, one), InputError);
  EXPECT_THROW(SpectralInterpolator(f, one, {-1.0, 8.0}, one), InputError);
  const SpectralInterpolator single(f, one, {10.0}, one);
  const ScatterGeometry g = scatter_geometry_deg(20.0, 0.0, 20.0, 180.0);
  EXPECT_THROW(single.eq93(g, 10.0), InputError);
  EXPECT_NO_THROW(single.eq92(g, 10.0));
  const SpectralInterpolator pair(f, one, {8.0, 12.0}, one);
  EXPECT_THROW(pair.eq93(g, 7.9), InputError);
  EXPECT_THROW(pair.eq93(g, 12.1), InputError);
  EXPECT_THROW(pair.eq93(g, std::nan("")), InputError);
  EXPECT_NO_THROW(pair.eq93(g, 8.0));
  EXPECT_NO_THROW(pair.eq93(g, 12.0));
}

}  // namespace
}  // namespace brdf::phys
