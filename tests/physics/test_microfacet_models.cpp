// The microfacet model family (eq 38 compositions, Table 3.1 presets, eqs 75 and 138):
// registry tables and factory errors, reciprocity, closed forms at exact specular derived by
// hand from the parts, the Sandford-Robertson energy identity, and the hard cases of
// DESIGN.md section 4.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <complex>
#include <functional>
#include <map>
#include <memory>
#include <random>
#include <string>
#include <utility>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/fresnel.h"
#include "lut/physics/geometry.h"
#include "lut/physics/microfacet.h"
#include "lut/physics/model.h"
#include "lut/physics/refractive_index.h"

namespace brdf::phys {
namespace {

using Params = std::map<std::string, double>;
using Options = std::map<std::string, std::string>;

std::unique_ptr<BrdfModel> make(const std::string& name, const Params& p = {},
                                const Options& o = {}) {
  ModelSpec s;
  s.model = name;
  s.params = p;
  s.options = o;
  return make_model(s);
}

std::string error_of(const std::string& name, const Params& p, const Options& o = {}) {
  try {
    make(name, p, o);
  } catch (const InputError& e) { return e.what(); }
  return "(no error)";
}

const std::vector<std::string> kFamily = {"lambertian",
                                          "phong",
                                          "blinn-phong",
                                          "ashikhmin-shirley",
                                          "priest",
                                          "ward-duer",
                                          "torrance-sparrow",
                                          "cook-torrance",
                                          "cook-torrance-hyper-cauchy",
                                          "wellems",
                                          "beard-maxwell",
                                          "sandford-robertson",
                                          "cook-torrance-volumetric",
                                          "microfacet"};

constexpr double kLambda = 10.0;  // um; constant indices make every model wavelength-free

// ---------------------------------------------------------------------------------------
// Quadrature (adaptive Gauss-Kronrod 7/15), written for these tests.
// ---------------------------------------------------------------------------------------
constexpr double kXgk[8] = {
    0.991455371120812639206854697526329, 0.949107912342758524526189684047851,
    0.864864423359769072789712788640926, 0.741531185599394439863864773280788,
    0.586087235467691130294144845693013, 0.405845151377397166906606412076961,
    0.207784955007898467600689403773245, 0.0};
constexpr double kWgk[8] = {
    0.022935322010529224963732008058970, 0.063092092629978553290700663189204,
    0.104790010322250183839876322541518, 0.140653259715525918745189590510238,
    0.169004726639267902826583426598550, 0.190350578064785409913256402421014,
    0.204432940075298892414161999234649, 0.209482141084727828012999174891714};
constexpr double kWg[4] = {0.129484966168869693270611432679082, 0.279705391489276667901467771423780,
                           0.381830050505118944950369775488975,
                           0.417959183673469387755102040816327};
using Fn = std::function<double(double)>;

double adaptive_gk(const Fn& f, double a, double b, double abs_tol, int depth = 0) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  const double fc = f(c);
  double rk = fc * kWgk[7], rg = fc * kWg[3];
  for (int j = 0; j < 7; ++j) {
    const double x = h * kXgk[j];
    const double s = f(c - x) + f(c + x);
    rk += kWgk[j] * s;
    if (j % 2 == 1) rg += kWg[j / 2] * s;
  }
  const double result = rk * h, err = std::fabs((rk - rg) * h);
  if (err <= std::max(abs_tol, 1e-15 * std::fabs(result)) || depth >= 30) return result;
  return adaptive_gk(f, a, c, 0.5 * abs_tol, depth + 1) +
         adaptive_gk(f, c, b, 0.5 * abs_tol, depth + 1);
}

double integrate_lobe(const Fn& f, double a, double b, double width, double abs_tol) {
  std::vector<double> pts = {a};
  for (double d = width / 8; a + d < b; d *= 2.0) pts.push_back(a + d);
  pts.push_back(b);
  double sum = 0.0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i)
    sum += adaptive_gk(f, pts[i], pts[i + 1], abs_tol / static_cast<double>(pts.size()));
  return sum;
}

// DHR (eq 28) of an isotropic model, integrated over the half vector: dw_s = 4 cos(theta_d)
// dw_h, with w_s = 2 (w_i . h) h - w_i above the horizon for theta_h < pi/4 + delta/2,
// delta = atan2(sin_i cos phi_h, cos_i). Nodes are refined around the lobe of width `width`.
double dhr(const BrdfModel& f, double theta_i, double width) {
  const Vec3 wi = direction_from_angles(theta_i, 0.0);
  const double si = std::sin(theta_i), ci = std::cos(theta_i);
  const Fn outer = [&](double phi) {
    const double tmax = 0.25 * kPi + 0.5 * std::atan2(si * std::cos(phi), ci);
    const Fn inner = [&](double t) {
      const Vec3 h = direction_from_angles(t, phi);
      const double cd = dot(wi, h);
      Vec3 ws = 2.0 * cd * h - wi;
      if (ws.z < 0.0) ws.z = 0.0;  // rounding at the horizon
      ws = normalized(ws);
      const ScatterGeometry g = make_scatter_geometry(wi, ws);
      return f.eval(g, kLambda) * ws.z * 4.0 * cd * std::sin(t);
    };
    return integrate_lobe(inner, 0.0, tmax, width, 1e-12);
  };
  return 2.0 * adaptive_gk(outer, 0.0, kPi, 1e-10);  // symmetric in phi_h -> -phi_h
}

Vec3 random_upper(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0), ph(0.0, kTwoPi);
  return direction_from_angles(std::acos(u(rng)), ph(rng));
}

double rel_diff(double a, double b) {
  const double m = std::max(std::fabs(a), std::fabs(b));
  return m == 0.0 ? 0.0 : std::fabs(a - b) / m;
}

