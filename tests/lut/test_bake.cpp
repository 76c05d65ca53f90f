// The baker (lut/bake): scene files, the geometry domain, the half-vector coordinates, and a
// whole bake of the test scene whose tables meet the budget when re-measured with fresh
// samples (the lut-check path), with the representation each material needs.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <unistd.h>

#include "lut/bake/baker.h"
#include "lut/bake/check.h"
#include "lut/bake/domain.h"
#include "lut/bake/reference.h"
#include "lut/bake/scene.h"
#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"
#include "lut/physics/sun_position.h"
#include "lut/runtime/kernel.h"
#include "tiny_bake.h"

namespace brdf::bake {
namespace {

using phys::InputError;
using phys::kDegToRad;
using ::testing::HasSubstr;

const std::string kExamples = std::string(BRDF_SOURCE_DIR) + "/examples";

std::string error_of(const std::string& text) {
  try {
    parse_scene(text, "s.toml", kExamples + "/scenes");
  } catch (const InputError& e) { return e.what(); }
  return "accepted";
}

const char* kMinimal =
    "[sensor]\nbands = [[10.0, 0.1]]\n[sun]\nzenith_deg = 30\n"
    "[[material]]\nname = \"p\"\nmodel = \"../materials/lambertian_paint.toml\"\n";

TEST(Scene, ExampleScenesParse) {
  const Scene s = read_scene(kExamples + "/scenes/three_materials.toml");
  ASSERT_EQ(s.bands.size(), 100u);
  EXPECT_DOUBLE_EQ(s.bands.front().center_um, 7.6);
  EXPECT_DOUBLE_EQ(s.bands.back().center_um, 12.3);
  EXPECT_EQ(s.materials.size(), 3u);
  EXPECT_TRUE(s.sun.from_time);
  const Scene t = read_scene(kExamples + "/scenes/tiny_test.toml");
  EXPECT_EQ(t.bands.size(), 2u);
  EXPECT_EQ(t.materials.size(), 4u);
  EXPECT_EQ(error_of(kMinimal), "accepted");
}

TEST(Scene, RefusalsNameFileLineAndKey) {
  EXPECT_EQ(error_of(std::string(kMinimal) + "[view]\nfov = 3\n"),
            "s.toml:9: [view] unknown key 'fov'");
  EXPECT_EQ(error_of("[sun]\nzenith_deg = 30\n"), "s.toml: missing [sensor] table");
  EXPECT_THAT(
      error_of("[sensor]\nbands = [[10.0, 0.1]]\n[sun]\nzenith_deg = 30\ntime_start = \"x\"\n"
               "[[material]]\nname = \"p\"\nmodel = \"../materials/lambertian_paint.toml\"\n"),
      HasSubstr("give zenith_deg or a time window and place, not both"));
  EXPECT_THAT(error_of("[sensor]\nbands = [[10.0, 0.1]]\n[sun]\nzenith_deg = 95\n"),
              HasSubstr("'zenith_deg' = 95 is outside [0, 90]"));
  EXPECT_THAT(
      error_of("[sensor]\nbands = [[10.0, 0.1], [11.0, 0.1]]\n[sun]\nzenith_deg = 30\n"
               "[atmosphere]\ntransmission = [0.9]\n"
               "[[material]]\nname = \"p\"\nmodel = \"../materials/lambertian_paint.toml\"\n"),
      HasSubstr("'transmission' has 1 values for 2 bands"));
  EXPECT_THAT(error_of(std::string(kMinimal) +
                       "[temperature]\nobject_K = [250, 350]\ntable_K = [260, 340]\n"),
              HasSubstr("table_K must contain object_K"));
  EXPECT_THAT(
      error_of(std::string(kMinimal) +
               "[[material]]\nname = \"p\"\nmodel = \"../materials/lambertian_paint.toml\"\n"),
      HasSubstr("material 'p' appears twice"));
  EXPECT_THAT(
      error_of(
          "[sensor]\nbands = [[10.0, 0.1]]\n[sun]\nzenith_deg = 30\n[[material]]\nname = \"p\"\n"
          "model = \"nope.toml\"\n"),
      HasSubstr("cannot open model file"));
  EXPECT_THAT(error_of("[sensor]\nband_first_um = 8\nband_count = 3\n[sun]\nzenith_deg = 30\n"),
              HasSubstr("band_first_um, band_last_um and band_count go together"));
  EXPECT_THAT(error_of("[sensor\n"), HasSubstr("s.toml:1:"));
}

TEST(Scene, EnviHeaderBandsInNanometres) {
  const auto bands = parse_envi_bands(
      "ENVI\nsamples = 384\nwavelength units = Nanometers\nwavelength = { 7600.0, 7647.5,\n 7695 "
      "}\n"
      "fwhm = {50, 50, 50}\n",
      "x.hdr");
  ASSERT_EQ(bands.size(), 3u);
  EXPECT_DOUBLE_EQ(bands[1].center_um, 7.6475);
  EXPECT_DOUBLE_EQ(bands[2].fwhm_um, 0.05);
  EXPECT_THAT([] { parse_envi_bands("ENVI\nwavelength = {8, 9}\nfwhm = {0.1}\n", "x.hdr"); },
              ::testing::ThrowsMessage<InputError>("x.hdr: 2 wavelengths but 1 fwhm values"));
  EXPECT_THROW(parse_envi_bands("not a header", "x.hdr"), InputError);
}

// The domain of derive_domain (domain.h): theta_i in [z_min - t, z_max + t], theta_s up to
// acos(cos(fov/2 + roll) cos(pitch)) + t. Reference: those formulas, evaluated here.
TEST(Domain, FromZenithRangeFieldOfViewAndTilts) {
  Scene s = read_scene(kExamples + "/scenes/tiny_test.toml");
  const GeometryDomain d = derive_domain(s);
  EXPECT_NEAR(d.theta_i_lo_rad, (20 - 6) * kDegToRad, 1e-12);  // sun zenith 20..22, tilts 6
  EXPECT_NEAR(d.theta_i_hi_rad, (22 + 6) * kDegToRad, 1e-12);
  const double tv = std::acos(std::cos(12 * kDegToRad) * std::cos(1 * kDegToRad));
  EXPECT_NEAR(d.theta_s_hi_rad, tv + 6 * kDegToRad, 1e-12);
  // Flat terrain and a fixed sun: the degenerate theta_i range is widened to +-0.01 deg.
  s.tilt_max_deg = 0;
  s.sun.zenith_min_deg = s.sun.zenith_max_deg = 35;
  const GeometryDomain flat = derive_domain(s);
  EXPECT_NEAR(flat.theta_i_hi_rad - flat.theta_i_lo_rad, 0.02 * kDegToRad, 1e-12);
  // A view reaching the facets' horizon is refused.
  s.fov_deg = 160;
  s.tilt_max_deg = 20;
  EXPECT_THROW(derive_domain(s), InputError);
}

TEST(Domain, TimeWindowUsesSolarPosition) {
  const Scene s = read_scene(kExamples + "/scenes/three_materials.toml");
  const GeometryDomain d = derive_domain(s);
  // Reference: SPA at the window's ends (the zenith falls monotonically in the morning).
  const auto at = [&](const char* t) {
    return phys::sun_position(phys::parse_iso8601_utc(t), s.sun.latitude_deg, s.sun.longitude_deg,
                              s.sun.elevation_m, phys::RefractionAtmosphere{})
        .apparent_zenith_deg;
  };
  EXPECT_NEAR(d.sun_zenith_max_deg, at("2024-06-21T16:00:00Z"), 1e-6);
  EXPECT_NEAR(d.sun_zenith_min_deg, at("2024-06-21T17:00:00Z"), 1e-6);
  EXPECT_GT(d.sun_zenith_max_deg - d.sun_zenith_min_deg, 5.0);
}

// Identity: the half-vector slopes of table_directions' geometry are the slopes asked for,
// through the runtime's own prepare_geometry (1e-12), and p = q = 0 is the mirror direction.
TEST(Coordinates, TableDirectionsInvertTheRuntimeSlopes) {
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> ti(0.0, 1.2), pq(-0.6, 0.6);
  for (int i = 0; i < 2000; ++i) {
    const double t = ti(rng), p = pq(rng), q = std::abs(pq(rng));
    phys::Vec3 wi, ws;
    bool clamped = true;
    table_directions(t, p, q, &wi, &ws, &clamped);
    if (clamped) continue;
    const double a[3] = {wi.x, wi.y, wi.z}, b[3] = {ws.x, ws.y, ws.z};
    const rt::PixelGeometry g = rt::prepare_geometry(a, b);
    EXPECT_NEAR(g.p(), p, 1e-12);
    EXPECT_NEAR(g.q(), q, 1e-12);
    EXPECT_NEAR(g.theta_i_rad, t, 1e-12);
  }
  phys::Vec3 wi, ws;
  table_directions(0.5, 0.0, 0.0, &wi, &ws);
  EXPECT_NEAR(ws.x, -wi.x, 1e-15);
  EXPECT_NEAR(ws.z, wi.z, 1e-15);
  // In the plane of incidence w_s is at theta_s = 2 atan(p) - theta_i on the sun's side. p = 5
  // at theta_i = 1.2 rad: theta_s = 88.6 deg, grazing but above the horizon, so not clamped.
  bool clamped = true;
  table_directions(1.2, 5.0, 0.0, &wi, &ws, &clamped);
  EXPECT_FALSE(clamped);
  EXPECT_NEAR(ws.z, std::cos(2 * std::atan(5.0) - 1.2), 1e-12);
  // p = 8: theta_s = 2 atan(8) - 1.2 = 96.8 deg, below the horizon: the slope is shortened
  // along its direction until w_s is 0.1 deg above the horizon (still in the plane).
  clamped = false;
  table_directions(1.2, 8.0, 0.0, &wi, &ws, &clamped);
  EXPECT_TRUE(clamped);
  EXPECT_NEAR(ws.z, std::sin(0.1 * kDegToRad), 1e-9);
  EXPECT_NEAR(ws.y, 0.0, 1e-15);
  EXPECT_GT(ws.x, 0.0);
}

// slope_box (correction_table.h) bounds every in-domain view and its ends are reached.
TEST(Coordinates, SlopeBoxBoundsTheDomain) {
  const double lo = 20 * kDegToRad, hi = 50 * kDegToRad, ts_hi = 30 * kDegToRad;
  const rt::SlopeBox box = rt::slope_box(lo, hi, ts_hi);
  std::mt19937_64 rng(4);
  std::uniform_real_distribution<double> u(0, 1);
  double p_lo = 1e9, p_hi = -1e9, q_hi = 0;
  for (int i = 0; i < 20000; ++i) {
    const double ti = lo + (hi - lo) * (i % 7 == 0 ? std::round(u(rng)) : u(rng));
    const double ts = ts_hi * (i % 5 == 0 ? 1.0 : u(rng));
    const double ph = (i % 3 == 0) ? phys::kPi * std::round(2 * u(rng)) / 2 : phys::kTwoPi * u(rng);
    const rt::PixelGeometry g =
        rt::geometry_from_angles_deg(ti / kDegToRad, ts / kDegToRad, ph / kDegToRad);
    p_lo = std::min(p_lo, g.p());
    p_hi = std::max(p_hi, g.p());
    q_hi = std::max(q_hi, g.q());
  }
  EXPECT_GE(p_lo, box.p_lo - 1e-12);
  EXPECT_LE(p_hi, box.p_hi + 1e-12);
  EXPECT_LE(q_hi, box.q_hi + 1e-12);
  EXPECT_NEAR(p_lo, box.p_lo, 1e-9);
  EXPECT_NEAR(p_hi, box.p_hi, 1e-9);
  EXPECT_NEAR(q_hi, box.q_hi, 1e-3);
}

// Reference chain: the inversion recovers the temperature a forward radiance was made from
// (1e-9 K, the band brightness temperature's own convergence), and the Lambertian difference
// of a Lambertian material is 0.
TEST(Reference, InversionUndoesTheForwardModel) {
  const Scene s = read_scene(kExamples + "/scenes/tiny_test.toml");
  const Reference ref(s);
  for (std::size_t b = 0; b < ref.bands(); ++b)
    for (const double T : {280.0, 300.0, 320.0}) {
      const double ls = 0.3, rho = 0.2;
      const Reference::Inverse inv = ref.invert(b, ref.forward(b, ls, rho, T), ls, rho, 0.8);
      EXPECT_NEAR(inv.temperature_K, T, 1e-8);
      EXPECT_NEAR(inv.emission, (1 - rho) * ref.band_radiance(b, T), 1e-12);
    }
  // Lambertian paint: L_S = E cos rho/pi exactly, so the Lambertian treatment agrees.
  const phys::ScatterGeometry g = phys::scatter_geometry_deg(35, 0, 10, 120);
  const double rho = ref.rho_h(2, 0, g.cos_theta_s > 0 ? std::acos(g.cos_theta_s) : 0);
  EXPECT_NEAR(rho, 0.08, 1e-12);
  const double ls = ref.solar(2, 0, g);
  const Reference::Inverse inv =
      ref.invert(0, ref.forward(0, ls, rho, 300), ls, rho, g.cos_theta_i);
  EXPECT_NEAR(inv.lambertian_delta_K, 0.0, 1e-8);
}

// The whole chain on the test scene: each material gets the representation it needs, the
// bake's own check meets the budget, and a fresh re-measurement of the file read back (new
// seed, as `brdf lut-check`) stays within it. Hard cases included by the check's sampling:
// domain corners, exact specular, the narrow lobe's flanks, saturation.
TEST(Bake, TestSceneMeetsTheBudgetAndPicksRepresentations) {
  const Scene& s = testing::tiny_scene();
  const BakeResult& r = testing::tiny_bake();
  ASSERT_EQ(r.materials.size(), 4u);
  EXPECT_EQ(r.materials[0].solar, "table");       // polished aluminium, m = 0.02
  EXPECT_EQ(r.materials[1].solar, "table");       // rough nickel
  EXPECT_EQ(r.materials[2].solar, "lambertian");  // no angular table
  EXPECT_EQ(r.materials[2].emissivity, "constant");
  EXPECT_EQ(r.materials[3].solar, "dropped");
  EXPECT_EQ(r.table.materials[3].solar, rt::SolarKind::kNone);
  EXPECT_GT(r.materials[0].n_p, r.materials[1].n_p);  // the narrow lobe needs the finer grid
  EXPECT_TRUE(r.meets_budget) << r.report;
  EXPECT_LE(r.error.worst_bt_K, s.budget_bt_K);
  EXPECT_GT(r.error.n_samples, 500);
  EXPECT_GT(r.error.n_saturated, 0);  // the specular glint of polished aluminium saturates
  EXPECT_THAT(r.report, HasSubstr("dropped: the whole solar term is worth at most"));

  // Unique per process: other test binaries share the temporary directory.
  const std::string path =
      ::testing::TempDir() + "tiny_test_" + std::to_string(::getpid()) + ".lut";
  write_lut(r, s, path, "test");
  const lut::LutFile f = lut::LutFile::read(path);
  EXPECT_THAT(f.text("PROV"), HasSubstr("scene_file = " + s.source));
  EXPECT_EQ(f.text("SCENE"), s.text);
  const rt::CorrectionTable t = rt::load_table(f);
  const Reference ref(s);
  const ErrorStats again = measure_table(ref, t, {4, 10, 2, 77});
  EXPECT_LE(again.worst_bt_K, s.budget_bt_K) << describe(again);
  EXPECT_LE(again.worst_rel_radiance, s.budget_relative_radiance);
  EXPECT_EQ(again.n_refused, 0);
  EXPECT_EQ(again.n_outside_flags, 0);
  std::remove(path.c_str());
}

// The runtime sets a pixel's L_S to 0 where its interpolated coefficients prove every band's
// L_S below the table's floor (kernel_paths.h: solar_below_floor; the floor is 1 % of the
// smallest radiance tolerance). Over the tiny scene's domain, for polished aluminium's narrow
// lobe: most pixels off the lobe take that shortcut on every kernel path, the reference L_S of
// every one of them is below a few floors (a skip on a lit pixel would be off by orders of
// magnitude: the lobe reaches 1e5 floors and more), and the pixels near the specular
// direction keep their L_S.
TEST(Bake, SolarTermIsSetToZeroOnlyWhereItIsBelowTheFloor) {
  const BakeResult& r = testing::tiny_bake();
  const rt::CorrectionTable& t = r.table;
  const Reference ref(testing::tiny_scene());
  constexpr std::uint32_t m = 0;  // polished aluminium
  ASSERT_EQ(t.materials[m].solar, rt::SolarKind::kTable);
  const double floor = t.materials[m].floor_radiance;
  const std::size_t nb = t.bands();
  for (const rt::KernelPath path :
       {rt::KernelPath::kPortable, rt::KernelPath::kX86V3, rt::KernelPath::kX86V4}) {
    if (!rt::kernel_path_available(path)) continue;
    const rt::Corrector k(t, path);
    std::mt19937_64 rng(91);
    std::uniform_real_distribution<double> u01(0, 1);
    std::vector<float> ls(nb);
    int zero = 0, lit_kept = 0, pixels = 0;
    double worst_zeroed = 0;  // the largest reference L_S / floor among the zeroed pixels
    for (int i = 0; i < 3000; ++i) {
      const double ti = t.theta_i_lo + (t.theta_i_hi - t.theta_i_lo) * u01(rng);
      const bool near_specular = i % 4 == 0 && ti <= t.theta_s_hi;
      const double ts = near_specular ? std::min(ti * (1 + 0.01 * (u01(rng) - 0.5)), t.theta_s_hi)
                                      : t.theta_s_hi * std::sqrt(u01(rng));
      const double dphi =
          near_specular ? phys::kPi * (1 - 0.01 * u01(rng)) : 2 * phys::kPi * u01(rng);
      const phys::Vec3 wi{std::sin(ti), 0.0, std::cos(ti)};
      const phys::Vec3 ws{std::sin(ts) * std::cos(dphi), std::sin(ts) * std::sin(dphi),
                          std::cos(ts)};
      const double wia[3] = {wi.x, wi.y, wi.z}, wsa[3] = {ws.x, ws.y, ws.z};
      const rt::PixelGeometry g = rt::prepare_geometry(wia, wsa);
      ++pixels;
      k.solar_radiance(g, m, ls);
      const phys::ScatterGeometry sg = phys::make_scatter_geometry(wi, ws);
      bool all_zero = true;
      double ref_max = 0;
      for (std::size_t b = 0; b < nb; ++b) {
        all_zero = all_zero && ls[b] == 0.0f;
        ref_max = std::max(ref_max, ref.solar(m, b, sg));
      }
      if (all_zero) {
        ++zero;
        worst_zeroed = std::max(worst_zeroed, ref_max / floor);
      } else if (ref_max > 1e4 * floor) {
        ++lit_kept;
      }
    }
    const char* name = rt::kernel_path_name(path);
    EXPECT_GT(zero, pixels / 2) << name << ": " << zero << " of " << pixels << " pixels zeroed";
    EXPECT_GT(lit_kept, 300) << name;
    EXPECT_LE(worst_zeroed, 4.0) << name << ": a zeroed pixel's reference L_S reaches "
                                 << worst_zeroed << " floors";
    std::printf(
        "%s: %d of %d pixels below the floor, zeroed (reference L_S <= %.3g floors there)\n", name,
        zero, pixels, worst_zeroed);
  }
}

}  // namespace
}  // namespace brdf::bake
