// DHR (eq 28) and HDR (eqs 1, 29): closed forms, non-reciprocal models, an independent
// brute-force integral, energy, and the edges of the domain.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <memory>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "lut/physics/reflectance.h"

namespace brdf::phys {
namespace {

const ModelInfo& test_info() {
  static const ModelInfo info = [] {
    ModelInfo i;
    i.name = "test-local";
    return i;
  }();
  return info;
}

// f = rho_d / pi, optionally claiming a lobe so that the half-vector path is exercised.
class ConstantBrdf final : public BrdfModel {
 public:
  ConstantBrdf(double rho_d, double claimed_width) : rho_d_(rho_d), width_(claimed_width) {}
  double eval(const ScatterGeometry&, double) const override { return rho_d_ / kPi; }
  const ModelInfo& info() const override { return test_info(); }
  double lobe_width_rad(double, double) const override { return width_; }

 private:
  double rho_d_, width_;
};

// "Priest with F = 1": f = D_b(theta_h) sigma, D_b the normalized Beckmann distribution
// (eq 43, normalized as eq 41) and sigma = 1 / (4 cos theta_i cos theta_s) (eq 37).
class BeckmannUnitFresnel final : public BrdfModel {
 public:
  explicit BeckmannUnitFresnel(double m) : m_(m) {}
  double eval(const ScatterGeometry& g, double) const override {
    // No surface reflection at 90 deg (seed section 3.4): sigma diverges there.
    if (g.cos_theta_i <= 0.0 || g.cos_theta_s <= 0.0 || g.degenerate_half_vector) return 0.0;
    const double c2 = g.cos_theta_h * g.cos_theta_h;
    const double t = g.tan_theta_h / m_;
    const double d = std::exp(-t * t) / (kPi * m_ * m_ * c2 * c2);
    return d / (4.0 * g.cos_theta_i * g.cos_theta_s);
  }
  const ModelInfo& info() const override { return test_info(); }
  double lobe_width_rad(double, double) const override { return m_; }

 private:
  double m_;
};

// Not reciprocal: f = (a + b cos theta_i) / pi, so DHR(theta_i) = a + b cos theta_i and
// HDR(theta_s) = a + 2 b / 3 for every theta_s.
class LinearInIncidence final : public BrdfModel {
 public:
  LinearInIncidence(double a, double b) : a_(a), b_(b) {}
  double eval(const ScatterGeometry& g, double) const override {
    return (a_ + b_ * g.cos_theta_i) / kPi;
  }
  const ModelInfo& info() const override { return test_info(); }
  double lobe_width_rad(double, double) const override { return 0.0; }

 private:
  double a_, b_;
};

// A normalized, non-reciprocal Phong lobe about the mirror direction r of w_i plus a diffuse
// part: f = kd / pi + ks (n + 1) / (2 pi) cos^n(alpha) / cos(theta_s), cos(alpha) = w_s . r.
// DHR = kd + ks * (fraction of the lobe above the horizon) <= kd + ks; at normal incidence
// (or for a lobe far from the horizon) DHR = kd + ks exactly and HDR = kd + ks (n+1)/(n+2).
class NormalizedPhong final : public BrdfModel {
 public:
  NormalizedPhong(double kd, double ks, double n) : kd_(kd), ks_(ks), n_(n) {}
  double eval(const ScatterGeometry& g, double) const override {
    double f = kd_ / kPi;
    if (g.cos_theta_s <= 0.0) return f;  // the 1/cos(theta_s) lobe term: none at 90 deg
    const double ca = dot(g.ws, mirror_direction(g.wi));
    if (ca > 0.0) f += ks_ * (n_ + 1.0) / (2.0 * kPi) * std::pow(ca, n_) / g.cos_theta_s;
    return f;
  }
  const ModelInfo& info() const override { return test_info(); }
  double lobe_width_rad(double, double) const override { return 1.0 / std::sqrt(2.0 * n_); }

 private:
  double kd_, ks_, n_;
};

// The lobe of BeckmannUnitFresnel weighted by cos(theta_i): not reciprocal, narrow.
class WeightedBeckmann final : public BrdfModel {
 public:
  explicit WeightedBeckmann(double m) : base_(m), m_(m) {}
  double eval(const ScatterGeometry& g, double l) const override {
    return base_.eval(g, l) * (0.5 + g.cos_theta_i);
  }
  const ModelInfo& info() const override { return test_info(); }
  double lobe_width_rad(double, double) const override { return m_; }