// ---------------------------------------------------------------------------------------
// Registry and factory
// ---------------------------------------------------------------------------------------

bool default_in_range(const ParamInfo& p) {
  const double v = p.default_value;
  const bool lo = p.min_exclusive ? v > p.min_value : v >= p.min_value;
  const bool hi = p.max_exclusive ? v < p.max_value : v <= p.max_value;
  return lo && hi;
}

TEST(MicrofacetModels, CatalogueHasEveryPresetWithCompleteTables) {
  for (const auto& name : kFamily) {
    const ModelEntry* e = find_model(name);
    ASSERT_NE(e, nullptr) << name;
    const ModelInfo& info = e->info;
    EXPECT_FALSE(info.equation.empty()) << name;
    EXPECT_FALSE(info.summary.empty()) << name;
    bool has_n = false, has_kappa = false;
    for (const auto& p : info.params) {
      EXPECT_FALSE(p.units.empty()) << name << "." << p.name;
      EXPECT_FALSE(p.description.empty()) << name << "." << p.name;
      EXPECT_TRUE(default_in_range(p)) << name << "." << p.name;
      has_n = has_n || p.name == "n";
      has_kappa = has_kappa || p.name == "kappa";
    }
    EXPECT_EQ(has_n, info.uses_index) << name;
    EXPECT_EQ(has_kappa, info.uses_index) << name;
    for (const auto& o : info.options)
      EXPECT_NE(std::find(o.choices.begin(), o.choices.end(), o.default_value), o.choices.end());
    if (name != "lambertian") { EXPECT_FALSE(info.notes.empty()) << name; }
    // Defaults build and evaluate to finite, non-negative values.
    const auto m = make(name);
    for (const auto& g :
         {scatter_geometry_deg(30, 0, 30, 180), scatter_geometry_deg(10, 0, 70, 45)}) {
      const double v = m->eval(g, kLambda);
      EXPECT_TRUE(std::isfinite(v) && v >= 0.0) << name;
    }
  }
  EXPECT_FALSE(find_model("torrance-sparrow")->info.reciprocal);
  EXPECT_FALSE(find_model("sandford-robertson")->info.reciprocal);
  EXPECT_TRUE(find_model("sandford-robertson")->info.energy_conserving);
}

// Message formats of model.h, produced from this family's tables.
TEST(MicrofacetModels, FactoryRejectsUnknownAndOutOfRangeInput) {
  EXPECT_EQ(error_of("cook-torrance", {{"foo", 1.0}}),
            "model 'cook-torrance': unknown parameter 'foo' (allowed: rho_s, m, rho_d, n, kappa)");
  EXPECT_EQ(error_of("cook-torrance", {{"m", -0.1}}),
            "model 'cook-torrance': parameter 'm' = -0.1 is outside its range [1e-06, 10] "
            "(rms facet slope (Beckmann width), 1)");
  EXPECT_EQ(error_of("cook-torrance-hyper-cauchy", {{"q", 1.0}}),
            "model 'cook-torrance-hyper-cauchy': parameter 'q' = 1 is outside its range "
            "(1, 1000] (Hyper-Cauchy shape (q = 1.5 is Cauchy), 1)");
  EXPECT_EQ(error_of("sandford-robertson", {{"c", 1.0}}),
            "model 'sandford-robertson': parameter 'c' = 1 is outside its range [1e-06, 1) "
            "(Trowbridge-Reitz ellipticity (lobe width), 1)");
  EXPECT_EQ(error_of("priest", {{"rho_d", 0.1}}),
            "model 'priest': unknown parameter 'rho_d' (allowed: rho_s, sigma_g, n, kappa)");
  EXPECT_EQ(error_of("ward-duer", {{"n", 1.5}}),
            "model 'ward-duer': unknown parameter 'n' (allowed: rho_s, m, rho_d)");
  EXPECT_EQ(error_of("beard-maxwell", {{"rho_d", 0.5}}),
            "model 'beard-maxwell': parameter 'rho_d' = 0.5 is outside its range "
            "[0, 0.3183098862] (diffuse term, added as is (eq 74), 1/sr)");
  EXPECT_EQ(error_of("torrance-sparrow", {}, {{"form", "bogus"}}),
            "model 'torrance-sparrow': form = \"bogus\" is not one of: alternate, original");
  EXPECT_EQ(error_of("cook-torrance", {}, {{"form", "original"}}),
            "model 'cook-torrance': unknown option 'form' (allowed: none)");
  EXPECT_EQ(error_of("microfacet", {}, {{"distribution", "ggx"}}),
            "model 'microfacet': distribution = \"ggx\" is not one of: beckmann, gaussian, "
            "cosine-lobe, hyper-cauchy, trowbridge-reitz, modified-cauchy, "
            "beckmann-anisotropic, cosine-lobe-anisotropic");
  EXPECT_EQ(error_of("phong", {{"k", std::nan("")}}), "model 'phong': parameter 'k' is NaN");
  // Sandford-Robertson's joint constraint rho_v + epsilon0 <= G_s (G_s(0.5) = 0.7171).
  const std::string sr = error_of("sandford-robertson", {{"rho_v", 0.4}, {"epsilon0", 0.4}});
  EXPECT_EQ(sr.rfind("model 'sandford-robertson': parameters rho_v + epsilon0 = 0.8", 0), 0u) << sr;
  EXPECT_NO_THROW(make("sandford-robertson", {{"rho_v", 0.3}, {"epsilon0", 0.4}}));
}

// ---------------------------------------------------------------------------------------
// Reciprocity (eq 27)
// ---------------------------------------------------------------------------------------

struct Config {
  std::string name;
  Params params;
  Options options;
};

