// Renormalization K (eq 114), the directional-hemispherical reflectance of the MBK models, and
// the registry entries. References: Marcum's Q function (the exact share of an offset 2-D
// Gaussian outside a circle, via its Bessel series), the analytic whole-plane integral of the
// eq 113 lobe, brute-force DHR integrals in direction-cosine space, and Fresnel (eq 21).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <random>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/fresnel.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "lut/physics/wave_optics.h"

namespace brdf::phys {
namespace {

using cd = std::complex<double>;

// Marcum Q_1(a, b) = exp(-(a^2+b^2)/2) sum_k (a/b)^k I_k(ab), a < b: the probability that a
// 2-D Gaussian of unit variance centred at distance a from the origin falls outside radius b.
double marcum_q1(double a, double b) {
  const double x = a * b, ratio = a / b;
  double s = 0.0, pk = 1.0;
  for (int k = 0; k < 5000; ++k) {
    const double t = pk * std::cyl_bessel_i(static_cast<double>(k), x);
    s += t;
    if (k > x && t < 1e-18 * s) break;
    pk *= ratio;
  }
  return std::exp(-0.5 * (a * a + b * b)) * s;
}

// Share outside the unit circle of a Gaussian lobe of per-axis width s centred at distance d.
double outside_share_reference(double d, double s) { return marcum_q1(d / s, 1.0 / s); }

// l_c / lambda that gives the m = 1 lobe a per-axis width s (s^2 = lambda^2 / (2 pi^2 l_c^2)).
double lc_over_lambda_for_width(double s) { return 1.0 / (kPi * std::sqrt(2.0) * s); }

TEST(WaveOpticsK, PolishedFormMatchesMarcumQ) {
  // K = 1 / (1 - Q_1(d/s, 1/s)), d = sin theta_i. Tolerance 1e-11 relative.
  const double lambda = 5.0;
  for (double s : {0.1, 0.3, 1.0})
    for (double ti : {0.0, 20.0, 50.0, 80.0, 89.0}) {
      const MbkSurface surf{0.05, lambda * lc_over_lambda_for_width(s)};
      const double K = mbk_renormalization_K(MbkForm::kPolished, surf, lambda, ti * kDegToRad);
      const double ref = 1.0 / (1.0 - outside_share_reference(std::sin(ti * kDegToRad), s));
      EXPECT_NEAR(K, ref, 1e-11 * ref) << "s " << s << " theta_i " << ti;
    }
}

TEST(WaveOpticsK, VeryRoughFormMatchesMarcumQ) {
  // Frozen very rough lobe: per-axis width s = sqrt(8) sigma_s cos(theta_i) / l_c.
  const MbkSurface surf{3.0, 40.0};
  for (double ti : {0.0, 30.0, 60.0, 70.0, 75.0}) {  // d/s^2 <= 320: I_k without overflow
    const double c = std::cos(ti * kDegToRad);
    const double s = std::sqrt(8.0) * surf.sigma_s_um * c / surf.lc_um;
    const double K = mbk_renormalization_K(MbkForm::kVeryRough, surf, 10.0, ti * kDegToRad);
    const double ref = 1.0 / (1.0 - outside_share_reference(std::sin(ti * kDegToRad), s));
    EXPECT_NEAR(K, ref, 1e-11 * ref) << ti;
  }
}

TEST(WaveOpticsK, SeriesFormMatchesPoissonMixtureOfMarcumQ) {
  // Series: K = 1 / (1 - sum_m w_m Q_1(d/s_m, 1/s_m)), w_m = Poisson(m; g0)/(1 - e^-g0),
  // s_m = s_1 sqrt(m). g0 from 0.3 to 8 (theta_i dependent), s_1 = 0.1. Tolerance 1e-11.
  const double lambda = 4.0;
  const double s1 = 0.1;
  for (double sigma : {0.05, 0.2})
    for (double ti : {10.0, 45.0, 70.0, 85.0}) {
      const MbkSurface surf{sigma, lambda * lc_over_lambda_for_width(s1)};
      const double g0 = mbk_specular_roughness_g(sigma, lambda, std::cos(ti * kDegToRad));
      double p_out = 0.0;
      for (int m = 1; m < 200; ++m) {
        const double w = std::exp(m * std::log(g0) - std::lgamma(m + 1.0) - g0) / -std::expm1(-g0);
        p_out += w * outside_share_reference(std::sin(ti * kDegToRad), s1 * std::sqrt(m));
      }
      const double K = mbk_renormalization_K(MbkForm::kSeries, surf, lambda, ti * kDegToRad);
      const double ref = 1.0 / (1.0 - p_out);
      EXPECT_NEAR(K, ref, 1e-11 * ref) << "sigma " << sigma << " theta_i " << ti << " g0 " << g0;
    }
}

TEST(WaveOpticsK, FrozenLobeIntegratesToOneMinusExpMinusG0OverThePlane) {
  // The analytic whole-plane integral behind K: int (pi l_c^2/lambda^2) exp(-g0) sum
  // g0^m/(m! m) exp(-a/m) d^2 eta = 1 - exp(-g0), here by radial Gauss-Legendre panels.
  // Tolerance 1e-9 relative.
  const double lambda = 8.0, lc = 20.0;
  for (double g0 : {1e-4, 0.5, 30.0, 900.0}) {
    const double sigma_pl = lambda / (kPi * lc * std::sqrt(2.0));
    const double width = sigma_pl * std::sqrt(std::max(1.0, g0));
    const double x8[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                          -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                          0.7966664774136267,  0.9602898564975363};
    const double w8[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                          0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                          0.2223810344533745, 0.1012285362903763};
    double sum = 0.0;
    const double h = width / 8.0;
    for (int p = 0; p < 8 * 40; ++p)
      for (int j = 0; j < 8; ++j) {
        const double eta = h * (p + 0.5 + 0.5 * x8[j]);
        const double a = mbk_lobe_exponent(lc, lambda, eta);
        sum += 0.5 * h * w8[j] * kTwoPi * eta * kPi * (lc / lambda) * (lc / lambda) *
               mbk_series(g0, a);
      }
    EXPECT_NEAR(sum, -std::expm1(-g0), 1e-9 * -std::expm1(-g0)) << g0;
  }
}

TEST(WaveOpticsK, LimitsAndMonotonicity) {
  // K >= 1; K = 1 to rounding for a narrow polished lobe at small angles (outside share
  // < 1e-17 below theta_i = 40 deg for s = 0.03); K grows with theta_i; a narrow lobe at
  // theta_i = 90 deg has about half of it outside: K -> 2 (+ O(s) from the rim's curvature).
  const double lambda = 10.0;
  const MbkSurface narrow{0.05, lambda * lc_over_lambda_for_width(0.03)};
  for (double ti : {0.0, 10.0, 25.0, 40.0})
    EXPECT_EQ(mbk_renormalization_K(MbkForm::kPolished, narrow, lambda, ti * kDegToRad), 1.0) << ti;
  const MbkSurface very_narrow{0.05, lambda * lc_over_lambda_for_width(1e-3)};
  EXPECT_NEAR(mbk_renormalization_K(MbkForm::kPolished, very_narrow, lambda, 0.5 * kPi), 2.0, 2e-3);
  for (MbkForm form : {MbkForm::kSeries, MbkForm::kPolished, MbkForm::kVeryRough})
    for (const MbkSurface& surf : {MbkSurface{0.5, 30.0}, MbkSurface{4.0, 40.0}}) {
      double prev = 1.0;
      for (double ti = 0.0; ti <= 90.0; ti += 5.0) {
        const double K = mbk_renormalization_K(form, surf, lambda, ti * kDegToRad);
        EXPECT_TRUE(std::isfinite(K));
        EXPECT_GE(K, prev * (1.0 - 1e-12)) << static_cast<int>(form) << " " << ti;
        prev = K;
      }
      EXPECT_GT(prev, 1.5);
    }
  // Guards: sigma_s = 0 (g0 = 0) uses the m = 1 lobe; the very rough lobe of zero width on the
  // rim (theta_i = 90 deg) gives K = 2.
  const MbkSurface smooth{0.0, 20.0};
  EXPECT_NEAR(mbk_renormalization_K(MbkForm::kSeries, smooth, lambda, 1.2),
              mbk_renormalization_K(MbkForm::kPolished, smooth, lambda, 1.2), 1e-15);
  EXPECT_EQ(mbk_renormalization_K(MbkForm::kVeryRough, MbkSurface{3.0, 40.0}, lambda, 0.5 * kPi),
            2.0);
}

// ---- Directional-hemispherical reflectance, brute force in direction-cosine space:
// DHR = int_disc f dalpha dbeta (cos theta_s d omega = d alpha d beta), in polar coordinates
// around the specular point with radial panels growing geometrically from a quarter of the
// lobe width, 8-point Gauss-Legendre per panel, 32 x 8 nodes in psi over [0, pi] (symmetry).

const double kX8[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                       -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                       0.7966664774136267,  0.9602898564975363};
const double kW8[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066458778873,
                       0.3626837833783620, 0.3626837833783620, 0.3137066458778873,
                       0.2223810344533745, 0.1012285362903763};

double dhr_direction_cosines(const std::function<double(const ScatterGeometry&)>& f,
                             double theta_i_rad, double lobe_width, int psi_panels = 32) {
  const double si = std::sin(theta_i_rad), ci = std::cos(theta_i_rad);
  const Vec3 wi{si, 0.0, ci};
  double sum = 0.0;
  for (int k = 0; k < psi_panels; ++k) {
    const double p0 = kPi * k / psi_panels, p1 = kPi * (k + 1) / psi_panels;
    for (int j = 0; j < 8; ++j) {
      const double psi = 0.5 * (p0 + p1) + 0.5 * (p1 - p0) * kX8[j];
      const double wp = 0.5 * (p1 - p0) * kW8[j];
      const double ux = std::cos(psi), uy = std::sin(psi);
      const double cu = -si * ux;  // centre (-si, 0) . u
      const double R = -cu + std::sqrt(cu * cu + ci * ci);
      std::vector<double> br = {0.0};
      for (double r = 0.25 * lobe_width; r < R; r *= 1.6) br.push_back(r);
      br.push_back(R);
      for (std::size_t b = 0; b + 1 < br.size(); ++b)
        for (int i = 0; i < 8; ++i) {
          const double r = 0.5 * (br[b] + br[b + 1]) + 0.5 * (br[b + 1] - br[b]) * kX8[i];
          const double wr = 0.5 * (br[b + 1] - br[b]) * kW8[i];
          const double x = -si + r * ux, y = r * uy;
          const Vec3 ws = normalized(Vec3{x, y, std::sqrt(std::max(0.0, 1.0 - x * x - y * y))});
          sum += 2.0 * wp * wr * r * f(make_scatter_geometry(wi, ws));
        }
    }
  }
  return sum;
}

TEST(WaveOpticsDhr, IntegratorReproducesLambertianAndTheRenormalizedFrozenLobe) {
  // Checks of the integrator itself: rho_d / pi integrates to rho_d (1e-10); K x the frozen
  // lobe (g0, eta from specular) to 1 - exp(-g0) over the disc, by the definition of K (1e-6).
  EXPECT_NEAR(dhr_direction_cosines([](const ScatterGeometry&) { return 0.3 / kPi; }, 0.6, 0.1),
              0.3, 1e-10);
  const double lambda = 10.6;
  for (const MbkSurface& s : {MbkSurface{0.071, 200.0}, MbkSurface{1.0, 10.0}})
    for (double ti : {0.0, 30.0, 60.0, 80.0}) {
      const double t = ti * kDegToRad;
      const double g0 = mbk_specular_roughness_g(s.sigma_s_um, lambda, std::cos(t));
      const double K = mbk_renormalization_K(MbkForm::kSeries, s, lambda, t);
      const double l = s.lc_um / lambda;
      auto frozen = [&](const ScatterGeometry& g) {
        return K * kPi * l * l * mbk_series(g0, mbk_lobe_exponent(s.lc_um, lambda, g.eta_r));
      };
      const double width = mbk_lobe_width_rad(MbkForm::kSeries, s, lambda, t) * 2.0 * std::cos(t);
      EXPECT_NEAR(dhr_direction_cosines(frozen, t, width), -std::expm1(-g0),
                  1e-6 * -std::expm1(-g0))
          << s.sigma_s_um << " " << ti;
    }
}

TEST(WaveOpticsDhr, PolishedSurfaceReflectsFresnelTimesDiffuseShare) {
  // Polished Ni-like surface (sigma_s = 0.071 um, l_c = 200 um, 10.6 um, n~ = 4 + 10i, lobe
  // ~0.7 deg): DHR = F(theta_i) (1 - exp(-g0)) to 1e-3 relative for theta_i <= 60 deg.
  // Measured DHR: 0.00615607 (0 deg; F(1-e^-g0) = 0.00615607), 0.00461568 (30; 0.00461563),
  // 0.00150192 (60; 0.00150159). The rest, F exp(-g0), is the specular beam.
  const MbkSurface s{0.071, 200.0};
  const double lambda = 10.6;
  const cd n(4.0, 10.0);
  for (double ti : {0.0, 30.0, 60.0}) {
    const double t = ti * kDegToRad;
    const double K = mbk_renormalization_K(MbkForm::kSeries, s, lambda, t);
    auto f = [&](const ScatterGeometry& g) { return mbk_brdf(s, lambda, n, K, g); };
    const double width = mbk_lobe_width_rad(MbkForm::kSeries, s, lambda, t) * 2.0 * std::cos(t);
    const double dhr = dhr_direction_cosines(f, t, width);
    const double g0 = mbk_specular_roughness_g(s.sigma_s_um, lambda, std::cos(t));
    const double F = fresnel_unpolarized(std::cos(t), n);
    EXPECT_NEAR(dhr, F * -std::expm1(-g0), 1e-3 * F * -std::expm1(-g0)) << ti;
    EXPECT_LE(dhr + F * std::exp(-g0), 1.0);
  }
}

TEST(WaveOpticsDhr, RoughSurfaceConservesEnergyAtModerateIncidence) {
  // sigma_s = 1 um, l_c = 10 um, 10.6 um (g0 = 1.4 at normal incidence), n~ = 4 + 10i.
  // Diffuse DHR plus the specular beam F exp(-g0) stays <= 1 up to theta_i = 60 deg. Measured:
  // DHR 0.68557 (0 deg, total 0.8997), 0.62526 (30, 0.9289), 0.39889 (60, 0.9966).
  const MbkSurface s{1.0, 10.0};
  const double lambda = 10.6;
  const cd n(4.0, 10.0);
  for (double ti : {0.0, 30.0, 60.0}) {
    const double t = ti * kDegToRad;
    const double K = mbk_renormalization_K(MbkForm::kSeries, s, lambda, t);
    auto f = [&](const ScatterGeometry& g) { return mbk_brdf(s, lambda, n, K, g); };
    const double width = mbk_lobe_width_rad(MbkForm::kSeries, s, lambda, t) * 2.0 * std::cos(t);
    const double dhr = dhr_direction_cosines(f, t, width);
    const double g0 = mbk_specular_roughness_g(s.sigma_s_um, lambda, std::cos(t));
    const double F = fresnel_unpolarized(std::cos(t), n);
    EXPECT_LE(dhr + F * std::exp(-g0), 1.0) << ti;
    EXPECT_GT(dhr, 0.3);
  }
}

TEST(WaveOpticsDhr, FrozenRoughnessRenormalizationDoesNotConserveEnergyAtLargeIncidence) {
  // K is computed with g frozen at g0 (DECISION), but eq 110's g grows towards the normal
  // (cos_i + cos_s > 2 cos_i for theta_s < theta_i), so the true lobe carries more than the
  // frozen one. For sigma_s = 4.29 um, l_c = 40 um, 8 um, n~ = 4 + 10i (g0 = 3.0 at 75 deg) the
  // diffuse DHR exceeds 1: measured 1.1726 at theta_i = 75 deg (1.0731 at 60 deg, 0.9244 at
  // 30 deg). This is why the MBK entries do not promise energy conservation.
  const MbkSurface s{4.29, 40.0};
  const double lambda = 8.0;
  const cd n(4.0, 10.0);
  const double t = 75.0 * kDegToRad;
  const double K = mbk_renormalization_K(MbkForm::kSeries, s, lambda, t);
  auto f = [&](const ScatterGeometry& g) { return mbk_brdf(s, lambda, n, K, g); };
  const double width = mbk_lobe_width_rad(MbkForm::kSeries, s, lambda, t) * 2.0 * std::cos(t);
  const double dhr = dhr_direction_cosines(f, t, width);
  EXPECT_GT(dhr, 1.1);
  EXPECT_LT(dhr, 1.25);
  EXPECT_FALSE(find_model("mbk")->info.energy_conserving);
}

// ---- Registry entries

ModelSpec spec_of(const std::string& model, std::map<std::string, double> params,
                  std::map<std::string, bool> flags = {}) {
  ModelSpec s;
  s.model = model;
  s.params = std::move(params);
  s.flags = std::move(flags);
  return s;
}

TEST(WaveOpticsModels, EntriesEvaluateTheDocumentedFormulas) {
  // Each model's eval equals its formula with K from mbk_renormalization_K (renormalize =
  // true, i.e. "frozen-g") or K = 1; to 1e-14 relative. (The default "energy" K:
  // test_mbk_energy.cpp.)
  const cd n(1.7, 5.0);
  const double lambda = 9.0;
  const std::map<std::string, double> p = {
      {"sigma_s_um", 0.6}, {"lc_um", 15.0}, {"n", 1.7}, {"kappa", 5.0}};
  const auto mbk = make_model(spec_of("mbk", p, {{"renormalize", true}}));
  const auto mbk1 = make_model(spec_of("mbk", p, {{"renormalize", false}}));
  const auto pol = make_model(spec_of("mbk-polished", p, {{"renormalize", true}}));
  const auto vr = make_model(spec_of("mbk-rough", p, {{"renormalize", true}}));
  const auto ctq = make_model(
      spec_of("cook-torrance-q", {{"rho_s", 0.8}, {"m", 0.25}, {"n", 1.7}, {"kappa", 5.0}}));
  const MbkSurface s{0.6, 15.0};
  std::mt19937_64 rng(21);
  std::uniform_real_distribution<double> th(0.0, 89.0), ph(0.0, 360.0);
  for (int k = 0; k < 40; ++k) {
    const double ti = th(rng);
    const ScatterGeometry g = scatter_geometry_deg(ti, 0.0, th(rng), ph(rng));
    const double t = std::atan2(g.sin_theta_i, g.cos_theta_i);
    const double Ks = mbk_renormalization_K(MbkForm::kSeries, s, lambda, t);
    const double Kp = mbk_renormalization_K(MbkForm::kPolished, s, lambda, t);
    const double Kv = mbk_renormalization_K(MbkForm::kVeryRough, s, lambda, t);
    auto near = [](double a, double b) { EXPECT_NEAR(a, b, 1e-14 * std::fabs(b) + 1e-300); };
    near(mbk->eval(g, lambda), mbk_brdf(s, lambda, n, Ks, g));
    near(mbk->eval(g, lambda), mbk_brdf(s, lambda, n, Ks, g));  // memoized K: same value
    near(mbk1->eval(g, lambda), mbk_brdf(s, lambda, n, 1.0, g));
    near(pol->eval(g, lambda), mbk_polished_brdf(s, lambda, n, Kp, g));
    near(vr->eval(g, lambda), mbk_very_rough_brdf(s, n, Kv, g));
    near(ctq->eval(g, lambda), cook_torrance_q_brdf(0.8, 0.25, n, g));
  }
  EXPECT_TRUE(find_model("cook-torrance-q")->info.reciprocal);
  EXPECT_FALSE(find_model("mbk")->info.reciprocal);
  for (const char* name : {"mbk", "mbk-polished", "mbk-rough", "cook-torrance-q"})
    EXPECT_TRUE(find_model(name)->info.uses_index) << name;
}

TEST(WaveOpticsModels, WithoutRenormalizationTheMbkModelIsReciprocal) {
  // g (eq 110), eta_r (eq 99) and Q are symmetric in (w_i, w_s); only K(theta_i) is not.
  const auto m =
      make_model(spec_of("mbk", {{"sigma_s_um", 1.5}, {"lc_um", 20.0}}, {{"renormalize", false}}));
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> th(0.0, 89.0), ph(0.0, 360.0);
  for (int k = 0; k < 100; ++k) {
    const Vec3 wi = direction_from_deg(th(rng), 0.0), ws = direction_from_deg(th(rng), ph(rng));
    const double a = m->eval(make_scatter_geometry(wi, ws), 8.0);
    const double b = m->eval(make_scatter_geometry(ws, wi), 8.0);
    EXPECT_NEAR(a, b, 1e-12 * a + 1e-300);
  }
}

TEST(WaveOpticsModels, DefaultsAreFiniteEverywhereIncludingTheHorizon) {
  // Model contract (model.h): finite and >= 0 for z >= 0, incl. cos theta = 0 exactly and
  // w_s = -w_i; sigma_s = 0 gives 0 (no diffuse scatter).
  std::vector<ScatterGeometry> gs;
  for (double ti : {0.0, 30.0, 75.0, 89.99, 90.0})
    for (double ts : {0.0, 30.0, 75.0, 89.99, 90.0})
      for (double ps : {0.0, 90.0, 179.0, 180.0})
        gs.push_back(scatter_geometry_deg(ti, 0.0, ts, ps));
  for (const char* name : {"mbk", "mbk-polished", "mbk-rough", "cook-torrance-q"}) {
    // The frozen-g K over every geometry; the default energy K (its table) near grazing below.
    const bool mbk = std::string(name).rfind("mbk", 0) == 0;
    const auto m = make_model(spec_of(
        name, {},
        mbk ? std::map<std::string, bool>{{"renormalize", true}} : std::map<std::string, bool>{}));
    const auto e = make_model(spec_of(name, {}));
    for (const auto& g : gs) {
      if (g.cos_theta_i < 0.26) {  // theta_i >= 75 deg: one panel of the energy table
        const double f = e->eval(g, 10.6);
        EXPECT_TRUE(std::isfinite(f)) << name;
        EXPECT_GE(f, 0.0) << name;
      }
    }
    for (const auto& g : gs)
      for (double lambda : {3.39, 10.6}) {
        const double f = m->eval(g, lambda);
        EXPECT_TRUE(std::isfinite(f)) << name;
        EXPECT_GE(f, 0.0) << name;
      }
    const double w = m->lobe_width_rad(10.0, 0.5);
    EXPECT_GT(w, 0.0);
    EXPECT_LE(w, 0.5 * kPi);
  }
  const auto smooth = make_model(spec_of("mbk", {{"sigma_s_um", 0.0}}));
  for (const auto& g : gs) EXPECT_EQ(smooth->eval(g, 10.0), 0.0);
}

TEST(WaveOpticsModels, LobeWidthIsWithinAFactorThreeOfTheMeasuredHalfWidth) {
  // lobe_width_rad vs the theta_h (in-plane, theta_s > theta_i side) where the model falls to
  // exp(-1/2) of its specular value; must agree within a factor 3 (model.h contract).
  struct Case {
    const char* model;
    double sigma, lc, lambda, ti;
  };
  for (const Case c :
       {Case{"mbk", 0.071, 50.0, 10.6, 20.0}, Case{"mbk", 2.5, 25.0, 3.39, 30.0},
        Case{"mbk", 1.0, 20.0, 8.0, 45.0}, Case{"mbk-polished", 0.071, 30.0, 4.4, 10.0},
        Case{"mbk-rough", 25.0, 250.0, 10.0, 40.0}}) {
    // K depends on theta_i only and cannot change a width in theta_s: the cheap recipe.
    const auto m = make_model(
        spec_of(c.model, {{"sigma_s_um", c.sigma}, {"lc_um", c.lc}}, {{"renormalize", false}}));
    const double peak = m->eval(scatter_geometry_deg(c.ti, 0.0, c.ti, 180.0), c.lambda);
    double half = 0.0;
    for (double ts = c.ti; ts < 89.9; ts += 0.01) {
      const ScatterGeometry g = scatter_geometry_deg(c.ti, 0.0, ts, 180.0);
      if (m->eval(g, c.lambda) < std::exp(-0.5) * peak) {
        half = g.theta_h_rad;
        break;
      }
    }
    const double w = m->lobe_width_rad(c.lambda, c.ti * kDegToRad);
    EXPECT_GT(half, 0.0) << c.model;
    EXPECT_LT(w / half, 3.0) << c.model << " " << c.sigma;
    EXPECT_GT(w / half, 1.0 / 3.0) << c.model << " " << c.sigma;
  }
}

}  // namespace
}  // namespace brdf::phys
