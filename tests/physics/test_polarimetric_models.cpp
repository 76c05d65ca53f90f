// pBRDF models (eqs 85-90), Mueller reflectances (eqs 28-29 element by element) and polarized
// self-emission (eq 24). References: the unpolarized models of the catalogue (m00 = f_r,
// eq 85), the parts of microfacet.h, Helmholtz reciprocity of Mueller matrices
// (M(w_s -> w_i) = Q M(w_i -> w_s)^T Q, Q = diag(1, 1, -1, 1)), Kirchhoff's law for polarized
// light, and the smooth-surface polarized emissivity 1 - |r_s|^2, 1 - |r_p|^2.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <random>
#include <string>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/fresnel.h"
#include "lut/physics/microfacet.h"
#include "lut/physics/model.h"
#include "lut/physics/polarimetric.h"
#include "lut/physics/radiometry.h"
#include "lut/physics/reflectance.h"

namespace brdf::phys {
namespace {

using cplx = std::complex<double>;

ModelSpec spec_of(const std::string& model, std::map<std::string, double> params,
                  std::map<std::string, std::string> options = {}) {
  ModelSpec s;
  s.model = model;
  s.params = std::move(params);
  s.options = std::move(options);
  return s;
}

// resolve_spec through the catalogue: every model here, hyde included, must be registered (an
// unknown model is an InputError, so a model dropped from model_catalogue() fails these tests).
ResolvedSpec resolve_any(const ModelSpec& s) { return resolve_spec(s); }

std::unique_ptr<BrdfModel> unpolarized_of(const ModelSpec& s) {
  const ResolvedSpec r = resolve_spec(s);
  const ModelEntry* e = find_model(r.info->name);
  if (e == nullptr) throw InputError("test: model " + s.model + " is not in model_catalogue()");
  return e->build(r);
}

std::vector<ModelSpec> model_specs() {
  return {
      spec_of("priest", {{"rho_s", 0.7}, {"sigma_g", 0.05}, {"n", 1.5}, {"kappa", 0.0}}),
      spec_of("priest", {{"rho_s", 1.0}, {"sigma_g", 0.3}, {"n", 0.25}, {"kappa", 3.0}}),
      spec_of("priest", {{"sigma_g", 1e-3}, {"n", 4.0}, {"kappa", 0.1}}),
      spec_of("cook-torrance",
              {{"rho_s", 0.25}, {"m", 0.1}, {"rho_d", 0.2}, {"n", 2.2}, {"kappa", 0.05}}),
      spec_of("cook-torrance", {{"m", 0.6}, {"n", 0.25}, {"kappa", 3.0}}),
      spec_of("cook-torrance", {{"m", 0.005}, {"rho_d", 0.05}, {"n", 12.0}, {"kappa", 40.0}}),
      spec_of("sandford-robertson", {}),
      spec_of("sandford-robertson", {{"rho_v", 0.2}, {"epsilon0", 0.35}, {"b", 0.7}, {"c", 0.05}}),
      spec_of("sandford-robertson", {{"rho_v", 0.05}, {"epsilon0", 0.2}, {"b", 0.1}, {"c", 0.4}},
              {{"normalization", "as-printed"}}),
      spec_of("hyde", {{"sigma_h_um", 0.3}, {"l_um", 5.0}}),
      spec_of("hyde", {{"rho_s", 0.8},
                       {"sigma_h_um", 2.0},
                       {"l_um", 8.0},
                       {"rho_d", 0.1},
                       {"n", 0.25},
                       {"kappa", 3.0}}),
  };
}

std::vector<ScatterGeometry> test_geometries(int random_count, unsigned seed) {
  std::vector<ScatterGeometry> out;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> th(0.0, kPi / 2), ph(0.0, kTwoPi);
  for (int k = 0; k < random_count; ++k)
    out.push_back(make_scatter_geometry(direction_from_angles(th(rng), ph(rng)),
                                        direction_from_angles(th(rng), ph(rng))));
  for (const auto& c : std::vector<std::array<double, 4>>{{0, 0, 0, 0},
                                                          {0, 0, 35, 120},
                                                          {40, 0, 0, 0},
                                                          {30, 0, 30, 180},
                                                          {30, 20, 30, 20},
                                                          {89.99, 0, 89.99, 180},
                                                          {90, 0, 45, 180},
                                                          {45, 0, 90, 90},
                                                          {60, 0, 62, 175}})
    out.push_back(scatter_geometry_deg(c[0], c[1], c[2], c[3]));
  return out;
}

TEST(PolarimetricModels, Eq85CombinesRealizableTermsIntoARealizableMatrix) {
  // eq 85 with a polarizing volumetric matrix (M_v = F(theta_d), one of the seed's choices)
  // and a Lambertian: f_00 = S F_00 + rho_v V + rho_d/pi (eq 38), and a positive sum of
  // realizable matrices is realizable (Cloude). Tolerance 1e-15 relative.
  const ScatterGeometry g = scatter_geometry_deg(35, 0, 50, 140);
  const MuellerMatrix F = fresnel_mueller(g, {0.25, 3.0});
  const MuellerMatrix Mv = fresnel_mueller_facet(g.cos_theta_d, {1.5, 0.0});
  const MuellerMatrix Mv_unit = (1.0 / Mv(0, 0)) * Mv;
  const MuellerMatrix f = microfacet_pbrdf(2.5, F, 0.4, Mv_unit, 0.2);
  EXPECT_NEAR(f(0, 0), 2.5 * F(0, 0) + 0.4 + 0.2 / kPi, 1e-15 * f(0, 0));
  EXPECT_NEAR(f(1, 0), 2.5 * F(1, 0) + 0.4 * Mv_unit(1, 0), 1e-15 * f(0, 0));
  EXPECT_TRUE(check_realizability(f).realizable);
}

TEST(PolarimetricModels, M00EqualsTheUnpolarizedModelOfTheSameFile) {
  // eq 85: f_r,00 = f_r. Reference: the catalogue's unpolarized model built from the same
  // spec (an independent implementation of eqs 67, 72, 73 and the Hyde form below).
  // Tolerance 1e-12 relative; both exactly 0 together (horizon guards); values below
  // 1e-300 1/sr (subnormal once D underflows, few significant digits) compared absolutely.
  const auto geoms = test_geometries(600, 17);
  for (const ModelSpec& s : model_specs()) {
    const auto pol = make_polarimetric_model(resolve_any(s));
    const auto ref = unpolarized_of(s);
    for (const auto& g : geoms)
      for (double wl : {8.0, 10.6}) {
        const double want = ref->eval(g, wl);
        const double got = pol->eval(g, wl)(0, 0);
        if (want == 0.0) {
          EXPECT_EQ(got, 0.0) << s.model;
        } else {
          EXPECT_NEAR(got, want, 1e-12 * want + 1e-300) << s.model << " ti " << g.cos_theta_i;
        }
      }
  }
}

TEST(PolarimetricModels, UnpolarizedHydeIsPriestTimesCookTorranceG) {
  // eq 87 = eq 86 x G_c (eq 56) for the same sigma_g (eq 88) and index, rho_d = 0: the ratio
  // hyde / priest is G_c of microfacet.h. Tolerance 1e-13 relative.
  const double sigma_h = 0.4, l = 7.0, sigma_g = sigma_h * std::sqrt(2.0) / l;
  const auto hyde = unpolarized_of(
      spec_of("hyde", {{"sigma_h_um", sigma_h}, {"l_um", l}, {"n", 3.0}, {"kappa", 0.5}}));
  const auto priest = make_model(
      spec_of("priest", {{"rho_s", 1.0}, {"sigma_g", sigma_g}, {"n", 3.0}, {"kappa", 0.5}}));
  for (const auto& g : test_geometries(500, 23)) {
    const double p = priest->eval(g, 10.0);
    // Subnormal values (D underflowed) carry too few digits for a ratio.
    if (p < 1e-300 || g.cos_theta_i < 1e-6 || g.cos_theta_s < 1e-6) continue;
    EXPECT_NEAR(hyde->eval(g, 10.0) / p, cook_torrance_G(g), 1e-13);
  }
  EXPECT_NEAR(hyde->lobe_width_rad(10.0, 0.3), sigma_g * std::sqrt(2.0), 1e-15);
}

TEST(PolarimetricModels, EveryMatrixIsPhysicallyRealizable) {
  // Cloude criterion (eigenvalues of the coherency matrix >= -1e-12 max|m_ij|) over random
  // geometries for every model, including 0.25 + 3i and kappa = 0 indices.
  for (const ModelSpec& s : model_specs()) {
    const auto pol = make_polarimetric_model(resolve_any(s));
    for (const auto& g : test_geometries(800, 31)) {
      const MuellerMatrix M = pol->eval(g, 10.0);
      for (double v : M.m) ASSERT_TRUE(std::isfinite(v));
      const Realizability r = check_realizability(M);
      ASSERT_TRUE(r.realizable) << s.model << " min eigenvalue " << r.eigenvalues[0];
    }
  }
}

TEST(PolarimetricModels, ReciprocalModelsObeyMuellerReciprocity) {
  // Helmholtz reciprocity for Mueller matrices (e.g. Hovenier, Astron. Astrophys. 1969):
  // M(w_s -> w_i) = Q M(w_i -> w_s)^T Q, Q = diag(1, 1, -1, 1), in this header's bases.
  // Priest-Germer, Hyde and Cook-Torrance are reciprocal; Sandford-Robertson is not.
  // Tolerance 1e-12 of m00.
  const double q[4] = {1, 1, -1, 1};
  std::mt19937_64 rng(41);
  std::uniform_real_distribution<double> th(0.0, 1.5), ph(0.0, kTwoPi);
  for (const ModelSpec& s : model_specs()) {
    if (s.model == "sandford-robertson") continue;
    const auto pol = make_polarimetric_model(resolve_any(s));
    for (int k = 0; k < 300; ++k) {
      const Vec3 a = direction_from_angles(th(rng), ph(rng)),
                 b = direction_from_angles(th(rng), ph(rng));
      const MuellerMatrix F = pol->eval(make_scatter_geometry(a, b), 10.0);
      const MuellerMatrix R = pol->eval(make_scatter_geometry(b, a), 10.0);
      for (int r = 0; r < 4; ++r)
        for (int c = 0; c < 4; ++c)
          EXPECT_NEAR(R(r, c), q[r] * F(c, r) * q[c], 1e-12 * F(0, 0) + 1e-300) << s.model;
    }
  }
}

TEST(PolarimetricModels, CookTorranceAtExactSpecularIsScaledEq76PlusDepolarizer) {
  // eq 90 at theta_h = 0: S F_h(theta_i) + rho_d/pi M_d with the scalar S = f_r - rho_d/pi.
  // Tolerance 1e-13 of m00.
  const ModelSpec s = spec_of(
      "cook-torrance", {{"rho_s", 0.25}, {"m", 0.2}, {"rho_d", 0.3}, {"n", 0.25}, {"kappa", 3.0}});
  const auto pol = make_polarimetric_model(s);
  const auto ref = make_model(s);
  for (double ti : {5.0, 40.0, 70.0}) {
    const Vec3 wi = direction_from_deg(ti, 20.0);
    const ScatterGeometry g = make_scatter_geometry(wi, mirror_direction(wi));
    const MuellerMatrix M = pol->eval(g, 10.0);
    const MuellerMatrix F = fresnel_mueller_facet(g.cos_theta_d, {0.25, 3.0});
    const double S = (ref->eval(g, 10.0) - 0.3 / kPi) / F(0, 0);
    const MuellerMatrix want = S * F + (0.3 / kPi) * depolarizer();
    for (int e = 0; e < 16; ++e)
      EXPECT_NEAR(M.m[static_cast<std::size_t>(e)], want.m[static_cast<std::size_t>(e)],
                  1e-13 * M(0, 0))
          << e;
  }
}

TEST(PolarimetricModels, ConantIannarilliDilutesTheFresnelStateByTheVolumetricFraction) {
  // eq 89 (catalogue form): M = f_s F/F_00 + f_v M_d, so for unpolarized light
  // s_k/s_0 = (f_s / (f_s + f_v)) F_k0/F_00, with f_v = rho_v V_s (eq 59, microfacet.h),
  // f_s + f_v the catalogue's sandford-robertson and F the Fresnel matrix at the estimated
  // index. Tolerance 1e-12.
  const double rho_v = 0.2, eps0 = 0.35, b = 0.7, c = 0.05;
  const ModelSpec s =
      spec_of("sandford-robertson", {{"rho_v", rho_v}, {"epsilon0", eps0}, {"b", b}, {"c", c}});
  const auto pol = make_polarimetric_model(s);
  const auto ref = make_model(s);
  const double n =
      conant_iannarilli_index(rho_v, eps0, b, SandfordRobertsonNormalization::kEnergyConserving);
  for (const auto& g : test_geometries(400, 5)) {
    const double f = ref->eval(g, 10.0);
    if (f == 0.0) continue;
    const double fv =
        rho_v * sandford_robertson_V(g.cos_theta_i, g.cos_theta_s, b,
                                     SandfordRobertsonNormalization::kEnergyConserving);
    const MuellerMatrix M = pol->eval(g, 10.0);
    const MuellerMatrix F = fresnel_mueller(g, {n, 0.0});
    for (int k = 1; k < 4; ++k)
      EXPECT_NEAR(M(k, 0) / M(0, 0), (f - fv) / f * F(k, 0) / F(0, 0), 1e-12);
  }
}

TEST(PolarimetricModels, ConantIannarilliIndexIsTheLeastSquaresFit) {
  // The documented estimate: the real n minimizing J(n) = int (F(theta; n) - [1 - a
  // F_s(theta)])^2 du, u = sin^2 theta, a = rho_v + epsilon0. Reference: J integrated here
  // independently (4096-node midpoint in ln cos theta down to 1e-7) and minimized by a scan
  // in ln(n - 1) refined by a parabola through the smallest three values; the returned n
  // reaches that minimum to 1e-5 of J (measured 2.3e-7 over b, a grids). The index falls as the
  // transmitted fraction a grows (less reflection), and a = 0 gives the upper bound 1000.
  const auto norm = SandfordRobertsonNormalization::kEnergyConserving;
  auto J = [&](double n, double a, double b) {
    const int N = 4096;
    const double x0 = std::log(1e-7), dx = -x0 / N;
    double acc = 0;
    for (int k = 0; k < N; ++k) {
      const double c = std::exp(x0 + (k + 0.5) * dx);
      const double d =
          fresnel_unpolarized(c, {n, 0.0}) - (1 - a * fresnel_sandford_robertson(c, b, norm));
      acc += 2 * c * c * dx * d * d;
    }
    return acc;
  };
  for (double b : {0.1, 0.5, 0.9}) {
    double previous = 2000.0;
    for (double a : {0.05, 0.2, 0.5}) {
      const double n = conant_iannarilli_index(0.25 * a, 0.75 * a, b, norm);
      ASSERT_GT(n, 1.0);
      const double t0 = std::log(n - 1), dt = 0.02;
      std::vector<double> v;
      for (int k = -10; k <= 10; ++k) v.push_back(J(1 + std::exp(t0 + k * dt), a, b));
      const auto k =
          static_cast<std::size_t>(std::min_element(v.begin() + 1, v.end() - 1) - v.begin());
      const double curvature = v[k - 1] - 2 * v[k] + v[k + 1];
      const double best = v[k] - 0.125 * (v[k + 1] - v[k - 1]) * (v[k + 1] - v[k - 1]) / curvature;
      EXPECT_LE(v[10], (1 + 1e-5) * best) << b << " " << a;
      EXPECT_LT(n, previous) << b << " " << a;
      previous = n;
    }
  }
  // Guard: nothing transmitted (a = 0) is a perfect reflector, the largest index.
  EXPECT_EQ(conant_iannarilli_index(0.0, 0.0, 0.5, norm), 1000.0);
}

TEST(PolarimetricModels, ConstructionErrorsNameTheProblem) {
  try {
    make_polarimetric_model(spec_of("lambertian", {}));
    FAIL() << "lambertian has no polarimetric form";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(),
                 "model 'lambertian' has no polarimetric form (models with one: priest, hyde, "
                 "cook-torrance, sandford-robertson)");
  }
  // The unpolarized model's own validation applies (Sandford-Robertson's rho_v + eps0 <= G_s).
  EXPECT_THROW(
      make_polarimetric_model(spec_of("sandford-robertson", {{"rho_v", 0.6}, {"epsilon0", 0.6}})),
      InputError);
  // eq 88 result outside the slope range.
  try {
    make_polarimetric_model(resolve_any(spec_of("hyde", {{"sigma_h_um", 1e-8}, {"l_um", 1e4}})));
    FAIL() << "sigma_g below 1e-6";
  } catch (const InputError& e) {
    EXPECT_EQ(
        std::string(e.what()).rfind("model 'hyde': sigma_g = sigma_h_um sqrt(2) / l_um = ", 0), 0u)
        << e.what();
  }
  EXPECT_THROW(mueller_hdr(*make_polarimetric_model(spec_of("priest", {})), 0.3, 0.0, 10.0, {}, 5),
               InputError);
}

TEST(PolarimetricModels, HydeFromAModelFileThroughTheCatalogue) {
  ASSERT_NE(find_model("hyde"), nullptr) << "'hyde' is not in model_catalogue()";
  const auto pol = make_polarimetric_model(spec_of("hyde", {{"sigma_h_um", 0.3}, {"l_um", 5.0}}));
  EXPECT_EQ(pol->name(), "hyde");
  EXPECT_EQ(pol->unpolarized().info().name, "hyde");
}

// ---------------------------------------------------------------------------------------
// Mueller reflectances and emission
// ---------------------------------------------------------------------------------------

TEST(PolarimetricEmission, LambertianIsADepolarizerWithKirchhoffEmissivity) {
  // rho_s = 0: f = rho_d/pi M_d, so rho_hdr = rho_d M_d and epsilon = (1 - rho_d, 0, 0, 0).
  // Tolerance 1e-12 (a constant integrand is integrated to rounding).
  const auto pol =
      make_polarimetric_model(spec_of("cook-torrance", {{"rho_s", 0.0}, {"rho_d", 0.3}}));
  const MuellerReflectanceResult r = mueller_hdr(*pol, 0.6, 1.0, 10.0);
  EXPECT_TRUE(r.converged);
  for (int e = 0; e < 16; ++e)
    EXPECT_NEAR(r.value.m[static_cast<std::size_t>(e)], e == 0 ? 0.3 : 0.0, 1e-12) << e;
  const StokesVector eps = polarized_emissivity(r.value);
  EXPECT_NEAR(eps.s0, 0.7, 1e-12);
  EXPECT_NEAR(degree_of_polarization(eps), 0.0, 1e-11);
}

// Smooth-surface polarized emissivity (Kirchhoff for each polarization; e.g. Sandus, Appl.
// Opt. 4, 1965): epsilon_s = 1 - |r_s|^2, epsilon_p = 1 - |r_p|^2; Stokes, in the view
// direction's basis, ((eps_s + eps_p)/2, (eps_s - eps_p)/2, 0, 0): p-polarized emission.
StokesVector smooth_emissivity(double theta_rad, cplx n) {
  const FresnelAmplitudes r = fresnel_amplitudes(std::cos(theta_rad), n);
  const double es = 1 - std::norm(r.r_s), ep = 1 - std::norm(r.r_p);
  return {0.5 * (es + ep), 0.5 * (es - ep), 0.0, 0.0};
}

TEST(PolarimetricEmission, NarrowLobeApproachesTheSmoothSurfaceEmissivity) {
  // Cook-Torrance with rho_s = 1/4 (eq 72's factor 4) and m = 0.002: the HDR tends to the
  // Fresnel matrix of the view angle, so eq 24 gives the smooth-surface emissivity. The
  // deviation scales as m^2 (measured: 4.9e-6 worst at m = 0.002, 1.2e-4 at m = 0.01);
  // tolerance 1.5e-5 absolute on each Stokes component.
  // The emitted s1 has the sign opposite to the reflected s1 (seed, after eq 24).
  ReflectanceOptions opt;
  opt.rel_tol = 1e-8;
  for (const cplx n : {cplx(1.5, 0.0), cplx(0.25, 3.0), cplx(4.0, 0.5)}) {
    const auto pol = make_polarimetric_model(spec_of(
        "cook-torrance", {{"rho_s", 0.25}, {"m", 0.002}, {"n", n.real()}, {"kappa", n.imag()}}));
    for (double ts_deg : {20.0, 50.0, 70.0}) {
      const double ts = ts_deg * kDegToRad;
      const PolarizedEmissivityResult e = polarized_emissivity(*pol, ts, kPi, 10.0, opt);
      EXPECT_TRUE(e.converged);
      const StokesVector want = smooth_emissivity(ts, n);
      EXPECT_NEAR(e.emissivity.s0, want.s0, 1.5e-5) << ts_deg;
      EXPECT_NEAR(e.emissivity.s1, want.s1, 1.5e-5) << ts_deg;
      EXPECT_NEAR(e.emissivity.s2, 0.0, 1.5e-5) << ts_deg;
      EXPECT_NEAR(e.emissivity.s3, 0.0, 1.5e-5) << ts_deg;
      EXPECT_LT(e.emissivity.s1, 0.0);  // emitted: p-polarized
      const MuellerMatrix glint = pol->eval(scatter_geometry_deg(ts_deg, 0.0, ts_deg, 180.0), 10.0);
      EXPECT_GT(glint(1, 0), 0.0);  // reflected unpolarized light: s-polarized
    }
  }
}

TEST(PolarimetricEmission, KirchhoffBalanceAndPolarizedKirchhoffLaw) {
  // Exact relations tested, for an opaque rough surface (Cook-Torrance, m = 0.3, rho_d = 0.1,
  // 0.25 + 3i) viewed from (theta, phi) = (50, 30) deg, with r = rho_hdr (1, 0, 0, 0) the
  // Stokes radiance reflected from unit unpolarized hemispherical illumination:
  //  (1) balance, eq 24: epsilon + r = (1, 0, 0, 0): the emitted polarized radiance equals
  //      the reflected one with every polarized component of opposite sign, so
  //      DoLP_e (1 - r_0) = DoLP_r r_0 and sign(eps_1) = -sign(r_1);
  //  (2) polarized Kirchhoff law through reciprocity (an independent integral, over w_s with
  //      the view direction as the incident one): eps_0 = 1 - rho_dhr,00 and
  //      eps_k = -q_k rho_dhr,0k, q = (1, 1, -1, 1) (absorptance of each polarization).
  // Tolerance 1e-7 (integrals to 1e-9 relative).
  const auto pol = make_polarimetric_model(spec_of(
      "cook-torrance", {{"rho_s", 0.25}, {"m", 0.3}, {"rho_d", 0.1}, {"n", 0.25}, {"kappa", 3.0}}));
  const double th = 50 * kDegToRad, ph = 30 * kDegToRad;
  const MuellerReflectanceResult hdr_r = mueller_hdr(*pol, th, ph, 10.0, {}, 1);
  ASSERT_TRUE(hdr_r.converged);
  const StokesVector eps = polarized_emissivity(hdr_r.value);
  const StokesVector r{hdr_r.value(0, 0), hdr_r.value(1, 0), hdr_r.value(2, 0), hdr_r.value(3, 0)};
  EXPECT_DOUBLE_EQ(eps.s0 + r.s0, 1.0);
  EXPECT_EQ(eps.s1, -r.s1);
  EXPECT_NEAR(degree_of_linear_polarization(eps) * eps.s0, degree_of_linear_polarization(r) * r.s0,
              1e-15);
  EXPECT_GT(std::fabs(r.s1), 1e-3);  // the test is not vacuous: the reflection is polarized
  const double q[4] = {1, 1, -1, 1};
  const double want[4] = {eps.s0, eps.s1, eps.s2, eps.s3};
  const double lobe = pol->lobe_width_rad(10.0, th);
  ReflectanceOptions element;  // |f_0k| <= f_00: an absolute tolerance on the scale of rho_00
  element.abs_tol = 1e-9;
  for (int k = 0; k < 4; ++k) {
    const ReflectanceResult d = dhr(
        [&](const ScatterGeometry& g) { return pol->eval(g, 10.0)(0, k); }, lobe, th, ph, element);
    EXPECT_TRUE(d.converged) << k;
    const double kirchhoff = (k == 0) ? 1.0 - d.value : -q[k] * d.value;
    EXPECT_NEAR(want[k], kirchhoff, 1e-7) << k;
  }
}

TEST(PolarimetricEmission, MuellerDhrOfANarrowLobeIsTheFresnelMatrix) {
  // eq 28 element by element for m = 0.002: rho_dhr -> F_h(theta_i) (eq 76) in the in-plane
  // basis as the lobe narrows; the deviation scales as m^2 (measured: 2.1e-5 worst at
  // m = 0.002, 5.3e-4 at m = 0.01). Tolerance 6e-5 absolute.
  ReflectanceOptions opt;
  opt.rel_tol = 1e-8;
  const cplx n(0.25, 3.0);
  const auto pol = make_polarimetric_model(spec_of(
      "cook-torrance", {{"rho_s", 0.25}, {"m", 0.002}, {"n", n.real()}, {"kappa", n.imag()}}));
  const double ti = 55 * kDegToRad;
  const MuellerReflectanceResult r = mueller_dhr(*pol, ti, 0.0, 10.0, opt);
  EXPECT_TRUE(r.converged);
  const MuellerMatrix F = fresnel_mueller_facet(std::cos(ti), n);
  for (int e = 0; e < 16; ++e)
    EXPECT_NEAR(r.value.m[static_cast<std::size_t>(e)], F.m[static_cast<std::size_t>(e)], 6e-5)
        << e;
  EXPECT_TRUE(check_realizability(r.value).realizable);
}

TEST(PolarimetricEmission, GlintSignatureAtBrewsterIsFullyPolarized) {
  // A dielectric glint at the Brewster angle reflects only s (DoLP_reflected -> 1 for a narrow
  // lobe), while the emission is p-polarized; the signature adds the Stokes radiances:
  // reflected = E cos(theta_i) f (1,0,0,0), emitted = epsilon L_B(lambda, T) (eq 23).
  const double n = 2.4, tb = std::atan(n) * kRadToDeg;
  const auto pol = make_polarimetric_model(
      spec_of("cook-torrance", {{"rho_s", 0.25}, {"m", 0.01}, {"n", n}, {"kappa", 0.0}}));
  const ScatterGeometry g = scatter_geometry_deg(tb, 0.0, tb, 180.0);
  const StokesVector eps = smooth_emissivity(tb * kDegToRad, {n, 0.0});
  const PolarizationSignature sig = polarization_signature(*pol, g, 10.0, 5.0, 300.0, eps);
  EXPECT_NEAR(sig.dolp_reflected, 1.0, 1e-12);
  const MuellerMatrix f = pol->eval(g, 10.0);
  EXPECT_NEAR(sig.reflected_solar.s0, 5.0 * g.cos_theta_i * f(0, 0),
              1e-12 * sig.reflected_solar.s0);
  const double LB = planck_radiance(10.0, 300.0);
  EXPECT_NEAR(sig.emitted.s0, eps.s0 * LB, 1e-12 * LB);
  EXPECT_NEAR(sig.emitted.s1, eps.s1 * LB, 1e-12 * LB);
  EXPECT_NEAR(sig.total.s1, sig.reflected_solar.s1 + sig.emitted.s1, 1e-12 * LB);
  EXPECT_NEAR(sig.dolp_total, std::fabs(sig.total.s1) / sig.total.s0, 1e-12);
  EXPECT_LT(sig.emitted.s1, 0.0);
}

}  // namespace
}  // namespace brdf::phys