std::vector<Config> reciprocity_configs() {
  std::vector<Config> c;
  for (const auto& n : kFamily) c.push_back({n, {}, {}});  // defaults
  c.push_back({"phong", {{"rho_d", 0.2}, {"k", 7.5}}, {}});
  c.push_back({"blinn-phong", {{"rho_d", 0.2}, {"k", 7.5}}, {}});
  c.push_back({"ashikhmin-shirley", {{"rho_d", 0.1}, {"k", 20}, {"n", 0.25}, {"kappa", 3}}, {}});
  c.push_back({"priest", {{"sigma_g", 0.3}}, {}});
  c.push_back({"ward-duer", {{"m", 0.4}, {"rho_d", 0.1}}, {}});
  c.push_back({"cook-torrance", {{"m", 0.4}, {"rho_d", 0.1}, {"n", 0.25}, {"kappa", 3}}, {}});
  c.push_back({"cook-torrance-hyper-cauchy", {{"s", 0.3}, {"q", 1.5}}, {}});
  c.push_back({"wellems", {{"s", 0.3}, {"q", 1.2}}, {}});
  c.push_back({"beard-maxwell", {{"rho_v", 0.1}, {"rho_d", 0.05}, {"omega", 0.05}}, {}});
  c.push_back({"cook-torrance-volumetric", {{"rho_v", 0.1}, {"m", 0.4}}, {}});
  for (const char* d : {"beckmann", "gaussian", "cosine-lobe", "hyper-cauchy", "trowbridge-reitz",
                        "modified-cauchy", "beckmann-anisotropic", "cosine-lobe-anisotropic"})
    c.push_back({"microfacet",
                 {{"rho_v", 0.1}, {"m_x", 0.05}, {"m_y", 0.4}, {"k_x", 5}},
                 {{"distribution", d}}});
  for (const char* f : {"schlick", "sandford-robertson", "none"})
    c.push_back({"microfacet", {}, {{"fresnel", f}}});
  for (const char* g : {"torrance-sparrow", "beard-maxwell", "none"}) {
    c.push_back({"microfacet", {}, {{"geometry", g}}});
    c.push_back({"microfacet", {}, {{"geometry", g}, {"sigma", "none"}}});
  }
  c.push_back({"microfacet", {{"rho_v", 0.2}}, {{"volumetric", "sandford-robertson"}}});
  for (const char* p : {"4", "ward-duer", "ashikhmin-shirley"})
    c.push_back({"microfacet", {}, {{"prefactor", p}}});
  return c;
}

// Every configuration of a model that promises reciprocity, over random direction pairs
// (fixed seed), to 1e-12 relative.
TEST(MicrofacetModels, ReciprocityForEveryModelThatPromisesIt) {
  std::mt19937_64 rng(2024);
  std::vector<std::pair<Vec3, Vec3>> pairs;
  for (int i = 0; i < 1500; ++i) pairs.push_back({random_upper(rng), random_upper(rng)});
  int checked_models = 0;
  for (const auto& cfg : reciprocity_configs()) {
    const auto m = make(cfg.name, cfg.params, cfg.options);
    if (!m->info().reciprocal) continue;
    ++checked_models;
    int nonzero = 0;
    for (const auto& [a, b] : pairs) {
      const double f1 = m->eval(make_scatter_geometry(a, b), kLambda);
      const double f2 = m->eval(make_scatter_geometry(b, a), kLambda);
      EXPECT_LE(rel_diff(f1, f2), 1e-12) << cfg.name << " " << f1 << " " << f2;
      nonzero += f1 > 0.0;
    }
    EXPECT_GT(nonzero, 300) << cfg.name;  // the lobes are exercised, not only zeros
  }
  EXPECT_GE(checked_models, 40);
}

// Torrance-Sparrow does not promise reciprocity. Where it breaks: the original ratio form
// (eqs 69-70) is normalized by rho_s F(theta_i) + cos^2 theta_i, a function of theta_i alone,
// so f(w_i, w_s) != f(w_s, w_i) whenever theta_i != theta_s, and equality holds (1e-12) when
// theta_i = theta_s at any azimuth. The alternate form (eq 71) with the corrected G_T is
// reciprocal (1e-12).
TEST(MicrofacetModels, TorranceSparrowOriginalFormBreaksReciprocityWhereThetaIDiffersFromThetaS) {
  const auto orig = make("torrance-sparrow", {{"c", 5.0}}, {{"form", "original"}});
  const auto alt = make("torrance-sparrow", {{"c", 5.0}, {"rho_d", 0.1}});
  // ratio-free measure of the asymmetry of model m for w_i = (ti, 0), w_s = (ts, ps) in deg
  auto asym = [&](const BrdfModel& m, double ti, double ts, double ps) {
    const Vec3 a = direction_from_deg(ti, 0.0), b = direction_from_deg(ts, ps);
    return rel_diff(m.eval(make_scatter_geometry(a, b), kLambda),
                    m.eval(make_scatter_geometry(b, a), kLambda));
  };
  for (double t : {10.0, 40.0, 75.0})
    for (double ps : {180.0, 150.0, 90.0, 0.0}) EXPECT_LE(asym(*orig, t, t, ps), 1e-12);
  int broken = 0, total = 0;
  for (double ti : {10.0, 30.0, 60.0})
    for (double ts : {20.0, 50.0, 80.0})
      for (double ps : {180.0, 135.0}) {
        ++total;
        broken += asym(*orig, ti, ts, ps) > 1e-3;
        EXPECT_LE(asym(*alt, ti, ts, ps), 1e-12);
      }
  EXPECT_EQ(broken, total);
  // In-plane 20 -> 50 deg the two orders differ by 8.2% (c = 5, n = 1.5); required > 5%.
  EXPECT_GT(asym(*orig, 20, 50, 180), 0.05);
}

