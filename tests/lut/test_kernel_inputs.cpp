// The kernel's per-pixel inputs (lut/runtime/kernel.h: PixelInputs, docs/per-pixel-inputs.md):
// "no material", the terrain shadow (sun_blocked), the caller's preset flags, and the
// geometry-and-material overload, on every kernel path this CPU runs, against the closed forms
// behind the hand-built table of kernel_fixture.h.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "kernel_fixture.h"
#include "lut/runtime/kernel.h"

namespace brdf::rt {
namespace {

using testing::bt_ld;
using testing::Fixture;
using testing::kPi;
using testing::planck_ld;

struct Out {
  std::vector<float> e = std::vector<float>(3), t = std::vector<float>(3),
                     gl = std::vector<float>(3), d = std::vector<float>(3);
  PixelOutputs view() { return {e, t, gl, d}; }
};

// The fixture's glossy material (index 1): its solar term and emissivity in closed form.
double gloss_ls(const Fixture& fx, std::size_t b, const PixelGeometry& g) {
  return fx.gloss_solar(b, g.theta_i_rad, g.p(), g.q());
}

// Forward model eqs 2-3 (double) with a solar term `with_sun` times the table's, rounded to the
// kernel's float32 input.
std::vector<float> forward_gloss(const Fixture& fx, const PixelGeometry& g, double T_K,
                                 double with_sun) {
  std::vector<float> lp;
  for (std::size_t b = 0; b < 3; ++b) {
    const double e = Fixture::gloss_eps(g.theta_s_rad);
    const double ls = with_sun * gloss_ls(fx, b, g);
    const double lb = planck_ld(fx.table.center_um[b], T_K);
    lp.push_back(static_cast<float>(fx.tau[b] * (ls + e * lb + (1 - e) * fx.down[b]) + fx.path[b]));
  }
  return lp;
}

class PixelInputsOnPath : public ::testing::TestWithParam<KernelPath> {};

std::vector<KernelPath> paths_here() {
  std::vector<KernelPath> p;
  for (const KernelPath k : {KernelPath::kPortable, KernelPath::kX86V3, KernelPath::kX86V4})
    if (kernel_path_available(k)) p.push_back(k);
  return p;
}

INSTANTIATE_TEST_SUITE_P(Paths, PixelInputsOnPath, ::testing::ValuesIn(paths_here()),
                         [](const ::testing::TestParamInfo<KernelPath>& i) {
                           std::string name = kernel_path_name(i.param);
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST_P(PixelInputsOnPath, NoMaterialGivesNaNAndItsFlagWithoutLookup) {
  const Fixture fx;
  const Corrector k(fx.table, GetParam());
  Out o;
  const PixelGeometry g = geometry_from_angles_deg(30, 20, 90);
  const std::vector<float> lp = forward_gloss(fx, g, 300, 1.0);
  PixelInputs in;
  in.geometry = g;
  in.material = kNoMaterial;
  EXPECT_EQ(k.correct_pixel(lp, in, o.view()), std::uint32_t{kFlagNoMaterial});
  for (std::size_t b = 0; b < 3; ++b) {
    EXPECT_TRUE(std::isnan(o.e[b]));
    EXPECT_TRUE(std::isnan(o.t[b]));
    EXPECT_TRUE(std::isnan(o.gl[b]));
    EXPECT_TRUE(std::isnan(o.d[b]));
  }
  // Even where every other test would fail (the view below the horizon, NaN radiances), the
  // answer is "no material": nothing about the pixel is evaluated.
  const double wi[3] = {0.5, 0, 0.866}, ws_below[3] = {0.5, 0, -0.1};
  in.geometry = prepare_geometry(wi, ws_below);
  const std::vector<float> nan3(3, std::numeric_limits<float>::quiet_NaN());
  EXPECT_EQ(k.correct_pixel(nan3, in, o.view()), std::uint32_t{kFlagNoMaterial});
  // An index beyond the table stays a caller's error, not "no material".
  in.geometry = g;
  in.material = 3;
  EXPECT_EQ(k.correct_pixel(lp, in, o.view()), std::uint32_t{kFlagInvalidInput});
}

// Terrain shadow: the kernel must give what eqs 2-3 inverted with L_S = 0 give, computed here
// from the closed form: L_e = (L_p - L_path) / tau - rho_H L_down, T = B^-1(L_e / eps); the
// glint fraction 0, and the Lambertian comparison (whose solar term is also hidden) 0 K apart.
TEST_P(PixelInputsOnPath, SunBlockedEqualsTheInversionWithoutTheSolarTerm) {
  const Fixture fx;
  const Corrector k(fx.table, GetParam());
  Out o;
  // Near specular: the glossy material's solar term is a large share of the signal, so taking
  // it away or not is a large difference.
  for (const PixelGeometry& g :
       {geometry_from_angles_deg(30, 30, 180), geometry_from_angles_deg(35, 25, 170),
        geometry_from_angles_deg(45, 10, 60)}) {
    PixelInputs in;
    in.geometry = g;
    in.material = 1;
    in.sun_blocked = true;
    // A radiance as a shadowed pixel would send (no sun) and one with the sun in it (the
    // shadow test says the sun is hidden; the kernel believes it).
    for (const double with_sun : {0.0, 1.0}) {
      const std::vector<float> lp = forward_gloss(fx, g, 300, with_sun);
      const std::uint32_t f = k.correct_pixel(lp, in, o.view());
      const double e = Fixture::gloss_eps(g.theta_s_rad);
      for (std::size_t b = 0; b < 3; ++b) {
        const double lq = (static_cast<double>(lp[b]) - fx.path[b]) / fx.tau[b];
        const double le = lq - (1 - e) * fx.down[b];
        // float32 arithmetic on terms of size |L_p'| + L_down: a few roundings of them.
        const double tol = 1e-6 * (std::abs(lq) + fx.down[b]);
        EXPECT_NEAR(o.e[b], le, tol) << b;
        const double t_lo = bt_ld(fx.table.center_um[b], (le - tol) / e),
                     t_hi = bt_ld(fx.table.center_um[b], (le + tol) / e);
        // With the sun's share left in, L_e / eps of the glossy material (eps ~ 0.04) may lie
        // beyond the brightness table (a NaN, flagged): then only L_e is checked.
        // The brightness table's linear interpolation: <= 2e-3 K at its hot end (450 K).
        if (std::isfinite(o.t[b])) {
          EXPECT_GE(o.t[b], t_lo - 2e-3) << b;
          EXPECT_LE(o.t[b], t_hi + 2e-3) << b;
          EXPECT_EQ(o.d[b], 0.0f);
        } else {
          EXPECT_GT(t_hi, 440.0) << b;
          EXPECT_NE(f & kFlagTemperatureRange, 0u);
        }
        EXPECT_EQ(o.gl[b], 0.0f);
        if (with_sun == 0.0) { EXPECT_NEAR(o.t[b], 300.0, 2e-3); }
      }
      if (with_sun == 0.0)
        EXPECT_EQ(f, std::uint32_t{kFlagTerrainShadow});
      else
        EXPECT_EQ(f & ~std::uint32_t{kFlagTemperatureRange | kFlagLambertianRange},
                  std::uint32_t{kFlagTerrainShadow});
      if (with_sun == 1.0) {
        // The same radiance with the sun visible: the solar term is subtracted and 300 K comes
        // back, so the shadowed result above differs by the whole L_S.
        const std::uint32_t lit = k.correct_pixel(lp, g, 1, o.view());
        EXPECT_EQ(lit & kFlagTerrainShadow, 0u);
        for (std::size_t b = 0; b < 3; ++b) EXPECT_NEAR(o.t[b], 300.0, 2e-3);
      }
    }
  }
  // theta_i enters only the solar lookup: a sun outside the baked theta_i range is not a
  // domain problem when the sun is hidden.
  PixelInputs in;
  in.geometry = geometry_from_angles_deg(60, 20, 90);
  in.material = 1;
  const std::vector<float> lp = forward_gloss(fx, in.geometry, 300, 0.0);
  EXPECT_NE(k.correct_pixel(lp, in, o.view()) & kFlagOutsideDomain, 0u);
  in.sun_blocked = true;
  EXPECT_EQ(k.correct_pixel(lp, in, o.view()), std::uint32_t{kFlagTerrainShadow});
  for (std::size_t b = 0; b < 3; ++b) EXPECT_NEAR(o.t[b], 300.0, 2e-3);
  // The Lambertian paint in shadow: the same closed form.
  in.material = 0;
  in.geometry = geometry_from_angles_deg(30, 20, 90);
  std::vector<float> lpp;
  for (std::size_t b = 0; b < 3; ++b) {
    const double e = 1 - fx.paint_rho[b];
    lpp.push_back(static_cast<float>(
        fx.tau[b] * (e * planck_ld(fx.table.center_um[b], 290) + (1 - e) * fx.down[b]) +
        fx.path[b]));
  }
  EXPECT_EQ(k.correct_pixel(lpp, in, o.view()), std::uint32_t{kFlagTerrainShadow});
  for (std::size_t b = 0; b < 3; ++b) {
    EXPECT_NEAR(o.t[b], 290.0, 2e-3);
    EXPECT_EQ(o.d[b], 0.0f);
  }
}

TEST_P(PixelInputsOnPath, PresetFlagsAreKeptInEveryOutcome) {
  const Fixture fx;
  const Corrector k(fx.table, GetParam());
  Out o;
  // Bits no kernel test sets: the board's nav-extrapolated (13), the per-line off site (16),
  // no data (20) and a free high bit.
  const std::uint32_t preset = (1u << 13) | (1u << 16) | (1u << 20) | (1u << 31);
  const PixelGeometry g = geometry_from_angles_deg(30, 20, 90);
  // The Lambertian paint (material 0) at 300 K: no glint, a clean pixel.
  std::vector<float> lp;
  for (std::size_t b = 0; b < 3; ++b) {
    const double rho = fx.paint_rho[b];
    const double ls = fx.sun[b] * rho / kPi * g.cos_theta_i;
    lp.push_back(static_cast<float>(
        fx.tau[b] * (ls + (1 - rho) * planck_ld(fx.table.center_um[b], 300) + rho * fx.down[b]) +
        fx.path[b]));
  }
  PixelInputs in;
  in.geometry = g;
  in.material = 0;
  in.preset_flags = preset;
  EXPECT_EQ(k.correct_pixel(lp, in, o.view()), preset);  // a clean pixel
  for (std::size_t b = 0; b < 3; ++b) EXPECT_NEAR(o.t[b], 300.0, 2e-3);
  std::vector<float> sat = lp;
  sat[1] = 40.0f;
  EXPECT_EQ(k.correct_pixel(sat, in, o.view()), preset | kFlagSaturated);
  in.sun_blocked = true;
  EXPECT_EQ(k.correct_pixel(lp, in, o.view()) & (preset | kFlagTerrainShadow),
            preset | kFlagTerrainShadow);
  in.sun_blocked = false;
  in.material = kNoMaterial;
  EXPECT_EQ(k.correct_pixel(lp, in, o.view()), preset | kFlagNoMaterial);
  in.material = 7;
  EXPECT_EQ(k.correct_pixel(lp, in, o.view()), preset | kFlagInvalidInput);
  in.material = 0;
  EXPECT_EQ(k.correct_pixel(std::span<const float>(lp.data(), 2), in, o.view()),
            preset | kFlagInvalidInput);
  const double wi[3] = {0.5, 0, 0.866}, ws_below[3] = {0.5, 0, -0.1};
  in.geometry = prepare_geometry(wi, ws_below);
  EXPECT_EQ(k.correct_pixel(lp, in, o.view()), preset | kFlagViewBelowHorizon);
}

// The geometry-and-material overload gives the same bits (outputs and flags) as PixelInputs
// with only those two fields, over every material, hard radiances included; the fields the
// tables do not use (path zenith, ground height) change nothing.
TEST_P(PixelInputsOnPath, TheGeometryAndMaterialOverloadIsBitIdentical) {
  const Fixture fx;
  const Corrector k(fx.table, GetParam());
  const float nan = std::numeric_limits<float>::quiet_NaN();
  std::vector<std::vector<float>> radiances;
  std::vector<PixelGeometry> geometries;
  for (const double ti : {20.0, 30.0, 50.5})
    for (const double ts : {0.0, 25.0, 39.0})
      for (const double dp : {0.0, 90.0, 180.0}) {
        const PixelGeometry g = geometry_from_angles_deg(ti, ts, dp);
        geometries.push_back(g);
        for (const double T : {250.0, 310.0}) radiances.push_back(forward_gloss(fx, g, T, 1.0));
      }
  radiances.push_back({0.0f, 41.0f, nan});
  radiances.push_back({0.2f, 0.3f, 1e-40f});
  const auto bits = [](const std::vector<float>& v) {
    std::vector<std::uint32_t> r;
    for (const float x : v) r.push_back(std::bit_cast<std::uint32_t>(x));
    return r;
  };
  for (const PixelGeometry& g : geometries)
    for (std::uint32_t m = 0; m < 4; ++m)
      for (const std::vector<float>& lp : radiances) {
        Out a, b;
        const std::uint32_t fa = k.correct_pixel(lp, g, m, a.view());
        PixelInputs in;
        in.geometry = g;
        in.material = m;
        in.path_cos_zenith = 0.5f;
        in.ground_height_m = 1200.0f;
        const std::uint32_t fb = k.correct_pixel(lp, in, b.view());
        ASSERT_EQ(fa, fb);
        EXPECT_EQ(bits(a.e), bits(b.e));
        EXPECT_EQ(bits(a.t), bits(b.t));
        EXPECT_EQ(bits(a.gl), bits(b.gl));
        EXPECT_EQ(bits(a.d), bits(b.d));
      }
}

}  // namespace
}  // namespace brdf::rt
