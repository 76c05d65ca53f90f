// Replay (host/replay.h) against the kernel called directly: the products are the kernel's
// outputs bit for bit, independent of threads and block size; bad pixels are masked and
// counted. Reference: lut/runtime's rt::Corrector on tests/lut/kernel_fixture.h's table (every
// entry known in closed form); tolerance: exact (byte comparison).
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "firmware/pipeline/pixel_flags.h"
#include "host/cube_io.h"
#include "host/replay.h"
#include "lut/physics/errors.h"
#include "lut/runtime/kernel.h"
#include "tests/host/host_test_util.h"
#include "tests/lut/kernel_fixture.h"

namespace brdf::host {
namespace {

using testing::temp_dir;

constexpr std::size_t kL = 9, kS = 8, kB = 3;

struct Flight {
  std::string dir, lut, cube, geometry;
  std::vector<float> rad;   // BIP
  std::vector<double> geo;  // BIP, 6 per pixel
};

Flight make_flight() {
  Flight f;
  f.dir = temp_dir();
  const rt::testing::Fixture fx;
  f.lut = f.dir + "/t.lut";
  rt::table_writer(fx.table).write(f.lut);
  for (std::size_t l = 0; l < kL; ++l)
    for (std::size_t x = 0; x < kS; ++x) {
      const double ti = (25 + 2.0 * static_cast<double>(l)) * rt::testing::kDeg;
      const double ts = (2 + 4.0 * static_cast<double>(x)) * rt::testing::kDeg;
      const double dphi = (150 + 5.0 * static_cast<double>(l)) * rt::testing::kDeg;
      f.geo.insert(f.geo.end(), {std::sin(ti), 0.0, std::cos(ti), std::sin(ts) * std::cos(dphi),
                                 std::sin(ts) * std::sin(dphi), std::cos(ts)});
      for (std::size_t b = 0; b < kB; ++b)
        f.rad.push_back(static_cast<float>(
            rt::testing::planck_ld(fx.table.center_um[b], 290 + static_cast<double>(l + x)) +
            0.5 * static_cast<double>(b)));
    }
  f.rad[(2 * kS + 1) * kB + 1] = NAN;    // line 2, sample 1, band 1
  f.rad[(4 * kS + 3) * kB + 0] = -1.0f;  // line 4, sample 3, band 0
  RasterSpec s;
  s.path = f.dir + "/cube.bil";
  s.samples = kS;
  s.lines = kL;
  s.bands = kB;
  s.wavelength_um = fx.table.center_um;
  s.fwhm_um = fx.table.fwhm_um;
  s.extra = {{"lut material", "{gloss}"}};
  {
    RasterWriter w(s);
    w.write_lines(0, kL, std::span<const float>(f.rad));
    w.close();
  }
  f.cube = s.path;
  RasterSpec g = s;
  g.path = f.dir + "/geometry.bil";
  g.bands = 6;
  g.type = EnviDataType::kF64;
  g.wavelength_um.clear();
  g.fwhm_um.clear();
  g.extra.clear();
  {
    RasterWriter w(g);
    w.write_lines(0, kL, std::span<const double>(f.geo));
    w.close();
  }
  f.geometry = g.path;
  return f;
}

std::vector<char> bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

TEST(Replay, ProductsAreTheKernelsOutputsBitForBit) {
  const Flight f = make_flight();
  ReplayInputs in;
  in.cube = f.cube;
  in.lut = f.lut;
  in.geometry = f.geometry;
  ReplayOptions o;
  o.out_dir = f.dir + "/out";
  o.block_lines = 4;
  o.threads = 2;
  const ReplayStats st = replay(in, o);
  EXPECT_EQ(st.material_note, "material 'gloss' (the cube header's 'lut material')");

  // The kernel called directly, pixel by pixel.
  const rt::testing::Fixture fx;
  const rt::Corrector k(fx.table);
  std::vector<float> t_bil(kL * kB * kS), e_bil(t_bil.size());
  std::vector<std::uint32_t> flags(kL * kS);
  for (std::size_t l = 0; l < kL; ++l)
    for (std::size_t x = 0; x < kS; ++x) {
      const std::size_t p = l * kS + x;
      std::vector<float> e(kB), t(kB), g(kB), d(kB);
      const rt::PixelGeometry pg = rt::prepare_geometry(&f.geo[6 * p], &f.geo[6 * p + 3]);
      std::uint32_t fl =
          k.correct_pixel(std::span<const float>(&f.rad[p * kB], kB), pg, 1, {e, t, g, d});
      for (std::size_t b = 0; b < kB; ++b) {
        t_bil[(l * kB + b) * kS + x] = t[b];
        e_bil[(l * kB + b) * kS + x] = e[b];
        if (std::isnan(f.rad[p * kB + b])) fl |= fw::kFwBadPixel;
      }
      flags[p] = fl;
    }
  const auto tp = bytes(o.out_dir + "/replay_temperature.bil");
  const auto ep = bytes(o.out_dir + "/replay_emission.bil");
  const auto fp = bytes(o.out_dir + "/replay_flags.bil");
  ASSERT_EQ(tp.size(), t_bil.size() * 4);
  EXPECT_EQ(std::memcmp(tp.data(), t_bil.data(), tp.size()), 0);
  EXPECT_EQ(std::memcmp(ep.data(), e_bil.data(), ep.size()), 0);
  ASSERT_EQ(fp.size(), flags.size() * 4);  // uint32 (ENVI data type 13)
  EXPECT_EQ(std::memcmp(fp.data(), flags.data(), fp.size()), 0);
  EXPECT_EQ(read_flags_product(o.out_dir + "/replay_flags.hdr"), flags);

  // Bad pixels: masked, counted, located.
  EXPECT_EQ(st.invalid_input_pixels, 2u);
  ASSERT_EQ(st.first_invalid.size(), 2u);
  EXPECT_EQ(st.first_invalid[0], "line 2 sample 1: band 1 radiance nan");
  EXPECT_EQ(st.first_invalid[1], "line 4 sample 3: band 0 radiance -1");
  EXPECT_NE(flags[2 * kS + 1] & rt::kFlagInvalidInput, 0u);
  for (const auto& p : st.pictures) EXPECT_TRUE(std::filesystem::exists(p)) << p;
  // The three maps always; spectrum plots only for pixels with glint or a Lambertian
  // difference (none is guaranteed in this small flight).
  EXPECT_GE(st.pictures.size(), 3u);
}

TEST(Replay, ThreadsBlocksAndInterleaveDoNotChangeABit) {
  const Flight f = make_flight();
  ReplayInputs in;
  in.cube = f.cube;
  in.lut = f.lut;
  in.geometry = f.geometry;
  in.material = "1";
  ReplayOptions a;
  a.out_dir = f.dir + "/a";
  a.block_lines = 1;
  a.threads = 1;
  a.pictures = false;
  replay(in, a);
  ReplayOptions b = a;
  b.out_dir = f.dir + "/b";
  b.block_lines = 64;
  b.threads = 3;
  replay(in, b);
  for (const char* p :
       {"emission", "temperature", "glint", "lambertian_delta", "glint_mask", "flags"}) {
    const ProductComparison c =
        compare_products(a.out_dir + "/replay_" + p + ".bil", b.out_dir + "/replay_" + p + ".bil");
    EXPECT_EQ(c.differing, 0u) << p << ": " << c.first_difference;
  }
  // BSQ products hold the same values as BIL ones (read back through GDAL).
  ReplayOptions q = a;
  q.out_dir = f.dir + "/q";
  q.interleave = Interleave::kBsq;
  replay(in, q);
  CubeReader ra(a.out_dir + "/replay_temperature.bil"), rq(q.out_dir + "/replay_temperature.bsq");
  std::vector<float> va(kL * kS * kB), vq(va.size());
  ra.read_lines(0, kL, va);
  rq.read_lines(0, kL, vq);
  EXPECT_EQ(std::memcmp(va.data(), vq.data(), va.size() * 4), 0);
}

TEST(Replay, ComparisonLocatesTheFirstDifference) {
  const Flight f = make_flight();
  ReplayInputs in;
  in.cube = f.cube;
  in.lut = f.lut;
  in.geometry = f.geometry;
  ReplayOptions o;
  o.out_dir = f.dir + "/o";
  o.pictures = false;
  replay(in, o);
  const std::string p = o.out_dir + "/replay_temperature.bil";
  std::filesystem::copy_file(p, f.dir + "/copy.bil");
  std::filesystem::copy_file(o.out_dir + "/replay_temperature.hdr", f.dir + "/copy.hdr");
  {
    std::fstream io(f.dir + "/copy.bil", std::ios::in | std::ios::out | std::ios::binary);
    io.seekp(static_cast<std::streamoff>(((5 * kB + 2) * kS + 6) * 4));  // line 5, band 2, sample 6
    const float v = 123.5f;
    io.write(reinterpret_cast<const char*>(&v), 4);
  }
  const ProductComparison c = compare_products(p, f.dir + "/copy.bil");
  EXPECT_EQ(c.differing, 1u);
  EXPECT_EQ(c.first_difference.rfind("line 5 band 2 sample 6: ours ", 0), 0u) << c.first_difference;
}

TEST(Replay, RefusesAMismatchedTableOrMissingGeometry) {
  const Flight f = make_flight();
  ReplayInputs in;
  in.cube = f.cube;
  in.lut = f.lut;
  ReplayOptions o;
  o.out_dir = f.dir + "/o";
  try {
    replay(in, o);
    FAIL();
  } catch (const phys::InputError& e) {
    EXPECT_STREQ(e.what(), "no geometry: give --nav (with the sensor model options) or --geometry");
  }
  in.geometry = f.geometry;
  in.material = "steel";
  try {
    replay(in, o);
    FAIL();
  } catch (const phys::InputError& e) {
    EXPECT_STREQ(e.what(),
                 "--material 'steel' is not in the table (0 = paint, 1 = gloss, 2 = dropped)");
  }
}

}  // namespace
}  // namespace brdf::host