TEST(MicrofacetModels, SandfordRobertsonIsNotReciprocal) {
  const auto sr = make("sandford-robertson");
  const double a = sr->eval(scatter_geometry_deg(10, 0, 60, 180), kLambda);
  const double b = sr->eval(scatter_geometry_deg(60, 0, 10, 180), kLambda);
  EXPECT_GT(rel_diff(a, b), 1e-3);
}

// ---------------------------------------------------------------------------------------
// Closed forms at exact specular (theta_h = 0, theta_d = theta_s = theta_i, G = 1)
// ---------------------------------------------------------------------------------------

// F at normal incidence by hand: ((n-1)^2 + k^2) / ((n+1)^2 + k^2); 0.25 + 3i gives
// 9.5625 / 10.5625.
TEST(MicrofacetModels, FresnelAtNormalIncidenceOfTheTestMetal) {
  EXPECT_NEAR(fresnel_unpolarized(1.0, {0.25, 3.0}), 9.5625 / 10.5625, 1e-15);
  EXPECT_NEAR(fresnel_unpolarized(1.0, {1.5, 0.0}), 0.04, 1e-16);
}

// Hand-derived values, with D(0) = 1/(pi m^2), 1/(2 pi sigma_g^2), (k+2)/(2 pi),
// (q-1)/(2 pi s^2), B/s^2, 1/c^4 and sigma = 1/(4 cos^2 theta_i). 1e-13 relative.
TEST(MicrofacetModels, PresetsAtExactSpecularEqualTheirClosedForms) {
  const std::vector<std::complex<double>> indices = {{0.25, 3.0}, {1.5, 0.0}};
  for (const auto n : indices) {
    const Params idx = {{"n", n.real()}, {"kappa", n.imag()}};
    auto with = [&](Params p) {
      p.insert(idx.begin(), idx.end());
      return p;
    };
    for (double ti : {0.0, 30.0, 60.0, 80.0}) {
      const auto g = scatter_geometry_deg(ti, 0, ti, 180);
      const double ci = std::cos(ti * kDegToRad), c2 = ci * ci;
      const double F = fresnel_unpolarized(ci, n);
      auto check = [&](const std::string& name, const Params& p, const Options& o,
                       double expected) {
        const double v = make(name, p, o)->eval(g, kLambda);
        EXPECT_NEAR(v / expected, 1.0, 1e-13) << name << " theta_i = " << ti << " n = " << n;
      };
      const double rs = 0.3, rd = 0.2, rv = 0.15, m = 0.1, k = 40, sg = 0.05, s = 0.1, q = 1.7;
      check("cook-torrance", with({{"rho_s", rs}, {"m", m}, {"rho_d", rd}}), {},
            4 * rs * F / (4 * c2) / (kPi * m * m) + rd / kPi);
      check("priest", with({{"rho_s", rs}, {"sigma_g", sg}}), {},
            rs * F / (4 * c2) / (2 * kPi * sg * sg));
      check("ward-duer", {{"rho_s", rs}, {"m", m}, {"rho_d", rd}}, {},
            rs / (4 * c2 * kPi * m * m) + rd / kPi);
      check("blinn-phong", {{"rho_s", rs}, {"k", k}, {"rho_d", rd}}, {},
            rs * (k + 2) / (2 * kPi) + rd / kPi);
      check("phong", {{"rho_s", rs}, {"k", k}, {"rho_d", rd}}, {},
            rs * (k + 2) / (2 * kPi) + rd / kPi);
      check("ashikhmin-shirley", with({{"rho_s", rs}, {"k", k}, {"rho_d", rd}}), {},
            rs * (k + 1) * F / (8 * kPi * c2) + rd / kPi);
      check("torrance-sparrow", with({{"rho_s", rs}, {"c", 8.0}, {"rho_d", rd}}), {},
            rs * F / (4 * c2) + rd / kPi);
      check("torrance-sparrow", with({{"rho_s", rs}, {"c", 8.0}, {"B", 42.0}}),
            {{"form", "original"}}, 42.0);
      check("cook-torrance-hyper-cauchy", with({{"rho_s", rs}, {"s", s}, {"q", q}, {"rho_d", rd}}),
            {}, rs * (q - 1) / (2 * kPi * s * s) * F / (4 * c2) + rd / kPi);
      check("wellems", with({{"rho_s", rs}, {"s", s}, {"q", q}, {"rho_d", rd}}), {},
            rs * (q - 1) / (2 * kPi * s * s) * F / (4 * c2) + rd / kPi);
      const double B = 0.1141, sb = 0.2051, rdb = 0.01;
      check("beard-maxwell",
            with({{"rho_s", rs}, {"B", B}, {"s", sb}, {"rho_v", rv}, {"rho_d", rdb}}), {},
            rs * B / (sb * sb) * F / (4 * c2) + rv / ci + rdb);
      check("cook-torrance-volumetric",
            with({{"rho_s", rs}, {"m", m}, {"rho_v", rv}, {"rho_d", rd}}), {},
            rs * F / (4 * c2) / (kPi * m * m) + rv / ci + rd / kPi);
      check("microfacet", with({{"rho_s", rs}, {"m", m}, {"rho_v", rv}, {"rho_d", rd}}), {},
            rs * F / (4 * c2) / (kPi * m * m) + rv / ci + rd / kPi);
      // Sandford-Robertson (index-free): N_e / (4 pi cos) [1 - (rho_v + eps0) F_s] / c^4 + rho_v F_s^2/pi
      const double c = 0.2, b = 0.5, e0 = 0.4;
      const double Fs =
          fresnel_sandford_robertson(ci, b, SandfordRobertsonNormalization::kEnergyConserving);
      check("sandford-robertson", {{"rho_v", rv}, {"epsilon0", e0}, {"b", b}, {"c", c}}, {},
            sandford_robertson_Ne(ci, c) / (4 * kPi * ci) * (1 - (rv + e0) * Fs) / (c * c * c * c) +
                rv * Fs * Fs / kPi);
    }
  }
}

