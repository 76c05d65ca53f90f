// The per-line correction (lut/line): both layouts give, pixel for pixel, the bits of a direct
// per-pixel call of the kernel written here (the reference: rt::prepare_geometry and
// Corrector::correct_pixel on each pixel's own contiguous bands), flags the caller set survive,
// and a line that does not fit the buffers is refused. Tolerance: zero (bit for bit).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "lut/line/line_correction.h"
#include "tests/firmware/firmware_fixture.h"

namespace brdf::line {
namespace {

using fw::fwtest::make_table;

// A line of `w` pixels x `nb` bands, pixel-interleaved: radiances of a ~300 K scene with a NaN
// and a negative sample, per-pixel view vectors across +-30 deg, materials alternating paint and
// metal, one unknown.
struct TestLine {
  std::size_t w, nb;
  std::vector<float> bip;
  std::vector<double> wi, ws;
  std::vector<std::uint32_t> material;
  std::vector<std::uint32_t> preset;
  std::vector<std::uint8_t> sun_blocked;  // empty: none
};

TestLine make_line(std::size_t w, std::size_t nb) {
  TestLine t{w, nb, {}, {}, {}, {}, {}, {}};
  t.bip.resize(w * nb);
  for (std::size_t x = 0; x < w; ++x)
    for (std::size_t b = 0; b < nb; ++b)
      t.bip[x * nb + b] = static_cast<float>(8.0 + 0.3 * std::sin(0.7 * x + 0.2 * b));
  t.bip[5 * nb + 1] = NAN;
  t.bip[9 * nb + 2] = -1.0f;
  for (std::size_t x = 0; x < w; ++x) {
    const double a = (-30.0 + 60.0 * x / (w - 1)) * M_PI / 180.0;
    t.ws.insert(t.ws.end(), {std::sin(a), 0.05, std::cos(a)});
    const double s = (20.0 + 0.5 * x) * M_PI / 180.0;
    t.wi.insert(t.wi.end(), {std::sin(s), 0.0, std::cos(s)});
    t.material.push_back(x == 11 ? 7u : static_cast<std::uint32_t>(x % 2));
    t.preset.push_back(x % 3 == 0 ? (1u << 9) : 0u);
  }
  return t;
}

struct Products {
  std::vector<float> emission, temperature, glint, delta;
  std::vector<std::uint32_t> flags;
  explicit Products(const TestLine& t)
      : emission(t.w * t.nb),
        temperature(t.w * t.nb),
        glint(t.w * t.nb),
        delta(t.w * t.nb),
        flags(t.preset) {}
  LineOutputs outputs() { return {emission, temperature, glint, delta, flags}; }
};

// The reference: the kernel called on each pixel directly (pixel-interleaved products).
Products reference(const rt::Corrector& c, const TestLine& t) {
  Products p(t);
  for (std::size_t x = 0; x < t.w; ++x) {
    const std::size_t o = x * t.nb;
    rt::PixelInputs in;
    in.geometry = rt::prepare_geometry(&t.wi[3 * x], &t.ws[3 * x]);
    in.material = t.material[x];
    in.sun_blocked = !t.sun_blocked.empty() && t.sun_blocked[x] != 0;
    p.flags[x] = t.preset[x] | c.correct_pixel(std::span<const float>(&t.bip[o], t.nb), in,
                                               {std::span<float>(&p.emission[o], t.nb),
                                                std::span<float>(&p.temperature[o], t.nb),
                                                std::span<float>(&p.glint[o], t.nb),
                                                std::span<float>(&p.delta[o], t.nb)});
  }
  return p;
}

bool same_bits(float a, float b) { return std::memcmp(&a, &b, sizeof a) == 0; }

// BIL value (b, x) against BIP.
void expect_same(const Products& ref, const Products& got, const TestLine& t, bool bil) {
  for (std::size_t x = 0; x < t.w; ++x) {
    EXPECT_EQ(ref.flags[x], got.flags[x]) << "pixel " << x;
    for (std::size_t b = 0; b < t.nb; ++b) {
      const std::size_t r = x * t.nb + b, g = bil ? b * t.w + x : r;
      ASSERT_TRUE(same_bits(ref.emission[r], got.emission[g])) << "emission x " << x << " b " << b;
      ASSERT_TRUE(same_bits(ref.temperature[r], got.temperature[g])) << x << " " << b;
      ASSERT_TRUE(same_bits(ref.glint[r], got.glint[g])) << x << " " << b;
      ASSERT_TRUE(same_bits(ref.delta[r], got.delta[g])) << x << " " << b;
    }
  }
}

TEST(LineCorrection, PixelInterleavedIsTheKernelPixelByPixel) {
  const rt::CorrectionTable table = make_table(12);
  const rt::Corrector corrector(table);
  const TestLine t = make_line(37, 12);  // 37: two full tiles of 16 and a tail of 5
  LineCorrector line(64, 12);
  Products got(t);
  LineInputs in{t.bip, Layout::kPixelInterleaved, t.wi.data(), true, t.ws.data(), t.material, {}};
  line.correct(corrector, 37, in, got.outputs());
  const Products ref = reference(corrector, t);
  expect_same(ref, got, t, false);
  // The invalid pixels are flagged and the presets kept.
  EXPECT_NE(got.flags[5] & rt::kFlagInvalidInput, 0u);
  EXPECT_NE(got.flags[11] & rt::kFlagInvalidInput, 0u);
  EXPECT_NE(got.flags[9] & (1u << 9), 0u);
}

TEST(LineCorrection, BandInterleavedIsTheKernelPixelByPixel) {
  const rt::CorrectionTable table = make_table(12);
  const rt::Corrector corrector(table);
  const TestLine t = make_line(37, 12);
  std::vector<float> bil(t.w * t.nb);
  for (std::size_t x = 0; x < t.w; ++x)
    for (std::size_t b = 0; b < t.nb; ++b) bil[b * t.w + x] = t.bip[x * t.nb + b];
  LineCorrector line(37, 12);
  Products got(t);
  LineInputs in{bil, Layout::kBandInterleaved, t.wi.data(), true, t.ws.data(), t.material, {}};
  line.correct(corrector, 37, in, got.outputs());
  expect_same(reference(corrector, t), got, t, true);
}

TEST(LineCorrection, OneSunAndOneMaterialForTheLine) {
  const rt::CorrectionTable table = make_table(8);
  const rt::Corrector corrector(table);
  TestLine t = make_line(20, 8);
  for (std::size_t x = 0; x < t.w; ++x) {
    for (std::size_t k = 0; k < 3; ++k) t.wi[3 * x + k] = t.wi[k];
    t.material[x] = 1;
  }
  const std::uint32_t metal = 1;
  LineCorrector line(20, 8);
  Products got(t);
  LineInputs in{t.bip,       Layout::kPixelInterleaved,
                t.wi.data(), false,
                t.ws.data(), std::span<const std::uint32_t>(&metal, 1),
                {}};
  // A line flag (the board's nav-extrapolated bit) reaches every pixel as a preset.
  in.line_flags = 1u << 13;
  line.correct(corrector, 20, in, got.outputs());
  TestLine with_line_flag = t;
  for (std::uint32_t& f : with_line_flag.preset) f |= 1u << 13;
  expect_same(reference(corrector, with_line_flag), got, t, false);
}

TEST(LineCorrection, SitePixelsReachTheKernel) {
  // The site's inputs: `none` (rt::kNoMaterial), the terrain shadow and an off-site preset, in
  // both layouts, against the kernel's PixelInputs filled here.
  const rt::CorrectionTable table = make_table(12);
  const rt::Corrector corrector(table);
  TestLine t = make_line(37, 12);
  t.sun_blocked.assign(t.w, 0);
  for (std::size_t x : {2u, 3u, 20u, 36u}) t.sun_blocked[x] = 1;
  for (std::size_t x : {4u, 17u}) t.material[x] = rt::kNoMaterial;
  t.preset[30] |= 1u << 16;
  const Products ref = reference(corrector, t);
  for (const bool bil : {false, true}) {
    std::vector<float> rad = t.bip;
    if (bil)
      for (std::size_t x = 0; x < t.w; ++x)
        for (std::size_t b = 0; b < t.nb; ++b) rad[b * t.w + x] = t.bip[x * t.nb + b];
    LineCorrector line(37, 12);
    Products got(t);
    LineInputs in;
    in.radiance_W_m2_sr_um = rad;
    in.layout = bil ? Layout::kBandInterleaved : Layout::kPixelInterleaved;
    in.wi = t.wi.data();
    in.ws = t.ws.data();
    in.material = t.material;
    in.sun_blocked = t.sun_blocked;
    line.correct(corrector, 37, in, got.outputs());
    expect_same(ref, got, t, bil);
    for (std::size_t x : {2u, 3u, 20u, 36u})
      EXPECT_NE(got.flags[x] & rt::kFlagTerrainShadow, 0u) << x;
    EXPECT_EQ(got.flags[1] & rt::kFlagTerrainShadow, 0u);
    for (std::size_t x : {4u, 17u}) {
      EXPECT_NE(got.flags[x] & rt::kFlagNoMaterial, 0u) << x;
      EXPECT_TRUE(std::isnan(got.temperature[bil ? x : x * t.nb])) << x;
    }
    EXPECT_NE(got.flags[30] & (1u << 16), 0u);
  }
}

TEST(LineCorrection, ALineThatDoesNotFitIsRefused) {
  const rt::CorrectionTable table = make_table(8);
  const rt::Corrector corrector(table);
  const TestLine t = make_line(20, 8);
  Products got(t);
  LineInputs in{t.bip, Layout::kPixelInterleaved, t.wi.data(), true, t.ws.data(), t.material, {}};
  LineCorrector narrow(16, 8);
  EXPECT_THROW(narrow.correct(corrector, 20, in, got.outputs()), std::invalid_argument);
  LineCorrector other_bands(20, 9);
  EXPECT_THROW(other_bands.correct(corrector, 20, in, got.outputs()), std::invalid_argument);
}

}  // namespace
}  // namespace brdf::line