 private:
  BeckmannUnitFresnel base_;
  double m_;
};

constexpr double kLambda = 10.0;
double deg(double d) { return d * kDegToRad; }

// Independent brute force: midpoint rule in polar coordinates (alpha, beta) about the mirror
// direction r of the fixed direction (no half vectors, no adaptivity). For each beta the ray
// from r meets the horizon at alpha_max(beta) = gamma + pi/2, gamma = atan2(B, A), where
// z(alpha) = A cos(alpha) + B sin(alpha); alpha = alpha_max t^2 (the sqrt mapping crowds nodes
// into the specular lobe) keeps the integrand smooth on t in [0, 1], so the midpoint rule has
// an error expansion in even powers of 1/n_t and one Richardson step (n_t, 2 n_t) removes the
// leading term. The beta rule is periodic (spectrally accurate).
double brute_force_pass(const BrdfModel& model, double theta_f, double phi_f,
                        bool fixed_is_incident, int n_t, int n_beta) {
  const Vec3 wf = direction_from_angles(theta_f, phi_f);
  const Vec3 r = mirror_direction(wf);
  const Vec3 helper = std::fabs(r.z) < 0.9 ? Vec3{0, 0, 1} : Vec3{1, 0, 0};
  const Vec3 e1 = normalized(cross(helper, r));
  const Vec3 e2 = cross(r, e1);
  long double sum = 0.0L;
  const double dt = 1.0 / n_t, db = kTwoPi / n_beta;
  for (int j = 0; j < n_beta; ++j) {
    const double b = (j + 0.5) * db;
    const Vec3 dir = std::cos(b) * e1 + std::sin(b) * e2;
    const double alpha_max = std::atan2(dir.z, r.z) + 0.5 * kPi;
    long double ray = 0.0L;
    for (int i = 0; i < n_t; ++i) {
      const double t = (i + 0.5) * dt;
      const double alpha = alpha_max * t * t;
      const double sa = std::sin(alpha);
      Vec3 wo = normalized(std::cos(alpha) * r + sa * dir);
      if (wo.z < 0.0) wo.z = 0.0;
      const ScatterGeometry g =
          fixed_is_incident ? make_scatter_geometry(wf, wo) : make_scatter_geometry(wo, wf);
      // f cos(theta_o) dw, dw = sin(alpha) dalpha dbeta, dalpha = 2 alpha_max t dt
      ray += model.eval(g, kLambda) * wo.z * sa * 2.0 * alpha_max * t;
    }
    sum += ray;
  }
  return static_cast<double>(sum * dt * db);
}

double brute_force(const BrdfModel& model, double theta_f, double phi_f, bool fixed_is_incident,
                   int n_t, int n_beta) {
  const double coarse = brute_force_pass(model, theta_f, phi_f, fixed_is_incident, n_t, n_beta);
  const double fine = brute_force_pass(model, theta_f, phi_f, fixed_is_incident, 2 * n_t, n_beta);
  return (4.0 * fine - coarse) / 3.0;
}

// Reference: a constant BRDF rho_d / pi has DHR = HDR = rho_d (eq 4); to 4 ulp on the
// spherical-coordinate path, 1e-12 when pushed through the half-vector path.
TEST(Reflectance, LambertianIsExactlyRhoD) {
  for (double rho : {0.1, 0.5, 0.9, 1.0}) {
    const ConstantBrdf lam(rho, 0.0);
    for (double th : {0.0, 30.0, 60.0, 85.0, 89.9, 90.0}) {
      const auto r = dhr(lam, deg(th), 0.0, kLambda);
      EXPECT_NEAR(r.value, rho, 4.0 * std::numeric_limits<double>::epsilon()) << th;
      EXPECT_TRUE(r.converged);
      EXPECT_NEAR(hdr(lam, deg(th), 0.0, kLambda).value, rho, 4e-16) << th;
    }
    const ConstantBrdf via_half_vector(rho, 0.01);
    for (double th : {0.0, 45.0, 85.0}) {
      const auto r = dhr(via_half_vector, deg(th), 0.0, kLambda);
      EXPECT_NEAR(r.value, rho, 1e-12 * rho) << th;
      EXPECT_NEAR(hdr(via_half_vector, deg(th), 0.3, kLambda).value, rho, 1e-12 * rho) << th;
    }
  }
}

// Reference: at normal incidence w_s is above the horizon iff theta_h < 45 deg, so for the
// normalized Beckmann lobe with sigma (eqs 37, 41, 43) DHR(0) = 1 - exp(-1 / m^2) exactly.
// Tolerance 1e-10 relative; the error estimate must cover the true error.
TEST(Reflectance, BeckmannClosedFormAtNormalIncidence) {
  for (double m : {0.005, 0.05, 0.2, 0.5, 1.0, 2.0}) {
    const BeckmannUnitFresnel model(m);
    const double exact = -std::expm1(-1.0 / (m * m));
    const auto r = dhr(model, 0.0, 0.0, kLambda);
    EXPECT_NEAR(r.value / exact, 1.0, 1e-10) << "m = " << m;
    EXPECT_LE(std::fabs(r.value - exact), std::fmax(r.error_estimate, 1e-15)) << "m = " << m;
    EXPECT_TRUE(r.converged);
    std::printf(
        "[ measured ] Beckmann m = %-5g DHR(0): rel. error %.2g, estimate %.2g, %ld evals\n", m,
        std::fabs(r.value / exact - 1.0), r.error_estimate / exact, r.evaluations);
  }
}

// Reference: for m = 0.005 the mass of the lobe beyond the horizon is below exp(-76) up to
// theta_i = 85 deg, and int D (w_i.h) dw_h = cos(theta_i) (eq 41 plus isotropy), so
// DHR = HDR = 1 to double precision although the peak reaches 4e5 1/sr. Tolerance 1e-10.
TEST(Reflectance, NarrowBeckmannLobeIntegratesToOneUpTo85Degrees) {
  const BeckmannUnitFresnel model(0.005);
  for (double th : {0.0, 10.0, 30.0, 45.0, 60.0, 75.0, 80.0, 85.0}) {
    const ScatterGeometry spec = scatter_geometry_deg(th, 0.0, th, 180.0);
    const double peak = model.eval(spec, kLambda);
    const auto r = dhr(model, deg(th), 0.0, kLambda);
    EXPECT_NEAR(r.value, 1.0, 1e-10) << th << " deg, peak " << peak << " 1/sr";
    EXPECT_TRUE(r.converged);
    const auto rh = hdr(model, deg(th), 0.0, kLambda);
    EXPECT_NEAR(rh.value, 1.0, 1e-10) << th;
    if (th == 85.0) {
      EXPECT_GT(peak, 4e5);
      std::printf(
          "[ measured ] m = 0.005, theta_i = 85 deg (peak %.3g 1/sr): DHR - 1 = %.2g, "
          "%ld evals\n",
          peak, r.value - 1.0, r.evaluations);
    }
  }
}

// Reference: closed forms of the non-reciprocal models; DHR and HDR differ as they must.
// Tolerance 1e-12 (diffuse) and 1e-10 (narrow Phong lobe, n = 1e5, peak 1.8e5 1/sr at 85 deg).
TEST(Reflectance, NonReciprocalModelsDistinguishDhrFromHdr) {
  const LinearInIncidence lin(0.3, 0.6);
  for (double th : {0.0, 20.0, 50.0, 80.0, 90.0}) {
    EXPECT_NEAR(dhr(lin, deg(th), 0.0, kLambda).value, 0.3 + 0.6 * std::cos(deg(th)), 1e-12);
    EXPECT_NEAR(hdr(lin, deg(th), 0.0, kLambda).value, 0.3 + 0.4, 1e-12);
  }
  const double n = 1e5;
  const NormalizedPhong phong(0.2, 0.7, n);
  for (double th : {0.0, 30.0, 60.0, 85.0}) {
    EXPECT_NEAR(dhr(phong, deg(th), 0.0, kLambda).value, 0.9, 1e-10) << th;
    EXPECT_NEAR(hdr(phong, deg(th), 0.0, kLambda).value, 0.2 + 0.7 * (n + 1) / (n + 2), 1e-10)
        << th;
  }
  // A wide lobe at normal incidence: the hemisphere about r is the upper hemisphere.
  const NormalizedPhong wide(0.1, 0.8, 3.0);
  EXPECT_NEAR(dhr(wide, 0.0, 0.0, kLambda).value, 0.9, 1e-10);
  EXPECT_NEAR(hdr(wide, 0.0, 0.0, kLambda).value, 0.1 + 0.8 * 4.0 / 5.0, 1e-10);
}

// Reference: independent brute-force integral (above). Narrow lobes (m = 0.005): (800 + 1600)
// x 640 nodes, tolerance 3e-8 relative: at 85 deg the brute force itself is off by ~1e-8 and
// converges onto the adaptive value as its nodes grow (2.8e-8, 8.9e-9, 3.6e-9 at n_t = 600,
// 800, 1000); the closed form above holds the adaptive result to 1e-10 there. Wide lobes:
// (300 + 600) x 240 nodes, tolerance 1e-9 (measured agreement 2e-11 or better).
void expect_matches_brute_force(const BrdfModel& model, double th, bool incident, int n_t,
                                int n_beta, double tol) {
  const double phi = 0.4;  // off the x axis, to exercise the azimuth handling
  const double bf = brute_force(model, deg(th), phi, incident, n_t, n_beta);
  const auto r = incident ? dhr(model, deg(th), phi, kLambda) : hdr(model, deg(th), phi, kLambda);
  EXPECT_NEAR(r.value / bf, 1.0, tol) << (incident ? "DHR" : "HDR") << " at " << th << " deg";
  std::printf("[ measured ] %s(%4.1f deg) = %.12f, brute force %.12f, rel. diff %.2g\n",
              incident ? "DHR" : "HDR", th, r.value, bf, r.value / bf - 1.0);
}

TEST(Reflectance, NarrowLobeDhrMatchesBruteForce) {
  const BeckmannUnitFresnel narrow(0.005);
  for (double th : {20.0, 85.0}) expect_matches_brute_force(narrow, th, true, 800, 640, 3e-8);
}

TEST(Reflectance, NarrowNonReciprocalLobeHdrMatchesBruteForce) {
  const WeightedBeckmann weighted(0.005);
  for (double th : {40.0, 85.0}) expect_matches_brute_force(weighted, th, false, 800, 640, 3e-8);
}

TEST(Reflectance, WideLobeMatchesBruteForce) {
  const BeckmannUnitFresnel wide(0.5);
  for (double th : {30.0, 70.0, 85.0}) expect_matches_brute_force(wide, th, true, 300, 240, 1e-9);
  const WeightedBeckmann weighted(0.3);
  expect_matches_brute_force(weighted, 60.0, false, 300, 240, 1e-9);
  const NormalizedPhong phong(0.3, 0.6, 20.0);
  for (double th : {50.0, 85.0}) {
    expect_matches_brute_force(phong, th, true, 300, 240, 1e-9);
    expect_matches_brute_force(phong, th, false, 300, 240, 1e-9);
  }
}

// Energy: the normalized Phong mixture promises DHR <= kd + ks = 0.9, with equality while the
// lobe stays above the horizon; checked from 0 to 90 deg for narrow and wide lobes (slack 1e-9).
TEST(Reflectance, NormalizedModelConservesEnergy) {
  for (double n : {5.0, 100.0, 1e4}) {
    const NormalizedPhong model(0.3, 0.6, n);
    double previous = 1.0;
    for (double th = 0.0; th <= 90.0; th += 7.5) {
      const double d = dhr(model, deg(th), 0.0, kLambda).value;
      EXPECT_LE(d, 0.9 + 1e-9) << "n " << n << ", " << th << " deg";
      EXPECT_GE(d, 0.3 - 1e-9);
      EXPECT_LE(d, previous + 1e-9);  // the lobe only loses area to the horizon as theta_i grows
      previous = d;
    }
  }
}

// Isotropic models do not care about phi_i; anisotropy-agnostic azimuth handling (1e-11).
TEST(Reflectance, AzimuthOfTheFixedDirectionIsHandled) {
  const BeckmannUnitFresnel model(0.1);
  const double ref = dhr(model, deg(50.0), 0.0, kLambda).value;
  for (double phi : {0.7, 2.5, -1.9, 6.0})
    EXPECT_NEAR(dhr(model, deg(50.0), phi, kLambda).value, ref, 1e-11) << phi;
}

// Edges: exactly 90 deg gives the model's own limit (no surface reflection), no NaN; bad
// angles are InputError; a starved budget reports not converged, with a finite estimate.
TEST(Reflectance, EdgesOfTheDomain) {
  const BeckmannUnitFresnel model(0.01);
  const auto r90 = dhr(model, kPi / 2, 0.0, kLambda);
  EXPECT_TRUE(std::isfinite(r90.value));
  EXPECT_EQ(r90.value, 0.0);
  const NormalizedPhong phong(0.25, 0.5, 50.0);
  // At grazing incidence the mirror direction lies in the horizon and exactly half of the
  // Phong lobe (by the z -> -z symmetry) is above it: 0.25 + 0.5 / 2.
  EXPECT_NEAR(dhr(phong, kPi / 2, 0.0, kLambda).value, 0.5, 1e-9);

  EXPECT_THROW(dhr(model, deg(90.5), 0.0, kLambda), InputError);
  EXPECT_THROW(dhr(model, -0.1, 0.0, kLambda), InputError);
  EXPECT_THROW(hdr(model, std::nan(""), 0.0, kLambda), InputError);
  EXPECT_THROW(hdr(model, 0.1, std::nan(""), kLambda), InputError);

  // A budget too small for the request: refinement stops, the result says so, and the true
  // value still lies within the (finite) error estimate. The first pass over the initial
  // panels always runs; the budget may be overshot by one outer refinement step.
  const BeckmannUnitFresnel wide(0.5);
  const double truth = dhr(wide, deg(85.0), 0.0, kLambda).value;
  ReflectanceOptions starved;
  starved.rel_tol = 1e-14;
  starved.max_evaluations = 30000;
  const auto rs = dhr(wide, deg(85.0), 0.0, kLambda, starved);
  EXPECT_FALSE(rs.converged);
  EXPECT_TRUE(std::isfinite(rs.error_estimate));
  EXPECT_LE(std::fabs(rs.value - truth), rs.error_estimate);
  EXPECT_LE(rs.evaluations, 30000 + 50000);
}

// Tolerance control: a tighter request (1e-12) converges and agrees with the default to the
// default's tolerance; a loose one (1e-6) meets itself. Costs are printed.
TEST(Reflectance, ToleranceRequestsAreMet) {
  const BeckmannUnitFresnel model(0.2);
  ReflectanceOptions tight, loose;
  tight.rel_tol = 1e-12;
  loose.rel_tol = 1e-6;
  const auto def = dhr(model, deg(70.0), 0.0, kLambda);
  const auto t = dhr(model, deg(70.0), 0.0, kLambda, tight);
  const auto l = dhr(model, deg(70.0), 0.0, kLambda, loose);
  EXPECT_TRUE(t.converged);
  EXPECT_NEAR(def.value / t.value, 1.0, 1e-9);
  EXPECT_NEAR(l.value / t.value, 1.0, 1e-6);
  std::printf("[ measured ] m = 0.2 at 70 deg: %ld evals for 1e-6, %ld for 1e-9, %ld for 1e-12\n",
              l.evaluations, def.evaluations, t.evaluations);
}

// The catalogue's Cook-Torrance (registered: a missing entry is a failure, not a skip): its DHR
// is finite, converged and agrees with the brute force; energy is checked only where the model
// promises it.
TEST(Reflectance, CatalogueCookTorranceIntegrates) {
  ASSERT_NE(find_model("cook-torrance"), nullptr) << "cook-torrance is not in model_catalogue()";
  ModelSpec spec;
  spec.model = "cook-torrance";
  const auto model = make_model(spec);
  for (double th : {10.0, 60.0}) {
    const auto r = dhr(*model, deg(th), 0.0, kLambda);
    ASSERT_TRUE(std::isfinite(r.value));
    EXPECT_TRUE(r.converged);
    const double bf = brute_force(*model, deg(th), 0.0, true, 600, 480);
    EXPECT_NEAR(r.value / bf, 1.0, 2e-8) << th;
    if (model->info().energy_conserving) { EXPECT_LE(r.value, 1.0 + 1e-9); }
  }
}

}  // namespace
}  // namespace brdf::phys