// The free composition reproduces the presets it generalizes (1e-14 relative, random
// directions): its defaults are eq 75; P = 4 gives eq 72; Hyper-Cauchy gives eq 138; and
// wellems (G_T) equals cook-torrance-hyper-cauchy (G_c), since G_T = G_c.
TEST(MicrofacetModels, FreeCompositionReproducesThePresets) {
  struct Pair {
    Config a, b;
  };
  const Params ct = {{"m", 0.3}, {"rho_d", 0.1}, {"rho_s", 0.4}};
  const std::vector<Pair> pairs = {
      {{"microfacet", {{"m", 0.3}, {"rho_v", 0.1}, {"rho_d", 0.1}}, {}},
       {"cook-torrance-volumetric", {{"m", 0.3}, {"rho_v", 0.1}, {"rho_d", 0.1}}, {}}},
      {{"microfacet", ct, {{"prefactor", "4"}, {"volumetric", "none"}}}, {"cook-torrance", ct, {}}},
      {{"microfacet",
        {{"s", 0.2}, {"q", 1.3}},
        {{"distribution", "hyper-cauchy"}, {"volumetric", "none"}}},
       {"cook-torrance-hyper-cauchy", {{"s", 0.2}, {"q", 1.3}}, {}}},
      {{"wellems", {{"s", 0.2}, {"q", 1.3}, {"rho_d", 0.05}}, {}},
       {"cook-torrance-hyper-cauchy", {{"s", 0.2}, {"q", 1.3}, {"rho_d", 0.05}}, {}}},
      {{"microfacet",
        {{"m", 0.3}, {"rho_d", 0.1}},
        {{"prefactor", "ward-duer"},
         {"fresnel", "none"},
         {"geometry", "none"},
         {"volumetric", "none"}}},
       {"ward-duer", {{"m", 0.3}, {"rho_d", 0.1}}, {}}},
      {{"microfacet",
        {{"k", 30}},
        {{"distribution", "cosine-lobe"},
         {"prefactor", "ashikhmin-shirley"},
         {"sigma", "none"},
         {"geometry", "none"},
         {"volumetric", "none"}}},
       {"ashikhmin-shirley", {{"k", 30}}, {}}},
      {{"microfacet",
        {{"sigma_g", 0.2}},
        {{"distribution", "gaussian"}, {"geometry", "none"}, {"volumetric", "none"}}},
       {"priest", {{"sigma_g", 0.2}}, {}}},
  };
  std::mt19937_64 rng(99);
  for (const auto& p : pairs) {
    const auto a = make(p.a.name, p.a.params, p.a.options);
    const auto b = make(p.b.name, p.b.params, p.b.options);
    for (int i = 0; i < 500; ++i) {
      const auto g = make_scatter_geometry(random_upper(rng), random_upper(rng));
      EXPECT_LE(rel_diff(a->eval(g, kLambda), b->eval(g, kLambda)), 1e-14)
          << p.a.name << " vs " << p.b.name;
    }
  }
}

// ---------------------------------------------------------------------------------------
// Energy
// ---------------------------------------------------------------------------------------

// The DHR integrator itself: Lambertian gives rho_d (1e-12); Cook-Torrance with m = 0.001
// (peak 3e5 1/sr) gives 4 rho_s F(theta_i) up to O(m^2) (1e-5 relative).
TEST(MicrofacetModels, DhrIntegratorResolvesFlatAndVeryNarrowLobes) {
  EXPECT_NEAR(dhr(*make("lambertian", {{"rho_d", 0.37}}), 0.5, 0.1), 0.37, 1e-12);
  const auto ct = make("cook-torrance", {{"m", 0.001}, {"n", 0.25}, {"kappa", 3.0}});
  for (double ti : {0.0, 30.0, 60.0}) {
    const double F = fresnel_unpolarized(std::cos(ti * kDegToRad), {0.25, 3.0});
    EXPECT_NEAR(dhr(*ct, ti * kDegToRad, 0.001) / (4 * 0.25 * F), 1.0, 1e-5) << ti;
  }
}

// Sandford-Robertson, default normalization: Kirchhoff's law makes the DHR exactly
// 1 - epsilon0 F_s(theta_i) (surface + volumetric), with and without rho_v. 1e-8 absolute.
TEST(MicrofacetModels, SandfordRobertsonDhrIsOneMinusEpsilon0Fs) {
  struct Case {
    double rho_v, eps0, b, c;
  };
  for (const Case cs : {Case{0.0, 0.3, 0.5, 0.1}, Case{0.2, 0.4, 0.5, 0.5},
                        Case{0.3, 0.2, 0.9, 0.05}, Case{0.0, 0.0, 0.0, 0.3}}) {
    const auto sr = make("sandford-robertson",
                         {{"rho_v", cs.rho_v}, {"epsilon0", cs.eps0}, {"b", cs.b}, {"c", cs.c}});
    for (double ti : {0.0, 20.0, 45.0, 70.0, 85.0, 89.0}) {
      const double ci = std::cos(ti * kDegToRad);
      const double Fs =
          fresnel_sandford_robertson(ci, cs.b, SandfordRobertsonNormalization::kEnergyConserving);
      EXPECT_NEAR(dhr(*sr, ti * kDegToRad, cs.c), 1.0 - cs.eps0 * Fs, 1e-8)
          << "rho_v " << cs.rho_v << " eps0 " << cs.eps0 << " b " << cs.b << " c " << cs.c
          << " theta_i " << ti;
    }
  }
}

