// `brdf replay --site` (host/replay.h with ReplayInputs::site) over a tilted-plane site: every
// ground point of PREFIX_igm lies on the plane (its grid coordinates from the test's own
// orthographic projection, the height against the closed form, 1 mm), PREFIX_material holds
// the table's index of the pack's material by name, pixels whose rays leave the grid are NaN
// in igm, 255 in material and NaN in the temperature product, and they are counted; a pack
// naming a material the table lacks is refused in one line.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "host/cube_io.h"
#include "host/replay.h"
#include "tests/lut/kernel_fixture.h"
#include "tests/site/site_test_util.h"

namespace brdf::site {
namespace {

constexpr double kLat0 = 47.3, kLon0 = 8.5;
constexpr std::size_t kLines = 4, kSamples = 48;

double plane(double x, double y) { return 400.0 + 0.15 * x - 0.05 * y; }

template <class T>
std::vector<T> read_all(const std::string& path, std::size_t n) {
  std::vector<T> v(n);
  std::ifstream in(path, std::ios::binary);
  in.read(reinterpret_cast<char*>(v.data()), static_cast<std::streamsize>(n * sizeof(T)));
  EXPECT_TRUE(in.good()) << path;
  return v;
}

TEST(ReplaySite, GroundPointsMaterialsAndOffSitePixelsOverATiltedPlane) {
  const std::string dir = test::temp_path("replay_site");
  std::filesystem::create_directories(dir);
  SiteGrid g;
  g.lat0_deg = kLat0;
  g.lon0_deg = kLon0;
  g.x0_m = -200;
  g.y0_m = -200;
  g.cell_m = 4;
  g.nx = 101;
  g.ny = 101;
  g.tile_cells = 32;
  const SiteContent content = test::analytic_site(g, plane, {"gloss", "paint"});
  const std::string site_path = dir + "/plane.site";
  site_file_writer(content).write(site_path);

  const rt::testing::Fixture fx;
  const std::string lut = dir + "/t.lut";
  rt::table_writer(fx.table).write(lut);
  host::RasterSpec s;
  s.path = dir + "/cube.bil";
  s.samples = kSamples;
  s.lines = kLines;
  s.bands = fx.table.bands();
  s.wavelength_um = fx.table.center_um;
  s.fwhm_um = fx.table.fwhm_um;
  std::vector<float> rad;
  for (std::size_t p = 0; p < kLines * kSamples; ++p)
    for (std::size_t b = 0; b < s.bands; ++b)
      rad.push_back(static_cast<float>(rt::testing::planck_ld(fx.table.center_um[b], 300.0)));
  {
    host::RasterWriter w(s);
    w.write_lines(0, kLines, std::span<const float>(rad));
    w.close();
  }
  // Four lines 700 m above the plane's centre, a 60 deg swath (+-400 m on the ground) across a
  // 400 m grid: about half the pixels leave it.
  const std::string nav = dir + "/nav.csv";
  {
    std::ofstream o(nav);
    o.precision(17);
    for (std::size_t l = 0; l < kLines; ++l) {
      const double dl = static_cast<double>(l);
      o << 1718998200.0 + dl * 0.01 << "," << kLat0 + 0.0002 * dl << "," << kLon0 << ",1100,"
        << 2.0 * dl << ",1.0,5.0\n";
    }
  }
  host::ReplayInputs in;
  in.cube = s.path;
  in.lut = lut;
  in.nav = nav;
  in.site = site_path;
  in.sensor.fov_deg = 60;
  host::ReplayOptions opt;
  opt.out_dir = dir;
  opt.prefix = "r";
  opt.pictures = false;
  opt.progress = false;
  opt.interleave = host::Interleave::kBip;
  const host::ReplayStats st = host::replay(in, opt);
  EXPECT_GT(st.off_site_pixels, 40u);
  EXPECT_GT(st.site_hits, 60u);
  EXPECT_EQ(st.site_hits + st.off_site_pixels, kLines * kSamples);

  const std::size_t n = kLines * kSamples;
  const auto igm = read_all<double>(dir + "/r_igm.bip", 3 * n);
  const auto mat = read_all<std::uint8_t>(dir + "/r_material.bip", n);
  const auto temp = read_all<float>(dir + "/r_temperature.bip", n * s.bands);
  std::uint64_t off = 0;
  for (std::size_t p = 0; p < n; ++p) {
    const double lat = igm[3 * p], lon = igm[3 * p + 1], h = igm[3 * p + 2];
    if (std::isnan(lat)) {
      ++off;
      EXPECT_TRUE(std::isnan(lon) && std::isnan(h)) << p;
      EXPECT_EQ(mat[p], 255) << p;
      for (std::size_t b = 0; b < s.bands; ++b) EXPECT_TRUE(std::isnan(temp[p * s.bands + b]));
      continue;
    }
    const auto xy = test::ortho(kLat0, kLon0, lat, lon);
    EXPECT_NEAR(h, plane(xy[0], xy[1]), 1e-3) << p;
    // The nearest cell's material by name: gloss (pack 0) is the fixture's index 1, paint 0.
    const double fi = (xy[0] - g.x0_m) / g.cell_m, fj = (xy[1] - g.y0_m) / g.cell_m;
    if (std::fabs(fi - std::floor(fi) - 0.5) > 0.01 &&
        std::fabs(fj - std::floor(fj) - 0.5) > 0.01) {
      const auto i = static_cast<std::uint32_t>(std::floor(fi + 0.5));
      const auto j = static_cast<std::uint32_t>(std::floor(fj + 0.5));
      EXPECT_EQ(mat[p], (i + j) % 2 == 0 ? 1 : 0) << p;
    }
  }
  EXPECT_EQ(off, st.off_site_pixels);
  std::filesystem::remove_all(dir);
}

TEST(ReplaySite, APackForAnotherTablesMaterialsIsRefusedInOneLine) {
  const std::string dir = test::temp_path("replay_site_other");
  std::filesystem::create_directories(dir);
  SiteGrid g;
  g.lat0_deg = kLat0;
  g.lon0_deg = kLon0;
  g.x0_m = -40;
  g.y0_m = -40;
  g.cell_m = 4;
  g.nx = 21;
  g.ny = 21;
  const std::string site_path = dir + "/other.site";
  site_file_writer(test::analytic_site(g, plane, {"paint", "copper"})).write(site_path);
  const rt::testing::Fixture fx;
  const std::string lut = dir + "/t.lut";
  rt::table_writer(fx.table).write(lut);
  host::RasterSpec s;
  s.path = dir + "/cube.bil";
  s.samples = 4;
  s.lines = 1;
  s.bands = fx.table.bands();
  s.wavelength_um = fx.table.center_um;
  s.fwhm_um = fx.table.fwhm_um;
  {
    host::RasterWriter w(s);
    w.write_lines(0, 1, std::span<const float>(std::vector<float>(4 * s.bands, 8.0f)));
    w.close();
  }
  {
    std::ofstream o(dir + "/nav.csv");
    o << "1718998200," << kLat0 << "," << kLon0 << ",1100,0,0,0\n";
  }
  host::ReplayInputs in;
  in.cube = s.path;
  in.lut = lut;
  in.nav = dir + "/nav.csv";
  in.site = site_path;
  host::ReplayOptions opt;
  opt.out_dir = dir;
  opt.pictures = false;
  opt.progress = false;
  try {
    host::replay(in, opt);
    FAIL() << "a pack naming copper was accepted by a table without it";
  } catch (const std::exception& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("copper"), std::string::npos) << what;
    EXPECT_NE(what.find(site_path), std::string::npos) << what;
    EXPECT_EQ(what.find('\n'), std::string::npos) << what;
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace brdf::site
