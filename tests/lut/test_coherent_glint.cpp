// The coherent glint (lut/runtime/coherent_glint.h, issue 22 decision 4): the two-disc overlap
// against a numeric integration done here, the mirror-image angle against the dot product in
// long double, and the kernel's cone test on exact, near-specular and just-outside geometries of
// a hand-built table (kernel_fixture.h) whose glossy material gets a coherent part; materials
// without one never flag, and a 1.x file of the same table has no glint test.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "kernel_fixture.h"
#include "lut/format/bytes.h"
#include "lut/format/crc32.h"
#include "lut/runtime/coherent_glint.h"
#include "lut/runtime/kernel.h"

namespace brdf::rt {
namespace {

using testing::Fixture;
using testing::kDeg;
using testing::kPi;

// The lens area by counting: the smaller disc cut into an n x n grid of cells, each cell's
// centre tested against the other disc (error ~ perimeter x cell / area: < 1e-3 relative here).
double overlap_by_grid(double r1, double r2, double d, int n = 1500) {
  const double rs = std::min(r1, r2), rl = std::max(r1, r2);
  const double h = 2 * rs / n;
  long inside = 0;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) {
      const double x = -rs + (i + 0.5) * h, y = -rs + (j + 0.5) * h;
      if (x * x + y * y > rs * rs) continue;
      const double xo = x - d;  // the larger disc's centre at (d, 0)
      if (xo * xo + y * y <= rl * rl) ++inside;
    }
  return static_cast<double>(inside) * h * h;
}

TEST(CoherentGlint, DiscOverlapMatchesANumericIntegration) {
  struct Case {
    double r1, r2, d;
  };
  // The sun's image (4.65 mrad + margins) against pixels of 0.5..5 mrad: partial overlaps on
  // either side of the centres, nearly tangent, equal radii, one inside the other.
  for (const Case c : {Case{1.0, 1.0, 1.0}, Case{1.0, 1.0, 0.3}, Case{1.0, 1.0, 1.9},
                       Case{0.5e-3, 4.65e-3, 4.5e-3}, Case{0.5e-3, 4.65e-3, 4.9e-3},
                       Case{2.5e-3, 13.4e-3, 12.0e-3}, Case{3.0, 1.0, 2.5}, Case{1.0, 3.0, 3.9},
                       Case{1.0, 2.0, 1.2}}) {
    const double exact = disc_overlap_area(c.r1, c.r2, c.d);
    const double grid = overlap_by_grid(c.r1, c.r2, c.d);
    const double full = kPi * std::min(c.r1, c.r2) * std::min(c.r1, c.r2);
    EXPECT_NEAR(exact, grid, 2e-3 * full) << c.r1 << " " << c.r2 << " " << c.d;
    EXPECT_GT(exact, 0.0);
    // Symmetric in the two discs.
    EXPECT_NEAR(exact, disc_overlap_area(c.r2, c.r1, c.d), 1e-12 * exact);
  }
  // Edges: containment (concentric and touching inside), tangent outside, apart, degenerate.
  EXPECT_DOUBLE_EQ(disc_overlap_area(1.0, 3.0, 0.0), kPi);
  EXPECT_DOUBLE_EQ(disc_overlap_area(1.0, 3.0, 2.0), kPi);
  EXPECT_DOUBLE_EQ(disc_overlap_area(2.0, 2.0, 0.0), 4 * kPi);
  EXPECT_EQ(disc_overlap_area(1.0, 2.0, 3.0), 0.0);
  EXPECT_EQ(disc_overlap_area(1.0, 2.0, 5.0), 0.0);
  EXPECT_EQ(disc_overlap_area(0.0, 2.0, 1.0), 0.0);
  EXPECT_EQ(disc_overlap_area(1.0, 2.0, std::numeric_limits<double>::quiet_NaN()), 0.0);
  // Continuous at both transitions: just inside containment and just before tangency.
  EXPECT_NEAR(disc_overlap_area(1.0, 3.0, 2.0 + 1e-9), kPi, 1e-6);
  EXPECT_NEAR(disc_overlap_area(1.0, 2.0, 3.0 - 1e-9), 0.0, 1e-9);
  EXPECT_GT(disc_overlap_area(1.0, 2.0, 3.0 - 1e-6), 0.0);
  // The fraction of the pixel's cone, bounded by 1.
  EXPECT_DOUBLE_EQ(coherent_glint_fraction(0.0, 1e-3, 5e-3), 1.0);
  EXPECT_NEAR(coherent_glint_fraction(4.5e-3, 0.5e-3, 4.65e-3),
              overlap_by_grid(0.5e-3, 4.65e-3, 4.5e-3) / (kPi * 0.25e-6), 2e-3);
  EXPECT_EQ(coherent_glint_fraction(0.0, 0.0, 5e-3), 0.0);
}

// acos(w_s . mirror(w_i)) in long double, far enough from 0 that acos is well conditioned.
long double angle_by_dot(double ti_deg, double ts_deg, double dphi_deg) {
  const long double d = 3.14159265358979323846264338327950288L / 180;
  const long double ti = ti_deg * d, ts = ts_deg * d, dp = dphi_deg * d;
  // mirror(w_i) = (-sin ti, 0, cos ti); w_s = (sin ts cos dp, sin ts sin dp, cos ts).
  const long double c = -std::sin(ti) * std::sin(ts) * std::cos(dp) + std::cos(ti) * std::cos(ts);
  return std::acos(c);
}

TEST(CoherentGlint, MirrorAngleIsZeroAtExactSpecularAndTheDotProductElsewhere) {
  const auto angle = [](const PixelGeometry& g) {
    return mirror_angle_rad(g.cos_theta_i, g.sin_theta_i, g.cos_theta_s, g.vx, g.vy);
  };
  for (const double t : {0.0, 10.0, 30.0, 60.0, 85.0})
    EXPECT_NEAR(angle(geometry_from_angles_deg(t, t, 180)), 0.0, 1e-15) << t;
  // In-plane, the angle is the zenith difference, to full precision at 1e-5 rad.
  const double small = 1e-5;
  EXPECT_NEAR(angle(geometry_from_angles_deg(30, 30 + small / kDeg, 180)), small, 1e-15);
  for (const double ti : {20.0, 45.0})
    for (const double ts : {5.0, 25.0, 40.0})
      for (const double dp : {0.0, 90.0, 170.0, 180.0}) {
        const double a = angle(geometry_from_angles_deg(ti, ts, dp));
        const double ref = static_cast<double>(angle_by_dot(ti, ts, dp));
        if (ref > 1e-3) { EXPECT_NEAR(a, ref, 1e-12) << ti << " " << ts << " " << dp; }
      }
}

// The fixture with a coherent part on the glossy material (index 1): C_b = {0.3, 0.02, 0}
// (a band that saturates wherever the overlap is not tiny, one that saturates only near full
// overlap, one without coherent signal), a 1 mrad IFOV, the sun's radius and a 0.25 deg margin.
struct CoherentFixture {
  Fixture fx;
  std::vector<double> c = {0.3, 0.02, 0.0};
  double sun_at_sensor = 4000.0;  // tau L_sun, W m^-2 sr^-1 um^-1
  double ifov = 1e-3, margin = 0.25 * kDeg;
  CoherentFixture() {
    CorrectionTable& t = fx.table;
    MaterialTable& g = t.materials[1];
    g.axis_coherent = {t.theta_i_lo, t.theta_i_hi, 5};
    std::vector<double> v;
    for (std::uint32_t j = 0; j < 5; ++j) v.insert(v.end(), c.begin(), c.end());
    g.coherent = ScaledColumns::encode(5, 3, v);
    t.coherent.ifov_rad = ifov;
    t.coherent.sun_radius_rad = kSunAngularRadiusRad;
    t.coherent.normal_margin_rad = margin;
    t.coherent.sun_at_sensor =
        ScaledColumns::encode(1, 3, {sun_at_sensor, sun_at_sensor, sun_at_sensor});
    validate_table(t, "coherent fixture");
  }
  double edge() const { return kSunAngularRadiusRad + 2 * margin + 0.5 * ifov; }
};

struct Out {
  std::vector<float> e = std::vector<float>(3), t = std::vector<float>(3),
                     gl = std::vector<float>(3), d = std::vector<float>(3);
  PixelOutputs view() { return {e, t, gl, d}; }
};

class CoherentOnPath : public ::testing::TestWithParam<KernelPath> {};

std::vector<KernelPath> paths_here() {
  std::vector<KernelPath> p;
  for (const KernelPath k : {KernelPath::kPortable, KernelPath::kX86V3, KernelPath::kX86V4})
    if (kernel_path_available(k)) p.push_back(k);
  return p;
}

INSTANTIATE_TEST_SUITE_P(Paths, CoherentOnPath, ::testing::ValuesIn(paths_here()),
                         [](const ::testing::TestParamInfo<KernelPath>& i) {
                           std::string name = kernel_path_name(i.param);
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

// Radiances that are not saturated (about 300 K plus the solar term), the same for every case:
// only the predicted coherent signal decides saturation.
const std::vector<float> kRadiance = {10.0f, 9.0f, 8.0f};

TEST_P(CoherentOnPath, ExactAndNearSpecularFlagOutsideDoesNot) {
  const CoherentFixture cf;
  const Corrector k(cf.fx.table, GetParam());
  Out o;
  const double edge_deg = cf.edge() / kDeg;
  const double full_deg = (kSunAngularRadiusRad + 2 * cf.margin - 0.5 * cf.ifov) / kDeg;
  // Exact specular and inside the image by the pixel's radius: full overlap, predicted
  // tau L_sun C_b = 1200, 80, 0 against L_sat - L_path = 39.6, 39.7, 39.5: bands 0 and 1
  // saturated (NaN, kFlagSaturated), band 2 corrected.
  for (const double off_deg : {0.0, 0.5 * full_deg, 0.99 * full_deg}) {
    const PixelGeometry g = geometry_from_angles_deg(30, 30 + off_deg, 180);
    const std::uint32_t f = k.correct_pixel(kRadiance, g, 1, o.view());
    EXPECT_NE(f & kFlagCoherentGlint, 0u) << off_deg;
    EXPECT_NE(f & kFlagSaturated, 0u) << off_deg;
    EXPECT_TRUE(std::isnan(o.t[0]) && std::isnan(o.e[0])) << off_deg;
    EXPECT_TRUE(std::isnan(o.t[1])) << off_deg;
    EXPECT_TRUE(std::isfinite(o.e[2])) << off_deg;
  }
  // Out of the plane by the same angle (the cone test is about the angle, not its direction):
  // w_s rotated about mirror(w_i) by a small azimuth step still inside.
  {
    const PixelGeometry g =
        geometry_from_angles_deg(30, 30, 180 - 0.5 * full_deg / std::sin(30 * kDeg));
    EXPECT_NE(k.correct_pixel(kRadiance, g, 1, o.view()) & kFlagCoherentGlint, 0u);
  }
  // At the margin's edge (a sliver of overlap): flagged, but the predicted signal of a
  // sliver (fraction ~1e-4: 0.1 and 0.01) saturates no band.
  {
    const PixelGeometry g = geometry_from_angles_deg(30, 30 + edge_deg * (1 - 1e-3), 180);
    const double frac = coherent_glint_fraction(
        mirror_angle_rad(g.cos_theta_i, g.sin_theta_i, g.cos_theta_s, g.vx, g.vy), 0.5 * cf.ifov,
        kSunAngularRadiusRad + 2 * cf.margin);
    ASSERT_GT(frac, 0.0);
    ASSERT_LT(frac * cf.sun_at_sensor * cf.c[0], 39.0);
    const std::uint32_t f = k.correct_pixel(kRadiance, g, 1, o.view());
    EXPECT_NE(f & kFlagCoherentGlint, 0u);
    EXPECT_EQ(f & kFlagSaturated, 0u);
    for (std::size_t b = 0; b < 3; ++b) EXPECT_TRUE(std::isfinite(o.e[b])) << b;
  }
  // Just outside: no overlap, no flag, the same result as a table without a coherent part.
  {
    const PixelGeometry g = geometry_from_angles_deg(30, 30 + edge_deg * (1 + 1e-3), 180);
    const Fixture without;
    const Corrector plain(without.table, GetParam());
    Out p;
    const std::uint32_t f = k.correct_pixel(kRadiance, g, 1, o.view());
    EXPECT_EQ(f & kFlagCoherentGlint, 0u);
    EXPECT_EQ(f, plain.correct_pixel(kRadiance, g, 1, p.view()));
    for (std::size_t b = 0; b < 3; ++b) {
      EXPECT_EQ(std::bit_cast<std::uint32_t>(o.t[b]), std::bit_cast<std::uint32_t>(p.t[b]));
      EXPECT_EQ(std::bit_cast<std::uint32_t>(o.e[b]), std::bit_cast<std::uint32_t>(p.e[b]));
    }
  }
  // The sun hidden by the terrain or below the horizon: no mirror image.
  PixelInputs in;
  in.geometry = geometry_from_angles_deg(30, 30, 180);
  in.material = 1;
  in.sun_blocked = true;
  EXPECT_EQ(k.correct_pixel(kRadiance, in, o.view()) & kFlagCoherentGlint, 0u);
}

TEST_P(CoherentOnPath, MaterialsWithoutACoherentPartNeverFlag) {
  const CoherentFixture cf;
  const Corrector k(cf.fx.table, GetParam());
  Out o;
  for (const std::uint32_t m : {0u, 2u})
    for (const double t : {20.0, 30.0, 40.0}) {
      const PixelGeometry g = geometry_from_angles_deg(t, t, 180);
      EXPECT_EQ(k.correct_pixel(kRadiance, g, m, o.view()) & kFlagCoherentGlint, 0u) << m << t;
    }
}

TEST(CoherentGlint, TheSectionsRoundTripAndA1xFileHasNoGlintTest) {
  const CoherentFixture cf;
  const std::vector<std::uint8_t> bytes = table_writer(cf.fx.table).serialize();
  const CorrectionTable back = load_table(lut::LutFile::parse(bytes, "mem.lut"));
  ASSERT_TRUE(back.materials[1].has_coherent());
  EXPECT_FALSE(back.materials[0].has_coherent());
  EXPECT_EQ(back.coherent.ifov_rad, cf.ifov);
  EXPECT_EQ(back.coherent.normal_margin_rad, cf.margin);
  EXPECT_NEAR(back.materials[1].coherent.value(2, 1), 0.02, 1e-9);
  EXPECT_NEAR(back.coherent.sun_at_sensor.value(0, 0), 4000.0, 1e-6);
  Out o;
  const PixelGeometry spec = geometry_from_angles_deg(30, 30, 180);
  EXPECT_NE(Corrector(back).correct_pixel(kRadiance, spec, 1, o.view()) & kFlagCoherentGlint, 0u);

  // The same bytes labelled 1.1 (header checksum recomputed): one path, no coherent part.
  std::vector<std::uint8_t> old = bytes;
  lut::store_le<std::uint16_t>(old.data() + 8, 1);
  lut::store_le<std::uint16_t>(old.data() + 10, 1);
  lut::store_le<std::uint32_t>(old.data() + 60, lut::crc32(std::span(old).first(60)));
  const CorrectionTable v1 = load_table(lut::LutFile::parse(old, "old.lut"));
  EXPECT_FALSE(v1.materials[1].has_coherent());
  const std::uint32_t f = Corrector(v1).correct_pixel(kRadiance, spec, 1, o.view());
  EXPECT_EQ(f & (kFlagCoherentGlint | kFlagSaturated), 0u);
  for (std::size_t b = 0; b < 3; ++b) EXPECT_TRUE(std::isfinite(o.e[b]));

  // Refusals: a coefficient outside [0, 1], a coherent part without an IFOV.
  CoherentFixture bad;
  bad.fx.table.materials[1].coherent = ScaledColumns::encode(5, 3, std::vector<double>(15, 1.5));
  EXPECT_THROW(validate_table(bad.fx.table, "bad"), lut::FormatError);
  CoherentFixture no_ifov;
  no_ifov.fx.table.coherent.ifov_rad = 0;
  EXPECT_THROW(validate_table(no_ifov.fx.table, "bad"), lut::FormatError);
}

}  // namespace
}  // namespace brdf::rt