// normalization = "as-printed" (eq 48 with eq 63 and eq 40's 1/G_s): the DHR stays <= 1 but
// falls far short of the Kirchhoff value 1 - epsilon0 F_s(theta_i) (measured for the case
// below: 0.184, 0.190, 0.225, 0.390 at theta_i = 0, 30, 60, 85 deg, i.e. 26-39% of it; the
// test requires < 50%).
TEST(MicrofacetModels, SandfordRobertsonAsPrintedFallsShortOfKirchhoff) {
  const double rho_v = 0.1, eps0 = 0.3, b = 0.5, c = 0.3;
  const auto sr =
      make("sandford-robertson", {{"rho_v", rho_v}, {"epsilon0", eps0}, {"b", b}, {"c", c}},
           {{"normalization", "as-printed"}});
  for (double ti : {0.0, 30.0, 60.0, 85.0}) {
    const double ci = std::cos(ti * kDegToRad);
    const double Fs = fresnel_sandford_robertson(ci, b, SandfordRobertsonNormalization::kAsPrinted);
    const double d = dhr(*sr, ti * kDegToRad, c);
    EXPECT_LE(d, 1.0);
    EXPECT_LT(d, 0.5 * (1.0 - eps0 * Fs)) << ti;
  }
}

// ---------------------------------------------------------------------------------------
// Hard cases (DESIGN.md section 4)
// ---------------------------------------------------------------------------------------

std::vector<Config> hard_case_configs() {
  std::vector<Config> c = reciprocity_configs();
  c.push_back({"torrance-sparrow", {{"rho_d", 0.1}}, {{"form", "original"}}});
  c.push_back({"sandford-robertson", {}, {{"normalization", "as-printed"}}});
  c.push_back({"cook-torrance", {{"m", 0.001}, {"n", 0.25}, {"kappa", 3.0}}, {}});
  c.push_back({"cook-torrance", {{"m", 10.0}, {"n", 0.5}, {"kappa", 0.0}}, {}});
  c.push_back({"cook-torrance-hyper-cauchy", {{"q", 1.001}, {"s", 0.05}}, {}});
  c.push_back({"wellems", {{"q", 1.001}, {"s", 3.0}}, {}});
  c.push_back({"priest", {{"sigma_g", 1e-6}}, {}});
  c.push_back(
      {"microfacet", {{"c", 1e-6}}, {{"distribution", "trowbridge-reitz"}, {"geometry", "none"}}});
  c.push_back(
      {"microfacet",
       {{"k", 1e12}},
       {{"distribution", "cosine-lobe"}, {"sigma", "none"}, {"prefactor", "ashikhmin-shirley"}}});
  // sigma without G times a Hyper-Cauchy that grows like cos^-2 towards theta_h = 90 deg
  c.push_back({"microfacet",
               {{"q", 1.000001}, {"s", 10.0}},
               {{"distribution", "hyper-cauchy"}, {"geometry", "none"}}});
  return c;
}

// Finite and >= 0 everywhere: normal incidence, exact specular, exact backscatter, grazing
// (89.999999 deg), exactly 90 deg, w_i + w_s = 0 and directions within 1e-15 rad of it, and
// pairs 2e-30 rad above the horizon (just above the surface terms' horizon guard).
TEST(MicrofacetModels, EveryModelIsFiniteOnTheHardGeometries) {
  std::vector<ScatterGeometry> geos;
  const double angles[] = {0.0, 1e-8, 30.0, 60.0, 89.999999, 90.0};
  for (double ti : angles)
    for (double ts : angles)
      for (double ps : {0.0, 45.0, 180.0}) geos.push_back(scatter_geometry_deg(ti, 0, ts, ps));
  // w_i + w_s -> 0 and exactly 0
  geos.push_back(make_scatter_geometry({1, 0, 0}, {-1, 0, 0}));
  geos.push_back(make_scatter_geometry(normalized({1, 0, 1e-15}), normalized({-1, 1e-15, 1e-15})));
  geos.push_back(make_scatter_geometry(normalized({1, 0, 1e-200}), normalized({-1, 0, 1e-200})));
  geos.push_back(make_scatter_geometry(normalized({1, 0, 1e-25}), normalized({-1, 0, 1e-25})));
  geos.push_back(make_scatter_geometry(normalized({1, 0, 1e-25}), normalized({1, 0, 1e-25})));
  ASSERT_TRUE(geos[geos.size() - 5].degenerate_half_vector);
  // just above kHorizonCosine = 1e-30: the largest values the surface terms can take
  geos.push_back(make_scatter_geometry(normalized({1, 0, 2e-30}), normalized({-1, 0, 2e-30})));
  geos.push_back(make_scatter_geometry(normalized({1, 0, 2e-30}), normalized({-1, 1e-3, 2e-30})));
  geos.push_back(make_scatter_geometry(normalized({1, 0, 2e-30}), normalized({0, 1, 2e-30})));
  for (const auto& cfg : hard_case_configs()) {
    const auto m = make(cfg.name, cfg.params, cfg.options);
    for (const auto& g : geos) {
      const double v = m->eval(g, kLambda);
      EXPECT_TRUE(std::isfinite(v) && v >= 0.0)
          << cfg.name << " theta_i=" << std::acos(g.cos_theta_i) * kRadToDeg
          << " theta_s=" << std::acos(g.cos_theta_s) * kRadToDeg << " value " << v;
    }
  }
}

