// lut/physics/spectral_laws.h and spectral_model.h: the laws in wavelength and the model that
// evaluates a catalogue model with its parameters taken from them.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <thread>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"
#include "lut/physics/refractive_index.h"
#include "lut/physics/spectral_model.h"

namespace brdf::phys {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InputError& e) { return e.what(); }
  return "(no error)";
}

SpectralLaw power(double value, double lambda0, double exponent) {
  SpectralLaw l;
  l.kind = SpectralLawKind::kPower;
  l.coefficients = {value, exponent};
  l.lambda0_um = lambda0;
  return l;
}

ModelSpec ct_q() {
  ModelSpec s;
  s.model = "cook-torrance-q";
  s.params = {{"rho_s", 0.9}, {"n", 4.06}, {"kappa", 12.5}};
  return s;
}

// Definitions (spectral_laws.h); exact where the arithmetic is exact.
TEST(SpectralLaws, PowerAndTableLaws) {
  EXPECT_EQ(power_law(0.3, 10.0, 10.0, -0.7), 0.3);
  EXPECT_NEAR(power_law(0.3, 20.0, 10.0, -0.5), 0.3 / std::sqrt(2.0), 1e-16);
  const std::vector<double> nodes = {8, 10, 12}, values = {1, 3, 2};
  EXPECT_EQ(table_law_linear(nodes, values, 8.0), 1.0);
  EXPECT_EQ(table_law_linear(nodes, values, 10.0), 3.0);
  EXPECT_EQ(table_law_linear(nodes, values, 9.0), 2.0);
  EXPECT_EQ(table_law_linear(nodes, values, 11.5), 2.25);
  EXPECT_EQ(table_law_linear(nodes, values, 100.0), 2.0);  // end value (callers decide)
  EXPECT_EQ(table_law_linear({5.0}, {4.0}, 9.0), 4.0);
}

// eq 147: m = sqrt(2) sigma_g = 2 sigma_s / l_c for the Beckmann slope; eq 153: sigma_g =
// lambda / (pi l_c sqrt 2). Reference: the equations, and wave_optics.h's helpers for them.
TEST(SpectralLaws, SigmaGLawsAreEqs147And153) {
  EXPECT_DOUBLE_EQ(default_sigma_g_scale("m"), std::sqrt(2.0));
  EXPECT_EQ(default_sigma_g_scale("sigma_g"), 1.0);
  EXPECT_EQ(default_sigma_g_scale("k"), 0.0);
  SpectralLaw rough;
  rough.kind = SpectralLawKind::kSigmaGRough;
  rough.coefficients = {3.0, 60.0};
  rough.scale = std::sqrt(2.0);
  EXPECT_NEAR(rough.at(3.39), 0.1, 1e-16);
  EXPECT_EQ(rough.at(3.39), rough.at(12.0));
  SpectralLaw pol;
  pol.kind = SpectralLawKind::kSigmaGPolished;
  pol.coefficients = {10.0};
  pol.scale = 1.0;
  EXPECT_NEAR(pol.at(10.0), 1.0 / (kPi * std::sqrt(2.0)), 1e-16);
  EXPECT_NEAR(pol.at(5.0), 0.5 * pol.at(10.0), 1e-16);
  // Guard: a law is never evaluated at a non-positive wavelength.
  EXPECT_NE(error_of([&] { (void)pol.at(0.0); }).find("is not positive"), std::string::npos);
}

TEST(SpectralLaws, ValidationNamesTheProblem) {
  SpectralLaw t;
  t.kind = SpectralLawKind::kTable;
  t.nodes_um = {8, 10};
  t.coefficients = {1};
  EXPECT_EQ(error_of([&] { validate_spectral_law(t, "p"); }),
            "p: law 'table' has 1 values, expected 2");
  SpectralLaw p = power(0.1, -1.0, 0.0);
  EXPECT_EQ(error_of([&] { validate_spectral_law(p, "p"); }),
            "p: law 'power': lambda0_um = -1 must be a positive wavelength");
  SpectralLaw g;
  g.kind = SpectralLawKind::kSigmaGPolished;
  g.coefficients = {0.0};
  EXPECT_EQ(error_of([&] { validate_spectral_law(g, "p"); }),
            "p: law 'sigma-g-polished': lc_um = 0 must be positive");
  EXPECT_EQ(spectral_law_from_name("power"), SpectralLawKind::kPower);
}

