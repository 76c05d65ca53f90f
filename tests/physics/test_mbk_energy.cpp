// The MBK family as coherent + incoherent with K from energy (wave_optics.h, decisions 1-2).
// References: an integral over the direction-cosine disc written here (Gauss-Legendre panels in
// polar coordinates about the specular point, graded towards the lobe centre and towards the
// rim, where Q ~ 1/cos^2 theta_s), independent of the library's half-vector quadrature that
// computes K; closed forms (Fresnel, exp(-g_s)); the first release's K (eq 114, frozen g).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <functional>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/fresnel.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "lut/physics/polarimetric.h"
#include "lut/physics/reflectance.h"
#include "lut/physics/wave_optics.h"

namespace brdf::phys {
namespace {

using cd = std::complex<double>;

constexpr double kX8[8] = {-0.9602898564975363, -0.7966664774136267, -0.5255324099163290,
                           -0.1834346424956498, 0.1834346424956498,  0.5255324099163290,
                           0.7966664774136267,  0.9602898564975363};
constexpr double kW8[8] = {0.1012285362903763, 0.2223810344533745, 0.3137066519285620,
                           0.3626837833783620, 0.3626837833783620, 0.3137066519285620,
                           0.2223810344533745, 0.1012285362903763};

// int over the disc alpha^2 + beta^2 < 1 of f d alpha d beta (= int f cos theta_s dw_s), polar
// coordinates (r, psi) about the specular point (-sin theta_i, 0), psi in [0, pi] doubled
// (f symmetric in beta). Radial panels: geometric from lobe_width / 8 outwards, and geometric
// towards the rim R(psi) down to 1e-13 R.
double disc_integral(const std::function<double(const ScatterGeometry&)>& f, double theta_i_rad,
                     double lobe_width, int psi_panels = 24) {
  const double si = std::sin(theta_i_rad), ci = std::cos(theta_i_rad);
  const Vec3 wi{si, 0.0, ci};
  double sum = 0.0;
  for (int k = 0; k < psi_panels; ++k) {
    const double p0 = kPi * k / psi_panels, p1 = kPi * (k + 1) / psi_panels;
    for (int j = 0; j < 8; ++j) {
      const double psi = 0.5 * (p0 + p1) + 0.5 * (p1 - p0) * kX8[j];
      const double wp = 0.5 * (p1 - p0) * kW8[j];
      const double ux = std::cos(psi), uy = std::sin(psi);
      const double cu = -si * ux;
      const double R = -cu + std::sqrt(cu * cu + ci * ci);
      std::vector<double> br = {0.0};
      for (double r = 0.125 * lobe_width; r < 0.5 * R; r *= 1.5) br.push_back(r);
      for (double d = 0.5 * R; d > 1e-13 * R; d *= 0.5) br.push_back(R - d);
      br.push_back(R);
      for (std::size_t b = 0; b + 1 < br.size(); ++b) {
        if (!(br[b + 1] > br[b])) continue;
        for (int i = 0; i < 8; ++i) {
          const double r = 0.5 * (br[b] + br[b + 1]) + 0.5 * (br[b + 1] - br[b]) * kX8[i];
          const double wr = 0.5 * (br[b + 1] - br[b]) * kW8[i];
          const double x = -si + r * ux, y = r * uy;
          const Vec3 ws{x, y, std::sqrt(std::max(0.0, 1.0 - x * x - y * y))};
          sum += 2.0 * wp * wr * r * f(make_scatter_geometry(wi, normalized(ws)));
        }
      }
    }
  }
  return sum;
}

// A width in eta (direction cosines) of the incoherent lobe, for the radial grading.
double eta_width(MbkForm form, const MbkSurface& s, double lambda, double t) {
  return std::tan(mbk_lobe_width_rad(form, s, lambda, t)) * 2.0 * std::cos(t);
}

// Total DHR of the material with the library's K at theta_i: the coherent share plus the
// incoherent BRDF integrated by disc_integral.
double total_dhr(MbkForm form, const MbkSurface& s, double lambda, cd n, double K, double t) {
  auto f = [&](const ScatterGeometry& g) {
    switch (form) {
      case MbkForm::kPolished: return mbk_polished_brdf(s, lambda, n, K, g);
      case MbkForm::kVeryRough: return mbk_very_rough_brdf(s, n, K, g);
      default: return mbk_brdf(s, lambda, n, K, g);
    }
  };
  return mbk_coherent_reflectance(s.sigma_s_um, lambda, t, n) +
         disc_integral(f, t, eta_width(form, s, lambda, t));
}

ModelSpec spec_of(const std::string& model, std::map<std::string, double> params,
                  std::map<std::string, std::string> options = {},
                  std::map<std::string, bool> flags = {}) {
  ModelSpec s;
  s.model = model;
  s.params = std::move(params);
  s.options = std::move(options);
  s.flags = std::move(flags);
  return s;
}

// A near-perfect conductor: n~ = 1e-4 + 30i has F within 5e-6 of 1 for theta <= 85 deg
// (checked below) and a finite |n~| whose horizon band (cos theta_s < 1/30) the disc integral
// resolves.
const cd kNearPerfect(1e-4, 30.0);

TEST(MbkEnergy, NearPerfectConductorReflectsOneOverTheGrid) {
  // Issue grid: theta_i 0-85 deg, sigma_s / lambda 0.002-2 (g_s 6e-4 ... 630), l_c / sigma_s
  // 3-50. Total DHR (coherent + K x the disc integral of the incoherent BRDF) within 1e-5 of 1.
  // The expensive corner (sigma_s / lambda = 2 with a broad lobe, hundreds of series terms
  // per evaluation) is sampled at one incidence to keep the test cheap.
  for (double t_deg : {0.0, 85.0})
    EXPECT_NEAR(fresnel_unpolarized(std::cos(t_deg * kDegToRad), kNearPerfect), 1.0, 5e-6);
  const double lambda = 10.0;
  struct Case {
    double sigma_over_lambda, lc_over_sigma;
    std::vector<double> theta_deg;
  };
  const std::vector<Case> cases = {
      {0.002, 3.0, {0.0, 60.0, 85.0}}, {0.002, 50.0, {0.0, 45.0, 85.0}},
      {0.05, 10.0, {0.0, 70.0, 85.0}}, {0.1, 20.0, {0.0, 30.0, 60.0, 80.0, 85.0}},
      {0.3, 3.0, {0.0, 60.0, 85.0}},   {0.3, 50.0, {40.0, 85.0}},
      {2.0, 50.0, {0.0, 85.0}},        {2.0, 3.0, {60.0}},
  };
  const cd ref = mbk_lossless_reference_index(kNearPerfect);
  for (const Case& c : cases) {
    const MbkSurface s{c.sigma_over_lambda * lambda,
                       c.sigma_over_lambda * c.lc_over_sigma * lambda};
    for (double t_deg : c.theta_deg) {
      const double t = t_deg * kDegToRad;
      const double K = mbk_energy_K(MbkForm::kSeries, s, lambda, t, ref);
      EXPECT_NEAR(total_dhr(MbkForm::kSeries, s, lambda, kNearPerfect, K, t), 1.0, 1e-5)
          << "sigma_s/lambda " << c.sigma_over_lambda << " l_c/sigma_s " << c.lc_over_sigma
          << " theta_i " << t_deg;
    }
  }
}

TEST(MbkEnergy, PolishedAndVeryRoughFormsReflectOneInTheirRanges) {
  // mbk-polished where g < 0.025 (sigma_s / lambda <= 0.01), mbk-rough where g > 800
  // (sigma_s / lambda >= 3 up to 60 deg); the lossless reference is the material's own.
  const double lambda = 10.0;
  const cd ref = mbk_lossless_reference_index(kNearPerfect);
  for (const MbkSurface& s : {MbkSurface{0.02, 1.0}, MbkSurface{0.1, 5.0}, MbkSurface{0.1, 100.0}})
    for (double t_deg : {0.0, 50.0, 85.0}) {
      const double t = t_deg * kDegToRad;
      const double K = mbk_energy_K(MbkForm::kPolished, s, lambda, t, ref);
      EXPECT_NEAR(total_dhr(MbkForm::kPolished, s, lambda, kNearPerfect, K, t), 1.0, 1e-5)
          << "polished " << s.sigma_s_um << " " << s.lc_um << " " << t_deg;
    }
  for (const MbkSurface& s : {MbkSurface{30.0, 90.0}, MbkSurface{30.0, 1500.0}})
    for (double t_deg : {0.0, 50.0, 85.0}) {
      const double t = t_deg * kDegToRad;
      const double K = mbk_energy_K(MbkForm::kVeryRough, s, lambda, t, ref);
      EXPECT_NEAR(total_dhr(MbkForm::kVeryRough, s, lambda, kNearPerfect, K, t), 1.0, 1e-5)
          << "rough " << s.sigma_s_um << " " << s.lc_um << " " << t_deg;
    }
}

TEST(MbkEnergy, RealMetalReflectsLessThanOneAndAboutItsFresnelReflectance) {
  // Nickel-like n~ = 5 + 30i at 10 um (F(0) = 0.978), the surface (sigma_s 1 um, l_c
  // 20 um) and a rougher one: total DHR < 1 and within 3% of F(theta_i) up to 80 deg.
  const double lambda = 10.0;
  const cd n(5.0, 30.0);
  const cd ref = mbk_lossless_reference_index(n);
  for (const MbkSurface& s : {MbkSurface{1.0, 20.0}, MbkSurface{3.0, 30.0}})
    for (double t_deg : {0.0, 40.0, 60.0, 80.0}) {
      const double t = t_deg * kDegToRad;
      const double K = mbk_energy_K(MbkForm::kSeries, s, lambda, t, ref);
      const double total = total_dhr(MbkForm::kSeries, s, lambda, n, K, t);
      const double F = fresnel_unpolarized(std::cos(t), n);
      EXPECT_LT(total, 1.0) << s.sigma_s_um << " " << t_deg;
      EXPECT_NEAR(total, F, 0.03 * F) << s.sigma_s_um << " " << t_deg;
    }
}

TEST(MbkEnergy, KAgreesWithTheFrozenRecipeWhereGIsSmallAndDiffersWhereGVaries) {
  // g < 0.01 over a narrow lobe (sigma_s 0.01 um, l_c 200 um, 10 um): g and Q_ref/2 barely vary
  // across the lobe, so both recipes give K ~ 1 / (inside share): within 1e-3 up to 60 deg.
  // (Near grazing they part even so: at 80 deg the lobe reaches the horizon, where Q_ref/2 ~
  // 1/cos^2 theta_s >> 1 makes up for the evanescent share; measured K 1.028 vs 1.098.) Where g of eq
  // 110 varies across a broad lobe (sigma_s 4.29 um, l_c 40 um, 8 um, 75 deg; the frozen recipe
  // gives a diffuse DHR of 1.17 there) the energy K is at least 15% below the frozen one.
  const cd n(4.0, 10.0);
  const cd ref = mbk_lossless_reference_index(n);
  const MbkSurface smooth{0.01, 200.0};
  for (double t_deg : {0.0, 30.0, 60.0}) {
    const double t = t_deg * kDegToRad;
    ASSERT_LT(mbk_specular_roughness_g(smooth.sigma_s_um, 10.0, 1.0), 0.01);
    EXPECT_NEAR(mbk_energy_K(MbkForm::kSeries, smooth, 10.0, t, ref),
                mbk_renormalization_K(MbkForm::kSeries, smooth, 10.0, t), 1e-3)
        << t_deg;
  }
  const MbkSurface rough{4.29, 40.0};
  const double t = 75.0 * kDegToRad;
  EXPECT_LT(mbk_energy_K(MbkForm::kSeries, rough, 8.0, t, ref),
            0.85 * mbk_renormalization_K(MbkForm::kSeries, rough, 8.0, t));
}

TEST(MbkEnergy, CoherentPartIsTheFresnelMirrorWhenSmoothAndVanishesWhenRough) {
  const cd n(5.0, 30.0);
  for (double t_deg : {0.0, 30.0, 60.0, 85.0, 90.0}) {
    const double t = t_deg * kDegToRad, c = t_deg == 90.0 ? 0.0 : std::cos(t);
    const double F = fresnel_unpolarized(c, n);
    // sigma_s = 0: exactly the mirror; sigma_s -> 0: F (1 - g_s + g_s^2 / 2), g_s = 1.6e-6.
    EXPECT_EQ(mbk_coherent_reflectance(0.0, 10.0, t, n), F);
    const double gs = mbk_specular_roughness_g(1e-3, 10.0, c);
    EXPECT_NEAR(mbk_coherent_reflectance(1e-3, 10.0, t, n), F * (1.0 - gs + 0.5 * gs * gs), 1e-15);
    // g_s = (4 pi 5 cos / 10)^2 = 39.5 cos^2: exp(-39.5) = 7e-18 at normal incidence.
    if (t_deg <= 30.0) { EXPECT_LT(mbk_coherent_reflectance(5.0, 10.0, t, n), 1e-12); }
  }
  // Grazing incidence: g_s = 0, the surface is a mirror (F(90) = 1) and K = 0.
  EXPECT_EQ(mbk_coherent_reflectance(5.0, 10.0, 0.5 * kPi, n), 1.0);
  EXPECT_EQ(mbk_energy_K(MbkForm::kSeries, {1.0, 20.0}, 10.0, 0.5 * kPi, n), 0.0);
}

TEST(MbkEnergy, SmoothLimitOfKIsTakenAnalytically) {
  // sigma_s = 0: ASF / (1 - exp(-g_s)) is replaced by its limit; K is the limit of K(sigma_s)
  // as sigma_s -> 0 (here against sigma_s = 1e-6 um, g_s = 1.6e-13: the O(g) terms are below
  // 1e-12) and finite.
  const cd ref(0.0, 20.0);
  for (double t_deg : {0.0, 45.0, 80.0}) {
    const double t = t_deg * kDegToRad;
    const double K0 = mbk_energy_K(MbkForm::kSeries, {0.0, 20.0}, 10.0, t, ref);
    const double K1 = mbk_energy_K(MbkForm::kSeries, {1e-6, 20.0}, 10.0, t, ref);
    EXPECT_TRUE(std::isfinite(K0) && K0 > 0.0) << t_deg;
    EXPECT_NEAR(K0, K1, 1e-7 * K1) << t_deg;
  }
}

TEST(MbkEnergy, TableInterpolatesTheDirectKToTwoPpm) {
  // The on-demand table against the direct K at theta_i inside two base panels, including the
  // steep fall towards grazing incidence (75-90 deg).
  const MbkSurface s{1.0, 20.0};
  const cd ref(0.0, 30.4);
  const MbkEnergyKTable table(MbkForm::kSeries, s, 10.0, ref);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(75.0, 90.0);
  for (int k = 0; k < 12; ++k) {
    const double t = u(rng) * kDegToRad;
    EXPECT_NEAR(table(t), mbk_energy_K(MbkForm::kSeries, s, 10.0, t, ref), 2e-6) << t;
  }
  EXPECT_EQ(table(0.5 * kPi), 0.0);
  EXPECT_GT(table.nodes_computed(), 8);
}

TEST(MbkEnergy, ModelsReadTheRenormalizationOptionAndTheOldBooleans) {
  const std::map<std::string, double> p = {
      {"sigma_s_um", 0.6}, {"lc_um", 15.0}, {"n", 1.7}, {"kappa", 5.0}};
  const cd n(1.7, 5.0);
  const MbkSurface s{0.6, 15.0};
  const double lambda = 9.0;
  const ScatterGeometry g = scatter_geometry_deg(35.0, 0.0, 30.0, 170.0);
  const double t = std::atan2(g.sin_theta_i, g.cos_theta_i);
  const double frozen =
      mbk_brdf(s, lambda, n, mbk_renormalization_K(MbkForm::kSeries, s, lambda, t), g);
  const double none = mbk_brdf(s, lambda, n, 1.0, g);
  // "frozen-g" and "none" are the first release's recipes bit for bit; true/false stand for them.
  EXPECT_EQ(make_model(spec_of("mbk", p, {{"renormalize", "frozen-g"}}))->eval(g, lambda), frozen);
  EXPECT_EQ(make_model(spec_of("mbk", p, {}, {{"renormalize", true}}))->eval(g, lambda), frozen);
  EXPECT_EQ(make_model(spec_of("mbk", p, {{"renormalize", "none"}}))->eval(g, lambda), none);
  EXPECT_EQ(make_model(spec_of("mbk", p, {}, {{"renormalize", false}}))->eval(g, lambda), none);
  // The default is "energy": K from the table of the material's lossless reference.
  const double Ke = mbk_energy_K(MbkForm::kSeries, s, lambda, t, mbk_lossless_reference_index(n));
  EXPECT_NEAR(make_model(spec_of("mbk", p))->eval(g, lambda), mbk_brdf(s, lambda, n, Ke, g),
              2e-6 * mbk_brdf(s, lambda, n, Ke, g));
  EXPECT_THROW(make_model(spec_of("mbk", p, {{"renormalize", "yes"}})), InputError);
  EXPECT_THROW(make_model(spec_of("mbk", p, {{"renormalize", "none"}}, {{"renormalize", true}})),
               InputError);
}

TEST(MbkEnergy, ModelReflectancesCarryTheCoherentPart) {
  // dhr()/hdr() of a model: value = coherent + incoherent, coherent = exp(-g_s) F in closed
  // form, incoherent = the integral of eval(); models without a delta have coherent = 0.
  const auto m =
      make_model(spec_of("mbk", {{"sigma_s_um", 1.0}, {"lc_um", 20.0}, {"n", 5.0}, {"kappa", 30.0}},
                         {{"renormalize", "none"}}));
  const double t = 40.0 * kDegToRad;
  const ReflectanceResult r = dhr(*m, t, 0.0, 10.0);
  EXPECT_DOUBLE_EQ(r.coherent, mbk_coherent_reflectance(1.0, 10.0, t, cd(5.0, 30.0)));
  EXPECT_DOUBLE_EQ(r.value, r.coherent + r.incoherent);
  const ReflectanceResult plain = dhr([&](const ScatterGeometry& g) { return m->eval(g, 10.0); },
                                      m->lobe_width_rad(10.0, t), t, 0.0);
  EXPECT_EQ(r.incoherent, plain.value);
  const ReflectanceResult h = hdr(*m, t, 0.0, 10.0);
  EXPECT_DOUBLE_EQ(h.coherent, r.coherent);
  const auto lam = make_model(spec_of("lambertian", {}));
  EXPECT_EQ(dhr(*lam, t, 0.0, 10.0).coherent, 0.0);
}

TEST(MbkEnergy, PolarimetricCoherentPartIsExpMinusGTimesTheFresnelMuellerMatrix) {
  // m00 = exp(-g_s) F (the scalar coherent share); at normal incidence the mirror's Mueller
  // matrix is R0 diag(1, 1, -1, -1) (polarimetric.h conventions), scaled by exp(-g_s).
  const cd n(5.0, 30.0);
  for (double t_deg : {0.0, 30.0, 70.0, 89.0}) {
    const double t = t_deg * kDegToRad;
    const MuellerMatrix m = mbk_coherent_mueller(1.0, 10.0, t, n);
    EXPECT_NEAR(m.m[0], mbk_coherent_reflectance(1.0, 10.0, t, n), 1e-15) << t_deg;
  }
  const MuellerMatrix m0 = mbk_coherent_mueller(1.0, 10.0, 0.0, n);
  const double w =
      std::exp(-mbk_specular_roughness_g(1.0, 10.0, 1.0)) * fresnel_unpolarized(1.0, n);
  const double diag[4] = {w, w, -w, -w};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) EXPECT_NEAR(m0.m[4 * r + c], r == c ? diag[r] : 0.0, 1e-15);
}

}  // namespace
}  // namespace brdf::phys