// Documented values exactly on the horizon: surface terms are 0, diffuse and volumetric terms
// keep their limits (V_bm = 2/cos of the other direction; 0 with both on the horizon).
TEST(MicrofacetModels, ValuesExactlyOnTheHorizon) {
  const Params p = {{"rho_d", 0.2}, {"m", 0.5}};
  for (const auto& g : {scatter_geometry_deg(90, 0, 30, 180), scatter_geometry_deg(30, 0, 90, 180),
                        scatter_geometry_deg(90, 0, 90, 180), scatter_geometry_deg(90, 0, 90, 0)}) {
    EXPECT_EQ(make("cook-torrance", p)->eval(g, kLambda), 0.2 / kPi);
    EXPECT_EQ(make("ward-duer", p)->eval(g, kLambda), 0.2 / kPi);
  }
  const auto ctv = make("cook-torrance-volumetric", {{"rho_v", 0.1}, {"rho_d", 0.2}});
  EXPECT_DOUBLE_EQ(ctv->eval(scatter_geometry_deg(90, 0, 30, 180), kLambda),
                   0.1 * 2 / std::cos(30 * kDegToRad) + 0.2 / kPi);
  const auto bm = make("beard-maxwell", {{"rho_v", 0.1}, {"rho_d", 0.01}});
  EXPECT_EQ(bm->eval(scatter_geometry_deg(90, 0, 90, 180), kLambda), 0.01);
  EXPECT_DOUBLE_EQ(bm->eval(scatter_geometry_deg(90, 0, 0, 0), kLambda), 0.1 * 2 + 0.01);
  // Sandford-Robertson at theta_s = 90 deg: surface term 0 and F_s(90 deg) = 0 (b > 0).
  const auto sr = make("sandford-robertson");
  EXPECT_EQ(sr->eval(scatter_geometry_deg(30, 0, 90, 180), kLambda), 0.0);
  // ... at theta_i = 90 deg: N_e(90 deg) = 2c, F_s(90 deg) = 0, finite surface term.
  const auto g = scatter_geometry_deg(90, 0, 40, 180);
  const double c = 0.2;
  EXPECT_NEAR(sr->eval(g, kLambda),
              2 * c / (4 * kPi * g.cos_theta_s) *
                  trowbridge_reitz_squared_D_unnormalized(g.cos_theta_h, g.sin_theta_h, c),
              1e-14);
  // Torrance-Sparrow original with theta_s = 90 deg keeps its cos^2 term: B cos_i^2 / den.
  const auto ts = make("torrance-sparrow", {{"B", 2.0}}, {{"form", "original"}});
  const double ci = std::cos(30 * kDegToRad);
  EXPECT_NEAR(ts->eval(scatter_geometry_deg(30, 0, 90, 180), kLambda),
              2.0 * ci * ci / (fresnel_unpolarized(ci, {1.5, 0.0}) + ci * ci), 1e-15);
}

// Just above the horizon the surface term is large but finite, and sigma G_c tends to its
// analytic limit cos_h / (2 cos_d cos_i) (1e-8 relative at 1e-11 rad from the horizon).
TEST(MicrofacetModels, GrazingValuesApproachTheirAnalyticLimit) {
  const double rs = 0.25, m = 0.5;
  const auto ct = make("cook-torrance", {{"rho_s", rs}, {"m", m}});
  const auto g = make_scatter_geometry(direction_from_angles(30 * kDegToRad, 0.0),
                                       direction_from_angles(kPi / 2 - 1e-11, kPi));
  const double limit = 4 * rs * g.cos_theta_h / (2 * g.cos_theta_d * g.cos_theta_i) *
                       beckmann_D(g.cos_theta_h, g.sin_theta_h, m) *
                       fresnel_unpolarized(g.cos_theta_d, {1.5, 0.0});
  EXPECT_NEAR(ct->eval(g, kLambda) / limit, 1.0, 1e-8);
  // Priest (no G) at grazing specular 1e-9 rad from the horizon: 1/(4 cos^2) ~ 2.5e17, finite.
  const auto pr = make("priest", {{"sigma_g", 0.05}});
  const Vec3 wi = direction_from_angles(kPi / 2 - 1e-9, 0.0);
  const auto gs = make_scatter_geometry(wi, mirror_direction(wi));
  const double expected = fresnel_unpolarized(gs.cos_theta_i, {1.5, 0.0}) /
                          (4 * gs.cos_theta_i * gs.cos_theta_i) / (2 * kPi * 0.05 * 0.05);
  EXPECT_NEAR(pr->eval(gs, kLambda) / expected, 1.0, 1e-12);
}

// Exact backscatter (w_s = w_i, theta_d = 0, theta_h = theta_i), by hand for Cook-Torrance:
// G_c = min(1, 2 cos^2 30 deg) = 1, sigma = 1/(4 cos^2), F(0). Phong peaks at the mirror
// direction, not at backscatter: there the lobe is cos(2 theta_i)^k.
TEST(MicrofacetModels, ExactBackscatter) {
  const double m = 0.5, rs = 0.25, ti = 30 * kDegToRad, ci = std::cos(ti), t2 = 1.0 / 3.0;
  const auto g = scatter_geometry_deg(30, 0, 30, 0);
  const double Db = std::exp(-t2 / (m * m)) / (kPi * m * m * ci * ci * ci * ci);
  EXPECT_NEAR(make("cook-torrance", {{"m", m}, {"rho_s", rs}})->eval(g, kLambda),
              4 * rs / (4 * ci * ci) * Db * 0.04, 1e-15);
  const auto ph = make("phong", {{"rho_s", 0.5}, {"k", 3.0}});
  EXPECT_NEAR(ph->eval(g, kLambda), 0.5 * 5 / (2 * kPi) * std::pow(std::cos(2 * ti), 3.0), 1e-15);
  EXPECT_GT(ph->eval(scatter_geometry_deg(30, 0, 30, 180), kLambda), 5 * ph->eval(g, kLambda));
  // Beyond 90 deg from the mirror direction the Phong lobe is clamped at 0.
  EXPECT_EQ(ph->eval(scatter_geometry_deg(60, 0, 60, 0), kLambda), 0.0);
}