// At each wavelength a SpectralModel is exactly the catalogue model with the law's values.
TEST(SpectralModel, EqualsTheCatalogueModelAtTheLawValues) {
  const SpectralModel model(ct_q(), {{"m", power(0.2, 10.0, -0.5)}}, {8.0, 10.0});
  const auto g = scatter_geometry_deg(35, 0, 40, 170);
  for (double w : {7.5, 8.0, 10.0, 12.5}) {
    ModelSpec s = ct_q();
    s.params["m"] = 0.2 * std::pow(w / 10.0, -0.5);
    EXPECT_EQ(model.eval(g, w), make_model(s)->eval(g, w)) << w;
    EXPECT_EQ(model.spec_at(w).params.at("m"), s.params.at("m"));
  }
  EXPECT_EQ(model.info().name, "cook-torrance-q");
  EXPECT_GT(model.lobe_width_rad(10.0, 0.5), 0.0);
}

// Re-entrancy: 4 threads evaluating at 64 wavelengths (each building models on first use)
// return exactly the serial values.
TEST(SpectralModel, ConcurrentEvaluationMatchesSerial) {
  const SpectralModel model(ct_q(), {{"m", power(0.2, 10.0, -0.5)}});
  const auto g = scatter_geometry_deg(20, 0, 22, 180);
  std::vector<double> w(64), serial(64);
  for (size_t k = 0; k < w.size(); ++k) w[k] = 7.5 + 5.0 * static_cast<double>(k) / 63.0;
  {
    const SpectralModel fresh(ct_q(), {{"m", power(0.2, 10.0, -0.5)}});
    for (size_t k = 0; k < w.size(); ++k) serial[k] = fresh.eval(g, w[k]);
  }
  std::vector<std::vector<double>> got(4, std::vector<double>(64));
  std::vector<std::thread> threads;
  for (size_t t = 0; t < 4; ++t)
    threads.emplace_back([&, t] {
      for (int rep = 0; rep < 5; ++rep)
        for (size_t k = 0; k < w.size(); ++k)
          got[t][(k + 16 * t) % 64] = model.eval(g, w[(k + 16 * t) % 64]);
    });
  for (auto& th : threads) th.join();
  for (size_t t = 0; t < 4; ++t) EXPECT_EQ(got[t], serial);
}

TEST(SpectralModel, RangeAndConsistencyErrors) {
  SpectralLaw t;
  t.kind = SpectralLawKind::kTable;
  t.nodes_um = {8, 12};
  t.coefficients = {0.2, 0.3};
  const SpectralModel model(ct_q(), {{"m", t}});
  EXPECT_EQ(model.min_wavelength_um(), 8.0);
  EXPECT_EQ(model.max_wavelength_um(), 12.0);
  EXPECT_EQ(error_of([&] { (void)model.eval(scatter_geometry_deg(20, 0, 20, 180), 7.0); }),
            "model 'cook-torrance-q': wavelength 7 um is outside the range of its spectral laws "
            "and index [8, 12] um");
  EXPECT_EQ(error_of([] {
              SpectralModel(ct_q(), {{"q", power(1, 10, 0)}});
            }),
            "model 'cook-torrance-q': spectral law for unknown parameter 'q' (allowed: rho_s, m, "
            "n, kappa)");
  EXPECT_EQ(error_of([] {
              SpectralModel(ct_q(), {{"m", power(0.1, 10, 0)}, {"m", power(0.2, 10, 0)}});
            }),
            "model 'cook-torrance-q': parameter 'm' has two spectral laws");
  EXPECT_EQ(error_of([] {
              SpectralModel(ct_q(), {{"rho_s", power(0.5, 10, 0)}});
            }),
            "model 'cook-torrance-q': parameter 'rho_s' is given both as a constant and as a "
            "spectral law");
  ModelSpec nk = ct_q();
  nk.params.erase("n");
  nk.params.erase("kappa");
  nk.index = RefractiveIndex::from_data("t.yml", {{5.0, 15.0}, {4.0, 5.0}}, {},
                                        {{5.0, 15.0}, {10.0, 12.0}});
  EXPECT_EQ(error_of([&] {
              SpectralModel(nk, {{"n", power(4, 10, 0)}});
            }),
            "model 'cook-torrance-q': parameter 'n' cannot follow a law when the index comes from "
            "nk_file");
  // The range is the intersection of the laws' and the index's.
  const SpectralModel both(nk, {{"m", t}});
  EXPECT_EQ(both.min_wavelength_um(), 8.0);
  const SpectralModel idx(nk, {{"m", power(0.2, 10, 0)}});
  EXPECT_EQ(idx.min_wavelength_um(), 5.0);
  EXPECT_EQ(idx.max_wavelength_um(), 15.0);
  // No laws: make_spectral_model returns the plain catalogue model.
  ModelSpec plain = ct_q();
  plain.params["m"] = 0.2;
  EXPECT_EQ(dynamic_cast<const SpectralModel*>(make_spectral_model(plain, {}).get()), nullptr);
}

}  // namespace
}  // namespace brdf::phys
