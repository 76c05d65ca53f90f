// Georeferenced map pictures (host/site_pictures.h): per-pixel values placed on the site grid by
// their igm ground points, the points made here by the test's own inverse of the grid
// (site_test_util.h, Newton on PROJ's ortho formulas), not by the product's geodesy.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <limits>

#include "host/site_pictures.h"
#include "lut/util/input_error.h"
#include "lut/site/site_pack.h"
#include "tests/site/site_test_util.h"

namespace brdf::host {
namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();

site::SiteGrid picture_grid() {
  site::SiteGrid g;
  g.lat0_deg = 35.0;
  g.lon0_deg = -117.0;
  g.x0_m = -147.5;
  g.y0_m = -97.5;
  g.cell_m = 5;
  g.nx = 60;
  g.ny = 40;
  g.tile_cells = 32;
  return g;
}

std::unique_ptr<site::SiteReader> picture_pack(const std::string& name) {
  const site::SiteContent c = site::test::analytic_site(
      picture_grid(), [](double x, double y) { return 600 + 0.05 * x + 0.02 * y; });
  const std::string path = site::test::temp_path(name);
  site::site_file_writer(c).write(path);
  return site::SiteReader::open(path);
}

// The WGS-84 latitude and longitude of grid point (x, y), by the test's own inverse.
std::array<double, 2> ground_point(double x, double y) {
  return site::test::ortho_inverse(35.0, -117.0, x, y);
}

struct Igm {
  std::vector<double> lat, lon;
  std::vector<float> value;
  void add(double x, double y, float v) {
    const auto ll = ground_point(x, y);
    lat.push_back(ll[0]);
    lon.push_back(ll[1]);
    value.push_back(v);
  }
};

double cell_x(std::uint32_t i) { return -147.5 + 5.0 * i; }
double cell_y(std::uint32_t j) { return -97.5 + 5.0 * j; }

TEST(SiteMap, EachPixelLandsOnTheCellHoldingItsGroundPoint) {
  const auto pack = picture_pack("map_cells.site");
  Igm igm;
  // Pixels near the cell centres, and 0.45 cell either side (still the same cell).
  for (std::uint32_t j = 0; j < 40; j += 3)
    for (std::uint32_t i = 0; i < 60; i += 7) {
      const float v = static_cast<float>(100 + i + 1000 * j);
      igm.add(cell_x(i) + 0.3, cell_y(j) - 0.2, v);
      igm.add(cell_x(i) + (i % 2 ? 2.25 : -2.25), cell_y(j) + (j % 2 ? 2.25 : -2.25), v);
    }
  const SiteGriddedValues g = grid_pixels_on_site(*pack, igm.lat, igm.lon, igm.value, 1000);
  ASSERT_EQ(g.picture.step, 1u);
  ASSERT_EQ(g.picture.cols, 60u);
  ASSERT_EQ(g.picture.rows, 40u);
  EXPECT_EQ(g.placed, igm.value.size());
  for (std::uint32_t j = 0; j < 40; ++j)
    for (std::uint32_t i = 0; i < 60; ++i) {
      const std::size_t c = std::size_t{39 - j} * 60 + i;  // row 0 is the north edge
      if (j % 3 == 0 && i % 7 == 0) {
        EXPECT_EQ(g.count[c], 2u) << i << " " << j;
        EXPECT_FLOAT_EQ(g.mean[c], static_cast<float>(100 + i + 1000 * j)) << i << " " << j;
      } else {
        EXPECT_EQ(g.count[c], 0u) << i << " " << j;
        EXPECT_TRUE(std::isnan(g.mean[c]));
      }
    }
}

TEST(SiteMap, BoundariesOffSiteAndMissingValuesAreCountedNotPlaced) {
  const auto pack = picture_pack("map_edges.site");
  Igm igm;
  // Either side of the boundary between cells 10 and 11 (x), 5 and 6 (y): 1 cm off it.
  const double bx = cell_x(10) + 2.5, by = cell_y(5) + 2.5;
  igm.add(bx - 0.01, by - 0.01, 1.0f);                          // cell (10, 5)
  igm.add(bx + 0.01, by - 0.01, 2.0f);                          // cell (11, 5)
  igm.add(bx - 0.01, by + 0.01, 3.0f);                          // cell (10, 6)
  igm.add(bx + 0.01, by + 0.01, 4.0f);                          // cell (11, 6)
  igm.add(cell_x(0) - 2.6, cell_y(3), 9.0f);                    // west of the grid
  igm.add(cell_x(59) + 2.6, cell_y(3), 9.0f);                   // east of it
  igm.add(cell_x(5), cell_y(39) + 2.6, 9.0f);                   // north of it
  igm.add(cell_x(20), cell_y(20), kNaN);                        // on site, no value
  igm.lat.push_back(std::numeric_limits<double>::quiet_NaN());  // no ground point (igm NaN)
  igm.lon.push_back(std::numeric_limits<double>::quiet_NaN());
  igm.value.push_back(7.0f);
  const SiteGriddedValues g = grid_pixels_on_site(*pack, igm.lat, igm.lon, igm.value, 1000);
  EXPECT_EQ(g.placed, 4u);
  EXPECT_EQ(g.off_site, 3u);
  EXPECT_EQ(g.no_value, 1u);
  EXPECT_EQ(g.no_ground_point, 1u);
  auto at = [&](std::uint32_t i, std::uint32_t j) { return g.mean[std::size_t{39 - j} * 60 + i]; };
  EXPECT_EQ(at(10, 5), 1.0f);
  EXPECT_EQ(at(11, 5), 2.0f);
  EXPECT_EQ(at(10, 6), 3.0f);
  EXPECT_EQ(at(11, 6), 4.0f);
  // Sizes that differ: one clear error.
  igm.value.pop_back();
  EXPECT_THROW(grid_pixels_on_site(*pack, igm.lat, igm.lon, igm.value), InputError);
}

TEST(SiteMap, LargeSitesAverageBlocksAndThePictureIsWritten) {
  const auto pack = picture_pack("map_blocks.site");
  Igm igm;
  // max_side 20 for 60 x 40 cells: blocks of 3 x 3 cells (20 x 14 picture cells).
  igm.add(cell_x(3), cell_y(39), 10.0f);  // block (1, row 0)
  igm.add(cell_x(5), cell_y(37), 20.0f);  // the same block
  igm.add(cell_x(6), cell_y(37), 40.0f);  // the next block east
  const SiteGriddedValues g = grid_pixels_on_site(*pack, igm.lat, igm.lon, igm.value, 20);
  ASSERT_EQ(g.picture.step, 3u);
  ASSERT_EQ(g.picture.cols, 20u);
  ASSERT_EQ(g.picture.rows, 14u);
  EXPECT_EQ(g.count[1], 2u);
  EXPECT_FLOAT_EQ(g.mean[1], 15.0f);
  EXPECT_FLOAT_EQ(g.mean[2], 40.0f);
  const std::string png = site::test::temp_path("map.png");
  MapStyle style;
  style.title = "Temperature";
  style.units = "K";
  const auto range = write_georeferenced_map_png(png, *pack, g, style);
  EXPECT_LT(range.first, range.second);
  std::ifstream f(png, std::ios::binary);
  unsigned char head[24] = {};
  f.read(reinterpret_cast<char*>(head), sizeof head);
  ASSERT_TRUE(f.good());
  EXPECT_EQ(head[1], 'P');
  EXPECT_EQ(head[2], 'N');
  EXPECT_EQ(head[3], 'G');
  const unsigned width = (head[16] << 24) | (head[17] << 16) | (head[18] << 8) | head[19];
  EXPECT_GE(width, 20u * 25u);  // enlarged to about 500 pixels
  std::remove(png.c_str());
}

}  // namespace
}  // namespace brdf::host