// m = 0.001: peak ~3e5 1/sr exact; 2 widths off it finite and positive; 50 widths off it 0.
TEST(MicrofacetModels, NarrowLobePeaksAreAccurate) {
  const double m = 0.001;
  const auto ct = make("cook-torrance", {{"m", m}, {"rho_s", 0.25}, {"n", 0.25}, {"kappa", 3.0}});
  const double F0 = 9.5625 / 10.5625;
  const double peak = ct->eval(scatter_geometry_deg(0, 0, 0, 0), kLambda);
  EXPECT_NEAR(peak / (F0 / (4 * kPi * m * m)), 1.0, 1e-14);
  EXPECT_GT(peak, 7e4);
  const double near =
      ct->eval(make_scatter_geometry({0, 0, 1}, direction_from_angles(4 * m, kPi)), kLambda);
  EXPECT_GT(near, 0.0);
  EXPECT_LT(near, peak);
  EXPECT_EQ(ct->eval(make_scatter_geometry({0, 0, 1}, direction_from_angles(0.1, kPi)), kLambda),
            0.0);
  EXPECT_NEAR(ct->lobe_width_rad(kLambda, 0.0), m, 1e-18);
  // A 1e6 1/sr peak: rho_s = 1 at theta_i = 60 deg, 4 F / (4 cos^2) / (pi m^2).
  const auto ct1 = make("cook-torrance", {{"m", m}, {"rho_s", 1.0}, {"n", 0.25}, {"kappa", 3.0}});
  const double ci = std::cos(60 * kDegToRad);
  const double expected = fresnel_unpolarized(ci, {0.25, 3.0}) / (ci * ci) / (kPi * m * m);
  EXPECT_GT(expected, 1e6);
  EXPECT_NEAR(ct1->eval(scatter_geometry_deg(60, 0, 60, 180), kLambda) / expected, 1.0, 1e-13);
}

// Hyper-Cauchy q = 1.001: peak (q - 1)/(2 pi s^2) by hand, finite over the hemisphere.
TEST(MicrofacetModels, HyperCauchyNearQEqualsOne) {
  const double q = 1.001, s = 0.05;
  const auto m = make("cook-torrance-hyper-cauchy", {{"q", q}, {"s", s}});
  EXPECT_NEAR(
      m->eval(scatter_geometry_deg(0, 0, 0, 0), kLambda) / ((q - 1) / (2 * kPi * s * s) * 0.04 / 4),
      1.0, 1e-13);
  std::mt19937_64 rng(1);
  for (int i = 0; i < 2000; ++i) {
    const double v = m->eval(make_scatter_geometry(random_upper(rng), random_upper(rng)), kLambda);
    EXPECT_TRUE(std::isfinite(v) && v >= 0.0);
  }
}

// n < 1 without absorption: total reflection for sin(theta_d) > n, so F = 1 there.
TEST(MicrofacetModels, IndexBelowOneWithoutAbsorption) {
  const double m = 0.1, ci = std::cos(60 * kDegToRad);
  const auto ct = make("cook-torrance", {{"m", m}, {"rho_s", 0.25}, {"n", 0.5}, {"kappa", 0.0}});
  EXPECT_NEAR(ct->eval(scatter_geometry_deg(60, 0, 60, 180), kLambda),
              1.0 / (4 * ci * ci) / (kPi * m * m), 1e-12);
}

TEST(MicrofacetModels, LobeWidths) {
  EXPECT_EQ(make("lambertian")->lobe_width_rad(kLambda, 0.3), 0.0);
  EXPECT_DOUBLE_EQ(make("cook-torrance", {{"m", 0.05}})->lobe_width_rad(kLambda, 0.3), 0.05);
  EXPECT_DOUBLE_EQ(make("priest", {{"sigma_g", 0.05}})->lobe_width_rad(kLambda, 0.3),
                   0.05 * std::sqrt(2.0));
  EXPECT_DOUBLE_EQ(make("blinn-phong", {{"k", 98}})->lobe_width_rad(kLambda, 0.3), std::sqrt(0.02));
  EXPECT_NEAR(make("cook-torrance-hyper-cauchy", {{"s", 0.1}, {"q", 1.0 + 1e-12}})
                  ->lobe_width_rad(kLambda, 0.3),
              0.1 * std::sqrt(2.0), 1e-11);
  for (const auto& name : kFamily) {
    if (name == "lambertian") continue;
    const double w = make(name)->lobe_width_rad(kLambda, 0.3);
    EXPECT_GT(w, 0.0) << name;
    EXPECT_LE(w, kPi / 2) << name;
  }
}

// An index from data is evaluated at the wavelength: a table n = 1.2..2.0, k = 0.5..1.5 over
// 8-12 um gives (1.6, 1.0) at 10 um (1e-14 relative to the constant-index model), and a
// wavelength outside the table is an InputError.
TEST(MicrofacetModels, IndexFromDataIsEvaluatedAtTheWavelength) {
  const RefractiveIndex idx = RefractiveIndex::from_data(
      "test table", {{8.0, 12.0}, {1.2, 2.0}}, DispersionFormula{}, {{8.0, 12.0}, {0.5, 1.5}});
  ModelSpec spec;
  spec.model = "cook-torrance";
  spec.index = idx;
  const auto tab = make_model(spec);
  const auto cst = make("cook-torrance", {{"n", 1.6}, {"kappa", 1.0}});
  const auto g = scatter_geometry_deg(40, 0, 45, 170);
  EXPECT_NEAR(tab->eval(g, 10.0) / cst->eval(g, 10.0), 1.0, 1e-14);
  EXPECT_NE(tab->eval(g, 8.0), tab->eval(g, 12.0));
  EXPECT_THROW(tab->eval(g, 13.0), InputError);
}

}  // namespace
}  // namespace brdf::phys
