// The correction kernel (lut/runtime/kernel.h) against the closed forms behind a hand-built
// table (kernel_fixture.h): solar term, emissivity, inversion of eqs 2-3, glint fraction,
// Lambertian difference, every flag, table edges, exact specular, and the file round trip.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "kernel_fixture.h"
#include "lut/runtime/kernel.h"

namespace brdf::rt {
namespace {

using testing::bt_ld;
using testing::Fixture;
using testing::kDeg;
using testing::kPi;
using testing::planck_ld;

struct Truth {
  double ls, eps;
};

Truth truth(const Fixture& fx, std::uint32_t m, std::size_t b, const PixelGeometry& g) {
  switch (m) {
    case 0: return {fx.sun[b] * fx.paint_rho[b] / kPi * g.cos_theta_i, 1.0 - fx.paint_rho[b]};
    case 1:
      return {fx.gloss_solar(b, g.theta_i_rad, g.p(), g.q()), Fixture::gloss_eps(g.theta_s_rad)};
    default: return {0.0, fx.dropped_eps};
  }
}

struct Out {
  std::vector<float> e = std::vector<float>(3), t = std::vector<float>(3),
                     gl = std::vector<float>(3), d = std::vector<float>(3);
  PixelOutputs view() { return {e, t, gl, d}; }
};

// Forward model eqs 2-3 (double) rounded to the kernel's float32 input.
std::vector<float> forward(const Fixture& fx, std::uint32_t m, const PixelGeometry& g, double T) {
  std::vector<float> lp;
  for (std::size_t b = 0; b < 3; ++b) {
    const Truth tr = truth(fx, m, b, g);
    const double lb = planck_ld(fx.table.center_um[b], T);
    lp.push_back(static_cast<float>(fx.tau[b] * (tr.ls + tr.eps * lb + (1 - tr.eps) * fx.down[b]) +
                                    fx.path[b]));
  }
  return lp;
}

// The tests below run on every kernel path this CPU runs (kernel.h: KernelPath): the portable
// loops everywhere, the x86-64-v3 intrinsics where the CPU has AVX2 and FMA, the x86-64-v4 ones
// where it has AVX-512.
class KernelOnPath : public ::testing::TestWithParam<KernelPath> {};

std::vector<KernelPath> paths_here() {
  std::vector<KernelPath> p;
  for (const KernelPath k : {KernelPath::kPortable, KernelPath::kX86V3, KernelPath::kX86V4})
    if (kernel_path_available(k)) p.push_back(k);
  return p;
}

INSTANTIATE_TEST_SUITE_P(Paths, KernelOnPath, ::testing::ValuesIn(paths_here()),
                         [](const ::testing::TestParamInfo<KernelPath>& i) {
                           std::string name = kernel_path_name(i.param);
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST_P(KernelOnPath, BrightnessNodesExactAndInterpolationWithinBound) {
  const Fixture fx;
  const Corrector k(fx.table, GetParam());
  // At a node the stored UQ16.16 value comes back (float32 of it).
  for (std::uint32_t j = 0; j < fx.table.bt.count[1]; j += 37) {
    const float L = bt_node_radiance(fx.table.bt, 1, j);
    bool out = true;
    const float T = k.brightness_temperature(1, L, &out);
    EXPECT_FALSE(out);
    EXPECT_EQ(T, static_cast<float>(fx.table.bt.values[fx.table.bt.offset[1] + j] / 65536.0));
  }
  // Between nodes: linear interpolation in radiance with 64 segments per octave. Bound:
  // (r^2 / 8) max L^2 |T''(L)|, r = 1/64 the largest relative node spacing; from eq 5 (Wien
  // form) L^2 |T''| = (T / x)(1 - 2 / x), x = c2 / (lambda T), largest at the hot end: 49 K at
  // 8-10 um, 400 K -> 1.5e-3 K. float32 output adds <= 3e-5 K. Limit 1.7e-3 K.
  for (std::size_t b = 0; b < 3; ++b) {
    double worst = 0;
    for (double T = 200; T <= 400; T += 0.0731) {
      const double L = planck_ld(fx.table.center_um[b], T);
      const float Lf = static_cast<float>(L);
      const double T_table = k.brightness_temperature(static_cast<std::uint32_t>(b), Lf);
      worst = std::max(worst, std::abs(T_table - bt_ld(fx.table.center_um[b], Lf)));
    }
    EXPECT_LT(worst, 1.7e-3) << "band " << b;
  }
  // Out of range: below, above, zero, negative, NaN, inf.
  bool out = false;
  EXPECT_TRUE(
      std::isnan(k.brightness_temperature(0, static_cast<float>(planck_ld(8.0, 140)), &out)));
  EXPECT_TRUE(out);
  for (const float bad :
       {static_cast<float>(planck_ld(8.0, 460)), 0.0f, -1.0f,
        std::numeric_limits<float>::quiet_NaN(), std::numeric_limits<float>::infinity(),
        std::numeric_limits<float>::denorm_min()}) {
    out = false;
    EXPECT_TRUE(std::isnan(k.brightness_temperature(0, bad, &out))) << bad;
    EXPECT_TRUE(out) << bad;
  }
}

// The solar term of the log2-domain table against its closed form: basis, weights and
// offsets are polynomials of degree <= 2 per axis, so the error is quantization (2^-31 of each
// column's peak), exp2_approx (1e-8) and the float32 output (6e-8): bound 3e-7 relative.
TEST_P(KernelOnPath, SolarTableMatchesClosedFormIncludingEdgesAndSpecular) {
  const Fixture fx;
  const Corrector k(fx.table, GetParam());
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ui(20, 50), us(0, 40), up(0, 360);
  std::vector<PixelGeometry> gs;
  for (int i = 0; i < 2000; ++i) gs.push_back(geometry_from_angles_deg(ui(rng), us(rng), up(rng)));
  // Hard corners: exact specular (v = (-sin theta_i, 0)), domain corners, in-plane (v_y = 0).
  for (const double ti : {20.0, 35.0, 50.0}) {
    gs.push_back(geometry_from_angles_deg(ti, std::min(ti, 40.0), 180.0));
    gs.push_back(geometry_from_angles_deg(ti, 40.0, 0.0));
    gs.push_back(geometry_from_angles_deg(ti, 40.0, 90.0));
    gs.push_back(geometry_from_angles_deg(ti, 0.0, 0.0));
  }
  std::vector<float> ls(3);
  double worst = 0;
  for (const auto& g : gs) {
    k.solar_radiance(g, 1, ls);
    for (std::size_t b = 0; b < 3; ++b) {
      const double ref = fx.gloss_solar(b, g.theta_i_rad, g.p(), g.q());
      worst = std::max(worst, std::abs(static_cast<double>(ls[b]) - ref) / ref);
    }
  }
  EXPECT_LT(worst, 3e-7);
  // Exact specular at theta_i = 30 deg: v = (-0.5, 0), (p, q) = (0, 0), c0 = 0, so
  // L_S = 2^(off + theta_i v1).
  const PixelGeometry spec = geometry_from_angles_deg(30.0, 30.0, 180.0);
  EXPECT_NEAR(spec.vx, -0.5, 1e-15);
  EXPECT_NEAR(spec.p(), 0.0, 1e-15);
  EXPECT_NEAR(spec.q(), 0.0, 1e-15);
  k.solar_radiance(spec, 1, ls);
  const double expected = std::exp2(1.0 + 30 * kDeg * 0.5) - fx.floor;
  EXPECT_NEAR(ls[0], expected, 3e-7 * expected);
}

TEST_P(KernelOnPath, EmissivityTableIsExactForLinearData) {
  const Fixture fx;
  const Corrector k(fx.table, GetParam());
  std::vector<float> e(3);
  for (double ts = 0; ts <= 40; ts += 0.7) {
    k.emissivity(geometry_from_angles_deg(30, ts, 10), 1, e);
    EXPECT_NEAR(e[1], Fixture::gloss_eps(ts * kDeg), 1e-8) << ts;
  }
}

// Inversion of eqs 2-3: the recovered temperature equals the temperature the radiance was
// made from, to the brightness table's bound (1.5e-3 K) plus float32 rounding amplified by
// 1/eps (gloss: eps >= 0.03): 2e-3 K in all.
TEST_P(KernelOnPath, RecoversTheTemperatureTheRadianceWasMadeFrom) {
  const Fixture fx;
  const Corrector k(fx.table, GetParam());
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> ui(20, 50), us(0, 40), up(0, 360), ut(250, 350);
  for (std::uint32_t m = 0; m < 3; ++m) {
    double worst = 0, worst_glint = 0, worst_emis = 0;
    for (int i = 0; i < 3000; ++i) {
      const PixelGeometry g = geometry_from_angles_deg(ui(rng), us(rng), up(rng));
      const double T = ut(rng);
      const auto lp = forward(fx, m, g, T);
      Out o;
      const std::uint32_t flags = k.correct_pixel(lp, g, m, o.view());
      // Only information flags: glint, and the Lambertian treatment leaving the table (it
      // overestimates T by far near the glossy lobe).
      ASSERT_EQ(flags & ~std::uint32_t{kFlagGlint | kFlagLambertianRange}, 0u) << "material " << m;
      for (std::size_t b = 0; b < 3; ++b) {
        const Truth tr = truth(fx, m, b, g);
        worst = std::max(worst, std::abs(static_cast<double>(o.t[b]) - T));
        worst_glint =
            std::max(worst_glint, std::abs(static_cast<double>(o.gl[b]) -
                                           fx.tau[b] * tr.ls / static_cast<double>(lp[b])));
        const double le = tr.eps * planck_ld(fx.table.center_um[b], T);
        worst_emis = std::max(worst_emis, std::abs(static_cast<double>(o.e[b]) - le) / le);
      }
    }
    EXPECT_LT(worst, 2e-3) << "material " << m;
    EXPECT_LT(worst_glint, 1e-6) << "material " << m;
    EXPECT_LT(worst_emis, 2e-5) << "material " << m;
  }
}

// Lambertian difference: for the Lambertian paint it is zero (to float rounding: 1e-4 K);
// for the glossy material it equals T(Lambertian inversion) - T_o from the closed forms.
TEST_P(KernelOnPath, LambertianDifference) {
  const Fixture fx;
  const Corrector k(fx.table, GetParam());
  Out o;
  const PixelGeometry g = geometry_from_angles_deg(35, 30, 175);  // near specular
  k.correct_pixel(forward(fx, 0, g, 300), g, 0, o.view());
  for (std::size_t b = 0; b < 3; ++b) EXPECT_NEAR(o.d[b], 0.0, 1e-4);
  const auto lp = forward(fx, 1, g, 300);
  k.correct_pixel(lp, g, 1, o.view());
  for (std::size_t b = 0; b < 3; ++b) {
    const Truth tr = truth(fx, 1, b, g);
    const double rho = 1 - tr.eps;
    const double lq = (static_cast<double>(lp[b]) - fx.path[b]) / fx.tau[b];
    const double lb_lamb = (lq - fx.sun[b] * g.cos_theta_i * rho / kPi - rho * fx.down[b]) / tr.eps;
    const double expected = bt_ld(fx.table.center_um[b], lb_lamb) - 300.0;
    EXPECT_GT(expected, 1.0);  // the glossy lobe is far from Lambertian here
    EXPECT_NEAR(o.d[b], expected, 2e-3) << b;
  }
}

// The fixture's three bands repeated to n bands (band b of the result is band b % 3): the
// kernel runs bands in blocks of eight with a partial last block, so a 19-band table has two
// whole blocks and a tail of three.
ScaledColumns repeat_columns(const ScaledColumns& s, std::uint32_t n) {
  ScaledColumns r;
  r.rows = s.rows;
  r.cols = n;
  for (std::uint32_t c = 0; c < n; ++c) r.frac_bits.push_back(s.frac_bits[c % s.cols]);
  for (std::uint32_t row = 0; row < s.rows; ++row)
    for (std::uint32_t c = 0; c < n; ++c)
      r.raw.push_back(s.raw[std::size_t{row} * s.cols + c % s.cols]);
  return r;
}
CorrectionTable repeat_bands(const CorrectionTable& t, std::uint32_t n) {
  CorrectionTable w = t;
  const std::uint32_t nb = t.bands();
  w.center_um.clear();
  w.fwhm_um.clear();
  w.bt.first.clear();
  w.bt.count.clear();
  w.bt.offset.clear();
  w.atmosphere.rows = n;
  w.atmosphere.raw.clear();
  for (std::uint32_t b = 0; b < n; ++b) {
    const std::uint32_t s = b % nb;
    w.center_um.push_back(t.center_um[s]);
    w.fwhm_um.push_back(t.fwhm_um[s]);
    w.bt.first.push_back(t.bt.first[s]);
    w.bt.count.push_back(t.bt.count[s]);
    w.bt.offset.push_back(t.bt.offset[s]);  // the same nodes
    for (std::uint32_t c = 0; c < kAtmosphereColumns; ++c)
      w.atmosphere.raw.push_back(t.atmosphere.raw[std::size_t{s} * kAtmosphereColumns + c]);
  }
  for (MaterialTable& m : w.materials) {
    if (m.solar == SolarKind::kLambertian) m.lambertian = repeat_columns(m.lambertian, n);
    if (m.solar == SolarKind::kTable) {
      m.weights = repeat_columns(m.weights, n);
      m.offset = repeat_columns(m.offset, n);
    }
    m.eps = repeat_columns(m.eps, n);
  }
  return w;
}

// The Lambertian brightness lookup (at L_b + (L_S - L_S,lamb) / eps) against the closed form,
// band by band, in pixels whose lanes mix the three cases the x86 paths treat apart: the
// Lambertian radiance in the emission radiance's own table segment (the paint: its L_S is the
// Lambertian one), in another segment inside the table (the gloss off its lobe), and outside
// the table (flagged, NaN). Each band gets its own temperature, so every 8- or 16-lane block
// mixes the cases; the test counts that every case occurred. A lookup that read another
// segment's nodes would be off by about one segment's temperature step (~0.7 K here).
TEST_P(KernelOnPath, LambertianLookupIsRightInItsOwnSegmentAnotherOneAndOutside) {
  const Fixture fx;
  constexpr std::uint32_t kBands = 35;  // two 16-band vectors (four 8-band blocks) and a tail
  const CorrectionTable table = repeat_bands(fx.table, kBands);
  const Corrector k(table, GetParam());
  const std::uint32_t shift = table.bt.segment_shift;
  const auto segment = [&](double L) {
    return std::bit_cast<std::uint32_t>(static_cast<float>(L)) >> shift;
  };
  // The case of a radiance with no doubt about it: its segment the same at +-1e-4 relative.
  const auto firm_segment = [&](double L, std::uint32_t* s) {
    *s = segment(L);
    return segment(L * (1 - 1e-4)) == *s && segment(L * (1 + 1e-4)) == *s;
  };
  std::mt19937_64 rng(53);
  std::uniform_real_distribution<double> ui(22, 48), us(0, 38), up(0, 360), ut(230, 370);
  std::size_t same = 0, other = 0, outside = 0;
  std::vector<float> lp(kBands), e(kBands), t(kBands), gl(kBands), d(kBands);
  for (int i = 0; i < 900; ++i) {
    const std::uint32_t m = static_cast<std::uint32_t>(i % 3);
    const PixelGeometry g = geometry_from_angles_deg(ui(rng), us(rng), up(rng));
    std::vector<double> lb(kBands), lbl(kBands);
    for (std::uint32_t b = 0; b < kBands; ++b) {
      const std::uint32_t s = b % 3;
      const double T = ut(rng);
      lp[b] = forward(fx, m, g, T)[s];
      const Truth tr = truth(fx, m, s, g);
      lb[b] = planck_ld(fx.table.center_um[s], T);
      lbl[b] = lb[b] + (tr.ls - fx.sun[s] * g.cos_theta_i / kPi * (1 - tr.eps)) / tr.eps;
    }
    const std::uint32_t flags = k.correct_pixel(lp, g, m, {e, t, gl, d});
    for (std::uint32_t b = 0; b < kBands; ++b) {
      const std::uint32_t s = b % 3;
      const double lo = bt_node_radiance(table.bt, s, 0),
                   hi = bt_node_radiance(table.bt, s, table.bt.count[s] - 1);
      std::uint32_t seg_b = 0, seg_l = 0;
      if (!firm_segment(lb[b], &seg_b) || !firm_segment(lbl[b], &seg_l)) continue;
      if (lbl[b] < lo * (1 - 1e-4) || lbl[b] > hi * (1 + 1e-4)) {
        EXPECT_TRUE(std::isnan(d[b]))
            << "pixel " << i << " band " << b << ": L_b,lamb " << lbl[b] << " outside";
        EXPECT_NE(flags & kFlagLambertianRange, 0u) << "pixel " << i;
        ++outside;
        continue;
      }
      if (lbl[b] < lo * (1 + 1e-4) || lbl[b] > hi * (1 - 1e-4)) continue;  // at a table end
      const double um = fx.table.center_um[s];
      EXPECT_NEAR(d[b], bt_ld(um, lbl[b]) - bt_ld(um, lb[b]), 3e-3)
          << "material " << m << " pixel " << i << " band " << b << " segments " << seg_b << ", "
          << seg_l;
      ++(seg_l == seg_b ? same : other);
    }
  }
  EXPECT_GT(same, 500u);
  EXPECT_GT(other, 500u);
  EXPECT_GT(outside, 500u);
  std::printf("Lambertian lookups: %zu in the emission segment, %zu in another, %zu outside\n",
              same, other, outside);
}

// Every band gets its own result whichever block it falls in: the 19-band kernel's outputs at
// band b are the 3-band kernel's at band b % 3 (to float rounding, 1e-6 relative: the blocks
// may be evaluated with different instructions than the tail), a flag raised by one band
// only is raised by the pixel, padding lanes raise none, and a saturated band inside a whole
// block gets NaN while its neighbours do not.
TEST_P(KernelOnPath, EveryBlockAndTheTailGiveEachBandItsOwnResult) {
  const Fixture fx;
  const CorrectionTable wide_table = repeat_bands(fx.table, 19);
  validate_table(wide_table, "19-band table");
  const Corrector narrow(fx.table, GetParam()), wide(wide_table, GetParam());
  ASSERT_EQ(wide.bands(), 19u);
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> ui(20, 50), us(0, 40), up(0, 360), ut(250, 350);
  const auto close = [](float a, float b) {
    if (std::isnan(a) || std::isnan(b)) return std::isnan(a) && std::isnan(b);
    return std::abs(a - b) <= 1e-6f * std::max(1.0f, std::abs(b));
  };
  for (std::uint32_t m = 0; m < 3; ++m) {
    for (int i = 0; i < 300; ++i) {
      const PixelGeometry g = geometry_from_angles_deg(ui(rng), us(rng), up(rng));
      const auto lp3 = forward(fx, m, g, ut(rng));
      std::vector<float> lp(19);
      for (std::size_t b = 0; b < 19; ++b) lp[b] = lp3[b % 3];
      Out o3;
      std::vector<float> e(19), t(19), gl(19), d(19);
      const std::uint32_t f3 = narrow.correct_pixel(lp3, g, m, o3.view());
      const std::uint32_t f19 = wide.correct_pixel(lp, g, m, {e, t, gl, d});
      ASSERT_EQ(f19, f3) << "material " << m << " pixel " << i;
      for (std::size_t b = 0; b < 19; ++b) {
        ASSERT_TRUE(close(e[b], o3.e[b % 3]))
            << "band " << b << ": " << e[b] << " vs " << o3.e[b % 3];
        ASSERT_TRUE(close(t[b], o3.t[b % 3]))
            << "band " << b << ": " << t[b] << " vs " << o3.t[b % 3];
        ASSERT_TRUE(close(gl[b], o3.gl[b % 3])) << "band " << b;
        ASSERT_TRUE(close(d[b], o3.d[b % 3])) << "band " << b;
      }
    }
  }
  // One saturated band (9: the second block) and one NaN band (18: the tail).
  const PixelGeometry g = geometry_from_angles_deg(30, 20, 90);
  const auto lp3 = forward(fx, 2, g, 300);
  std::vector<float> lp(19), e(19), t(19), gl(19), d(19);
  for (std::size_t b = 0; b < 19; ++b) lp[b] = lp3[b % 3];
  EXPECT_EQ(wide.correct_pixel(lp, g, 2, {e, t, gl, d}), 0u);
  lp[9] = 41.0f;  // above sat = 40
  EXPECT_EQ(wide.correct_pixel(lp, g, 2, {e, t, gl, d}), std::uint32_t{kFlagSaturated});
  lp[18] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_EQ(wide.correct_pixel(lp, g, 2, {e, t, gl, d}),
            std::uint32_t{kFlagSaturated | kFlagInvalidInput});
  for (std::size_t b = 0; b < 19; ++b) {
    const bool bad = b == 9 || b == 18;
    EXPECT_EQ(std::isnan(e[b]), bad) << b;
    EXPECT_EQ(std::isnan(t[b]), bad) << b;
    EXPECT_EQ(std::isnan(gl[b]), bad) << b;
    EXPECT_EQ(std::isnan(d[b]), bad) << b;
  }
}

TEST_P(KernelOnPath, FlagsEveryInvalidCaseAndNeverClampsSilently) {
  const Fixture fx;
  const Corrector k(fx.table, GetParam());
  Out o;
  const PixelGeometry g = geometry_from_angles_deg(30, 20, 90);
  auto lp = forward(fx, 2, g, 300);
  EXPECT_EQ(k.correct_pixel(lp, g, 2, o.view()), 0u);

  // Domain edges: exactly on the edge is inside; beyond is flagged, outputs still finite.
  EXPECT_EQ(
      k.correct_pixel(lp, geometry_from_angles_deg(50, 40, 0), 1, o.view()) & kFlagOutsideDomain,
      0u);
  EXPECT_EQ(
      k.correct_pixel(lp, geometry_from_angles_deg(20, 0, 0), 1, o.view()) & kFlagOutsideDomain,
      0u);
  const PixelGeometry beyond = geometry_from_angles_deg(50.2, 20, 0);
  EXPECT_NE(k.correct_pixel(forward(fx, 1, beyond, 300), beyond, 1, o.view()) & kFlagOutsideDomain,
            0u);
  EXPECT_TRUE(std::isfinite(o.t[0]));  // evaluated at the clamped edge, flagged
  EXPECT_NEAR(o.t[0], 300.0, 1.0);
  EXPECT_NE(
      k.correct_pixel(lp, geometry_from_angles_deg(30, 40.1, 0), 2, o.view()) & kFlagOutsideDomain,
      0u);
  EXPECT_NE(
      k.correct_pixel(lp, geometry_from_angles_deg(19.9, 20, 0), 0, o.view()) & kFlagOutsideDomain,
      0u);

  // Saturation: L_p >= L_sat in one band -> that band NaN, the others valid.
  auto sat = lp;
  sat[1] = 40.0f;
  EXPECT_EQ(k.correct_pixel(sat, g, 2, o.view()), std::uint32_t{kFlagSaturated});
  EXPECT_TRUE(std::isnan(o.t[1]));
  EXPECT_TRUE(std::isnan(o.e[1]));
  EXPECT_FALSE(std::isnan(o.t[0]));
  // A saturated 16-bit count calibrated to a huge radiance is the same case.
  sat[1] = 65535.0f;
  EXPECT_EQ(k.correct_pixel(sat, g, 2, o.view()), std::uint32_t{kFlagSaturated});

  // Invalid input: NaN, inf, negative radiance; unknown material; short spans.
  for (const float bad :
       {std::numeric_limits<float>::quiet_NaN(), -1.0f, std::numeric_limits<float>::infinity()}) {
    auto b = lp;
    b[2] = bad;
    EXPECT_EQ(k.correct_pixel(b, g, 2, o.view()), std::uint32_t{kFlagInvalidInput}) << bad;
    EXPECT_TRUE(std::isnan(o.t[2]));
  }
  EXPECT_EQ(k.correct_pixel(lp, g, 3, o.view()), std::uint32_t{kFlagInvalidInput});
  EXPECT_EQ(k.correct_pixel(std::span<const float>(lp.data(), 2), g, 2, o.view()),
            std::uint32_t{kFlagInvalidInput});

  // Non-physical: a radiance below what downwelling reflection alone gives -> L_e < 0.
  std::vector<float> low = {0.41f, 0.31f, 0.51f};
  EXPECT_NE(k.correct_pixel(low, g, 2, o.view()) & kFlagNonPhysical, 0u);
  EXPECT_TRUE(std::isnan(o.t[0]));
  EXPECT_LT(o.e[0], 0.0f);

  // Temperature outside the brightness table (500 K object).
  EXPECT_NE(k.correct_pixel(forward(fx, 2, g, 500), g, 2, o.view()) & kFlagTemperatureRange, 0u);
  EXPECT_TRUE(std::isnan(o.t[0]));

  // View below the local horizon: no output at all.
  const double wi[3] = {0.5, 0, 0.866}, ws_below[3] = {0.5, 0, -0.1};
  EXPECT_EQ(k.correct_pixel(lp, prepare_geometry(wi, ws_below), 2, o.view()),
            std::uint32_t{kFlagViewBelowHorizon});
  EXPECT_TRUE(std::isnan(o.e[0]));

  // Sun below the local horizon: no solar term, temperature still recovered.
  const double wi_below[3] = {0.9, 0, -0.2}, ws[3] = {0.2, 0.1, 0.97};
  const PixelGeometry night = prepare_geometry(wi_below, ws);
  EXPECT_TRUE(night.sun_below_horizon);
  std::vector<float> lp_dark(3);  // eqs 2-3 without the solar term
  for (std::size_t b = 0; b < 3; ++b) {
    const double e = Fixture::gloss_eps(night.theta_s_rad);
    lp_dark[b] = static_cast<float>(
        fx.tau[b] * (e * planck_ld(fx.table.center_um[b], 300) + (1 - e) * fx.down[b]) +
        fx.path[b]);
  }
  EXPECT_EQ(k.correct_pixel(lp_dark, night, 1, o.view()), std::uint32_t{kFlagSunBelowHorizon});
  for (std::size_t b = 0; b < 3; ++b) EXPECT_NEAR(o.t[b], 300.0, 2e-3);
  EXPECT_EQ(o.gl[0], 0.0f);

  // Glint mask: near specular the glossy material's solar term exceeds 10% of L_p.
  const PixelGeometry spec = geometry_from_angles_deg(30, 30, 180);
  EXPECT_NE(k.correct_pixel(forward(fx, 1, spec, 300), spec, 1, o.view()) & kFlagGlint, 0u);
  EXPECT_GT(o.gl[0], 0.1f);
}

// The two inversion paths agree: the same flags and NaN pattern everywhere, hard inputs
// included (zero, negative, NaN, infinite, subnormal, saturated, exactly on a brightness node,
// beyond either end of the brightness table), and the same numbers to rounding. The x86-64-v3
// path contracts a * b + c into one FMA: L_e differs by a few float32 roundings of the terms
// that cancel in it (L_p' ~ L_S + rho L_down + eps L_B), amplified in T by 1/eps (>= 0.03 here)
// and the slope dT/dL; the bound is computed per sample. The solar and emissivity terms are
// double until the final rounding to float32: at most one float32 ulp apart; eps is a float32
// 4-point Lagrange sum (FMA or not: a few ulps of eps, the weights' absolute sum <= 1.63).
TEST(Kernel, PortableAndX86V3PathsAgree) {
  if (!kernel_path_available(KernelPath::kX86V3))
    GTEST_SKIP() << "this CPU does not run the x86-64-v3 kernel";
  const Fixture fx;
  const CorrectionTable table = repeat_bands(fx.table, 19);
  const Corrector portable(table, KernelPath::kPortable), v3(table, KernelPath::kX86V3);
  EXPECT_EQ(portable.path(), KernelPath::kPortable);
  EXPECT_EQ(v3.path(), KernelPath::kX86V3);
  std::mt19937_64 rng(31);
  std::uniform_real_distribution<double> ui(15, 55), us(0, 45), up(0, 360), ut(220, 380), u01(0, 1);
  const float hard[] = {0.0f,
                        -1.0f,
                        std::numeric_limits<float>::quiet_NaN(),
                        std::numeric_limits<float>::infinity(),
                        std::numeric_limits<float>::denorm_min(),
                        40.0f,  // = L_sat
                        bt_node_radiance(table.bt, 4, 0),
                        bt_node_radiance(table.bt, 4, table.bt.count[4] - 1),
                        bt_node_radiance(table.bt, 4, 17),
                        static_cast<float>(planck_ld(10.0, 140)),
                        static_cast<float>(planck_ld(10.0, 470))};
  constexpr float kEpsUlps = 8;
  const auto same_nan = [](float a, float b) { return std::isnan(a) == std::isnan(b); };
  const auto ulp_close = [](float a, float b) {
    return (std::isnan(a) && std::isnan(b)) || a == b || std::nextafter(a, b) == b;
  };
  std::size_t compared = 0, hard_pixels = 0;
  double worst_t = 0;
  std::vector<float> e[2], t[2], gl[2], d[2], ls[2], eps[2];
  for (int i = 0; i < 2; ++i) {
    e[i].resize(19), t[i].resize(19), gl[i].resize(19), d[i].resize(19), ls[i].resize(19),
        eps[i].resize(19);
  }
  for (std::uint32_t m = 0; m < 3; ++m) {
    for (int i = 0; i < 1500; ++i) {
      const PixelGeometry g = geometry_from_angles_deg(ui(rng), us(rng), up(rng));
      const auto lp3 = forward(fx, m, g, ut(rng));
      std::vector<float> lp(19);
      for (std::size_t b = 0; b < 19; ++b) lp[b] = lp3[b % 3];
      if (i % 3 == 0) {  // a third of the pixels get hard values in a few bands
        ++hard_pixels;
        for (int k = 0; k < 3; ++k)
          lp[std::size_t(u01(rng) * 19) % 19] = hard[std::size_t(u01(rng) * 11) % 11];
      }
      const std::uint32_t fp = portable.correct_pixel(lp, g, m, {e[0], t[0], gl[0], d[0]});
      const std::uint32_t fv = v3.correct_pixel(lp, g, m, {e[1], t[1], gl[1], d[1]});
      ASSERT_EQ(fv, fp) << "material " << m << " pixel " << i;
      portable.solar_radiance(g, m, ls[0]);
      v3.solar_radiance(g, m, ls[1]);
      portable.emissivity(g, m, eps[0]);
      v3.emissivity(g, m, eps[1]);
      for (std::size_t b = 0; b < 19; ++b) {
        ASSERT_TRUE(ulp_close(ls[1][b], ls[0][b]))
            << "L_S band " << b << ": " << ls[1][b] << " vs " << ls[0][b];
        ASSERT_LE(std::abs(eps[1][b] - eps[0][b]), kEpsUlps * 0x1p-24f * eps[0][b])
            << "eps band " << b;
        ASSERT_TRUE(same_nan(e[1][b], e[0][b]) && same_nan(t[1][b], t[0][b]) &&
                    same_nan(gl[1][b], gl[0][b]) && same_nan(d[1][b], d[0][b]))
            << "material " << m << " pixel " << i << " band " << b << " L_p " << lp[b];
        if (std::isnan(t[0][b])) continue;
        // Rounding bound: a few float32 roundings (4 x 2^-24) of the terms that cancel in L_e,
        // plus the two paths' eps difference (allowed below) through rho L_down; L_b = L_e / eps
        // then carries both relative errors; through the slope dT/dL of the brightness table at
        // L_b, plus four float32 ulps of T (the interpolation's own rounding).
        const double lq = (static_cast<double>(lp[b]) - fx.path[b % 3]) / fx.tau[b % 3];
        const double e_b = eps[0][b], d_eps = static_cast<double>(kEpsUlps) * 0x1p-24 * e_b;
        const double terms =
            std::abs(lq) + static_cast<double>(ls[0][b]) + (1 - e_b) * fx.down[b % 3];
        const double de = 4 * 0x1p-24 * terms + d_eps * fx.down[b % 3];
        const float lb = static_cast<float>(static_cast<double>(e[0][b]) / e_b), h = 1e-3f * lb;
        const double d_lb = de / e_b + static_cast<double>(lb) * d_eps / e_b;
        const double slope =
            std::abs(static_cast<double>(
                portable.brightness_temperature(static_cast<std::uint32_t>(b), lb + h) -
                portable.brightness_temperature(static_cast<std::uint32_t>(b), lb))) /
            static_cast<double>(h);
        const double tol_t =
            4 * 0x1p-24 * 400.0 + 2 * slope * d_lb;  // 2: the slope varies within a segment
        EXPECT_NEAR(e[1][b], e[0][b], de) << "band " << b;
        EXPECT_NEAR(t[1][b], t[0][b], tol_t) << "band " << b << " eps " << e_b;
        EXPECT_NEAR(gl[1][b], gl[0][b], 1e-6) << "band " << b;
        if (!std::isnan(d[0][b])) {
          EXPECT_NEAR(d[1][b], d[0][b], 2 * tol_t + 1e-4) << "band " << b;
        }
        worst_t = std::max(worst_t, std::abs(static_cast<double>(t[1][b] - t[0][b])));
        ++compared;
      }
    }
  }
  EXPECT_GT(hard_pixels, 1000u);
  EXPECT_GT(compared, 50000u);
  EXPECT_LT(worst_t, 2e-3);  // and in absolute terms far inside the 0.01 K budget
  // A path the CPU runs is accepted; the names are the ones tools print.
  EXPECT_STREQ(kernel_path_name(KernelPath::kPortable), "portable");
  EXPECT_STREQ(kernel_path_name(KernelPath::kX86V3), "x86-64-v3");
}

// The x86-64-v4 path runs the x86-64-v3 operations on wider vectors: the same bits, flags and
// NaN patterns, for band counts that fill whole 16-band vectors, end in a partial one, or are
// shorter than one (19 = 16 + 3, 16, 33, 5), hard inputs included.
TEST(Kernel, X86V4IsBitIdenticalToX86V3) {
  if (!kernel_path_available(KernelPath::kX86V4))
    GTEST_SKIP() << "this CPU does not run the x86-64-v4 kernel";
  const Fixture fx;
  const float hard[] = {0.0f,
                        -1.0f,
                        std::numeric_limits<float>::quiet_NaN(),
                        std::numeric_limits<float>::infinity(),
                        std::numeric_limits<float>::denorm_min(),
                        40.0f,
                        bt_node_radiance(fx.table.bt, 1, 0),
                        static_cast<float>(planck_ld(10.0, 140)),
                        static_cast<float>(planck_ld(10.0, 470))};
  const auto same_bits = [](const std::vector<float>& a, const std::vector<float>& b) {
    return std::memcmp(a.data(), b.data(), a.size() * sizeof(float)) == 0;
  };
  std::size_t compared = 0;
  for (const std::uint32_t nb : {19u, 16u, 33u, 5u}) {
    const CorrectionTable table = repeat_bands(fx.table, nb);
    const Corrector v3(table, KernelPath::kX86V3), v4(table, KernelPath::kX86V4);
    EXPECT_EQ(v4.path(), KernelPath::kX86V4);
    std::mt19937_64 rng(47 + nb);
    std::uniform_real_distribution<double> ui(15, 55), us(0, 45), up(0, 360), ut(220, 380),
        u01(0, 1);
    std::vector<float> out[2][6];
    for (auto& side : out)
      for (auto& v : side) v.assign(nb, 0.0f);
    for (std::uint32_t m = 0; m < 3; ++m)
      for (int i = 0; i < 600; ++i) {
        const PixelGeometry g = geometry_from_angles_deg(ui(rng), us(rng), up(rng));
        const auto lp3 = forward(fx, m, g, ut(rng));
        std::vector<float> lp(nb);
        for (std::size_t b = 0; b < nb; ++b) lp[b] = lp3[b % 3];
        if (i % 3 == 0)
          for (int k = 0; k < 3; ++k)
            lp[std::size_t(u01(rng) * nb) % nb] = hard[std::size_t(u01(rng) * 9) % 9];
        const std::uint32_t f3 =
            v3.correct_pixel(lp, g, m, {out[0][0], out[0][1], out[0][2], out[0][3]});
        const std::uint32_t f4 =
            v4.correct_pixel(lp, g, m, {out[1][0], out[1][1], out[1][2], out[1][3]});
        ASSERT_EQ(f4, f3) << nb << " bands, material " << m << " pixel " << i;
        v3.solar_radiance(g, m, out[0][4]);
        v4.solar_radiance(g, m, out[1][4]);
        v3.emissivity(g, m, out[0][5]);
        v4.emissivity(g, m, out[1][5]);
        for (int q = 0; q < 6; ++q)
          ASSERT_TRUE(same_bits(out[0][q], out[1][q]))
              << nb << " bands, output " << q << ", pixel " << i;
        ++compared;
      }
  }
  EXPECT_EQ(compared, 4u * 3u * 600u);
}

// A path the build or the CPU does not run is refused with a clear message, never run; the
// default is the best path the CPU runs.
TEST(Kernel, AnUnknownOrUnavailablePathIsRefused) {
  const Fixture fx;
  try {
    const Corrector k(fx.table, static_cast<KernelPath>(7));
    ADD_FAILURE() << "an unknown kernel path was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "Corrector: unknown kernel path");
  }
  for (const KernelPath p : {KernelPath::kX86V3, KernelPath::kX86V4}) {
    if (kernel_path_available(p)) continue;
    try {
      const Corrector k(fx.table, p);
      ADD_FAILURE() << kernel_path_name(p) << " was accepted on a CPU that does not run it";
    } catch (const std::invalid_argument& e) {
      EXPECT_EQ(std::string(e.what()),
                std::string("Corrector: this CPU (or this build) does not run the ") +
                    kernel_path_name(p) + " kernel");
    }
  }
  const KernelPath best = kernel_path_available(KernelPath::kX86V4)   ? KernelPath::kX86V4
                          : kernel_path_available(KernelPath::kX86V3) ? KernelPath::kX86V3
                                                                      : KernelPath::kPortable;
  EXPECT_EQ(best_kernel_path(), best);
  EXPECT_EQ(Corrector(fx.table).path(), best);
  EXPECT_EQ(Corrector(fx.table, KernelPath::kPortable).path(), KernelPath::kPortable);
  EXPECT_STREQ(kernel_path_name(KernelPath::kX86V4), "x86-64-v4");
}

TEST(Kernel, NearlyNormalSunHasAnAzimuthFreeGeometry) {
  // Guard of prepare_geometry: w_i = normal -> phi_i = 0 is taken; v = surface projection of w_s.
  const double wi[3] = {0, 0, 1}, ws[3] = {0.3, -0.4, std::sqrt(1 - 0.25)};
  const PixelGeometry g = prepare_geometry(wi, ws);
  EXPECT_EQ(g.theta_i_rad, 0.0);
  EXPECT_NEAR(std::hypot(g.vx, g.vy), 0.5, 1e-15);
  EXPECT_FALSE(g.sun_below_horizon);
  // Zero vector: flagged as no geometry.
  const double zero[3] = {0, 0, 0};
  EXPECT_TRUE(prepare_geometry(zero, ws).view_below_horizon);
  // Directions of subnormal length (their reciprocal would overflow): the same geometry as the
  // unit vectors, to rounding.
  const double wi_tiny[3] = {3e-310, 1e-310, 2e-310}, ws_tiny[3] = {-1e-310, 2e-310, 4e-310};
  const double wi_unit[3] = {3, 1, 2}, ws_unit[3] = {-1, 2, 4};
  const PixelGeometry t = prepare_geometry(wi_tiny, ws_tiny),
                      r = prepare_geometry(wi_unit, ws_unit);
  EXPECT_NEAR(t.theta_i_rad, r.theta_i_rad, 1e-14);
  EXPECT_NEAR(t.theta_s_rad, r.theta_s_rad, 1e-14);
  EXPECT_NEAR(t.vx, r.vx, 1e-14);
  EXPECT_NEAR(t.vy, r.vy, 1e-14);
  EXPECT_FALSE(t.sun_below_horizon || t.view_below_horizon);
}

TEST(CorrectionFile, RoundTripIsBitExactAndRefusalsAreClear) {
  const Fixture fx;
  lut::FileWriter w = table_writer(fx.table);
  const auto bytes = w.serialize();
  const CorrectionTable t = load_table(lut::LutFile::parse(bytes, "fixture.lut"));
  ASSERT_EQ(t.materials.size(), 3u);
  EXPECT_EQ(t.materials[1].basis.raw, fx.table.materials[1].basis.raw);
  EXPECT_EQ(t.bt.values, fx.table.bt.values);
  EXPECT_EQ(t.materials[2].name, "dropped");
  // Same outputs from the loaded table.
  const Corrector a(fx.table), b(t);
  const PixelGeometry g = geometry_from_angles_deg(33, 21, 160);
  const auto lp = forward(fx, 1, g, 290);
  Out oa, ob;
  EXPECT_EQ(a.correct_pixel(lp, g, 1, oa.view()), b.correct_pixel(lp, g, 1, ob.view()));
  EXPECT_EQ(oa.t, ob.t);

  // Semantic refusals (a writer bug, not a transport error): each names what is wrong.
  Fixture bad;
  bad.table.materials[2].eps = ScaledColumns::encode(1, 3, {0.9, 1.5, 0.9});
  EXPECT_THAT([&] { table_writer(bad.table); },
              ::testing::ThrowsMessage<lut::FormatError>(::testing::HasSubstr("emissivity 1.5")));
  Fixture bad2;
  bad2.table.bt.values[bad2.table.bt.offset[1] + 5] = 0;
  EXPECT_THAT([&] { validate_table(bad2.table, "x.lut"); },
              ::testing::ThrowsMessage<lut::FormatError>(
                  "x.lut: brightness table of band 1 is not increasing at node 5"));
  Fixture bad3;
  bad3.table.materials[1].axis_p.hi = 0.1;
  EXPECT_THAT([&] { validate_table(bad3.table, "x.lut"); },
              ::testing::ThrowsMessage<lut::FormatError>(
                  ::testing::HasSubstr("does not cover the geometry domain")));
  // A file with a section missing is refused by name.
  lut::FileWriter partial;
  partial.add_text("META", "x");
  EXPECT_THROW(load_table(lut::LutFile::parse(partial.serialize(), "p.lut")), lut::FormatError);
}

}  // namespace
}  // namespace brdf::rt
