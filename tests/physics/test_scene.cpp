// The scene model (eqs 2-3 with transmission and path radiance) and Table 2.1 of the seed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "lut/physics/radiometry.h"
#include "lut/physics/scene.h"

namespace brdf::phys {
namespace {

// Reference: seed Table 2.1 (Lambertian, 8 um, theta_i = 45 deg, T_sun = 5800 K, T_o = 300 K,
// T_a = 250 K). Each ratio, rounded to 4 decimals, within 1 in the 4th decimal of the printed
// value, with the IAU/au defaults and with the R = 6.955e8 m, d = 1.496e11 m the text appears
// to have used.
TEST(Scene, ReproducesTable21) {
  const double printed[3][3] = {{0.0018, 0.0128, 0.0392},   // L_S / L_P
                                {0.9659, 0.7588, 0.2590},   // L_e / L_P
                                {0.0323, 0.2284, 0.7017}};  // L_d / L_P
  SceneConditions older;
  older.sun_radius_m = 6.955e8;
  older.sun_distance_m = 1.496e11;
  for (const SceneConditions& c : {SceneConditions{}, older}) {
    const auto cols = table_2_1(c);
    ASSERT_EQ(cols.size(), 3u);
    for (int k = 0; k < 3; ++k) {
      const double got[3] = {cols[k].sun_fraction, cols[k].emit_fraction, cols[k].down_fraction};
      for (int row = 0; row < 3; ++row) {
        const double rounded = std::round(got[row] * 1e4);
        EXPECT_LE(std::fabs(rounded - printed[row][k] * 1e4), 1.0 + 1e-9)
            << "row " << row << ", rho_d " << cols[k].rho_d << ": " << got[row];
      }
      EXPECT_NEAR(got[0] + got[1] + got[2], 1.0, 1e-15);
    }
  }
  const std::string text = format_table_2_1();
  std::printf("%s", text.c_str());
  for (const char* s : {"L_S/L_P", "L_e/L_P", "L_d/L_P", "0.0018", "0.9659", "0.7588", "0.2590",
                        "0.0323", "0.2284", "0.7017", "0.0128"})
    EXPECT_NE(text.find(s), std::string::npos) << s;
}

// Kirchhoff: with no sun and the atmosphere at the object's temperature, emission and
// reflected downwelling add up to the blackbody for every rho_H, so T_b = T_o (1e-9 K).
TEST(Scene, IsothermalEnclosureIsABlackbody) {
  SceneConditions c;
  c.T_atm_K = c.T_object_K;
  for (double rho : {0.0, 0.1, 0.5, 0.9, 1.0}) {
    for (double lambda : {8.0, 10.0, 12.0}) {
      const SceneRadiance s = scene_radiance_from_brdf(5.0, 0.0, rho, lambda, c);
      EXPECT_EQ(s.L_sun, 0.0);
      EXPECT_NEAR(s.T_b_K, c.T_object_K, 1e-9) << rho << ", " << lambda;
    }
  }
  // A black surface (rho_H = 0) shows its own temperature whatever the sky does.
  EXPECT_NEAR(scene_radiance_from_brdf(0.0, 0.5, 0.0, 9.0).T_b_K, 300.0, 1e-9);
}

// Eq 2-3 bookkeeping: components at the pupil sum to the total; tau scales the surface terms;
// the path term adds; E_sun = Omega L_B(T_sun) (references: the definitions, 1e-15 relative).
TEST(Scene, TransmissionAndPathRadianceEnterAsInEq2) {
  SceneConditions c;
  const double f = 2.0, ct = std::cos(30.0 * kDegToRad), rho = 0.4, lambda = 9.5;
  const SceneRadiance base = scene_radiance_from_brdf(f, ct, rho, lambda, c);
  const double E_sun = sun_solid_angle_sr() * planck_radiance(lambda, 5800.0);
  EXPECT_NEAR(base.L_sun / (E_sun * ct * f), 1.0, 1e-15);
  EXPECT_NEAR(base.L_emit / ((1 - rho) * planck_radiance(lambda, 300.0)), 1.0, 1e-15);
  EXPECT_NEAR(base.L_down / (rho * planck_radiance(lambda, 250.0)), 1.0, 1e-15);
  c.transmission = 0.8;
  c.path_radiance = 1.25;
  const SceneRadiance s = scene_radiance_from_brdf(f, ct, rho, lambda, c);
  EXPECT_NEAR(s.L_sun, 0.8 * base.L_sun, 1e-15 * base.L_sun);
  EXPECT_NEAR(s.L_emit, 0.8 * base.L_emit, 1e-15 * base.L_emit);
  EXPECT_NEAR(s.L_down, 0.8 * base.L_down, 1e-15 * base.L_down);
  EXPECT_EQ(s.L_path, 1.25);
  EXPECT_DOUBLE_EQ(s.L_total, s.L_sun + s.L_emit + s.L_down + s.L_path);
  EXPECT_NEAR(s.T_b_K, brightness_temperature(lambda, s.L_total), 1e-12);
}

// The Sun below the local horizon (cos theta_i <= 0) contributes nothing.
TEST(Scene, SunBelowHorizonAddsNoReflection) {
  const SceneRadiance below = scene_radiance_from_brdf(100.0, -0.2, 0.3, 10.0);
  const SceneRadiance none = scene_radiance_from_brdf(0.0, 0.5, 0.3, 10.0);
  EXPECT_EQ(below.L_sun, 0.0);
  EXPECT_EQ(below.L_total, none.L_total);
}

// The model overload agrees with the value overload (Lambertian from the catalogue, eq 4),
// and a glossy lobe at specular makes the solar term dominate even at 8 um (seed section
// 2.2): a normalized Beckmann lobe (m = 0.05, peak 64 1/sr) scaled to reflectance 0.9 at
// theta_i = 45 deg gives L_S / L_P > 0.5 and T_b more than 100 K above the Lambertian case.
class GlossyLobe final : public BrdfModel {
 public:
  double eval(const ScatterGeometry& g, double) const override {
    if (g.cos_theta_i <= 0.0 || g.cos_theta_s <= 0.0) return 0.0;  // sigma diverges there
    const double m = 0.05, c2 = g.cos_theta_h * g.cos_theta_h, t = g.tan_theta_h / m;
    const double d = std::exp(-t * t) / (kPi * m * m * c2 * c2);  // eq 43
    return 0.9 * d / (4.0 * g.cos_theta_i * g.cos_theta_s);       // eq 37
  }
  const ModelInfo& info() const override {
    static const ModelInfo i = [] {
      ModelInfo x;
      x.name = "test-glossy";
      return x;
    }();
    return i;
  }
  double lobe_width_rad(double, double) const override { return 0.05; }
};

TEST(Scene, ModelOverloadAndGlossySpecularCase) {
  ModelSpec spec;
  spec.model = "lambertian";
  spec.params["rho_d"] = 0.9;
  const auto lam = make_model(spec);
  const ScatterGeometry g = scatter_geometry_deg(45.0, 0.0, 45.0, 180.0);
  const SceneRadiance a = scene_radiance(*lam, g, 8.0, 0.9);
  const SceneRadiance b = scene_radiance_from_brdf(0.9 / kPi, std::cos(45.0 * kDegToRad), 0.9, 8.0);
  EXPECT_NEAR(a.L_total / b.L_total, 1.0, 1e-15);

  const GlossyLobe glossy;
  const SceneRadiance s = scene_radiance(glossy, g, 8.0, 0.9);
  EXPECT_GT(s.L_sun / s.L_total, 0.5);
  EXPECT_GT(s.T_b_K - a.T_b_K, 100.0);
  std::printf(
      "[ measured ] glossy specular at 8 um: L_S/L_P = %.3f, T_b = %.1f K vs Lambertian "
      "%.1f K\n",
      s.L_sun / s.L_total, s.T_b_K, a.T_b_K);
  // Off the lobe the glossy surface is colder than the Lambertian one (no diffuse solar part).
  const ScatterGeometry off = scatter_geometry_deg(45.0, 0.0, 10.0, 0.0);
  EXPECT_LT(scene_radiance(glossy, off, 8.0, 0.9).T_b_K, scene_radiance(*lam, off, 8.0, 0.9).T_b_K);
}

TEST(Scene, RejectsInvalidInputs) {
  const auto call = [](double f, double ct, double rho, double lambda, SceneConditions c) {
    return scene_radiance_from_brdf(f, ct, rho, lambda, c);
  };
  const SceneConditions ok;
  EXPECT_THROW(call(-1.0, 0.5, 0.5, 8.0, ok), InputError);
  EXPECT_THROW(call(std::nan(""), 0.5, 0.5, 8.0, ok), InputError);
  EXPECT_THROW(call(1.0, 0.5, 1.2, 8.0, ok), InputError);
  EXPECT_THROW(call(1.0, 0.5, -0.1, 8.0, ok), InputError);
  EXPECT_THROW(call(1.0, 0.5, std::nan(""), 8.0, ok), InputError);
  EXPECT_THROW(call(1.0, std::nan(""), 0.5, 8.0, ok), InputError);
  EXPECT_THROW(call(1.0, 0.5, 0.5, 0.0, ok), InputError);
  SceneConditions bad = ok;
  bad.transmission = 1.5;
  EXPECT_THROW(call(1.0, 0.5, 0.5, 8.0, bad), InputError);
  bad = ok;
  bad.path_radiance = -1.0;
  EXPECT_THROW(call(1.0, 0.5, 0.5, 8.0, bad), InputError);
  bad = ok;
  bad.T_object_K = -3.0;
  EXPECT_THROW(call(1.0, 0.5, 0.5, 8.0, bad), InputError);
  bad = ok;
  bad.sun_distance_m = 0.0;
  EXPECT_THROW(call(1.0, -0.5, 0.5, 8.0, bad), InputError);
}

}  // namespace
}  // namespace brdf::phys
