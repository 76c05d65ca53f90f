#pragma once
// Pictures of a site pack (lut/site/site_pack.h) as PNG through OpenCV, on the site's own grid:
// north up, east right (the grid's +y and +x; true north differs by the meridian convergence,
// under 0.01 deg within a few km of the centre), one picture pixel per cell or, for a large
// site, per block of k x k cells (k chosen so that the picture has at most max_side pixels a
// side; the caption says so), a scale bar in metres and a title.
//   * the material map: one colour per material with a legend of the pack's names; `none` in
//     light grey, DEM holes black;
//   * the shaded DEM: heights in a hypsometric colour scale, shaded by the cosine of the sun's
//     incidence on each cell's stored normal, cells in terrain shadow (their horizon above the
//     sun, site::terrain_shadowed) darkened;
//   * a georeferenced map of a per-pixel quantity (temperature, glint fraction) of a flight:
//     each pixel's ground point (the igm product's lat, lon) is placed on the cell that holds it
//     and the values falling on one picture cell are averaged, over the shaded DEM in grey.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "host/pictures.h"
#include "lut/site/site_pack.h"

namespace brdf::host {

// The picture's grid: every `step`-th cell in each direction of the site grid.
struct SitePictureGrid {
  std::uint32_t step = 1, cols = 0, rows = 0;  // rows: row 0 is the north edge
};
SitePictureGrid site_picture_grid(const site::SiteGrid& grid, std::uint32_t max_side = 1000);

void write_site_material_png(const std::string& path, const site::SiteReader& pack,
                             std::uint32_t max_side = 1000);
// Sun azimuth clockwise from true north, elevation above the horizon (deg).
void write_shaded_dem_png(const std::string& path, const site::SiteReader& pack,
                          double sun_azimuth_deg, double sun_elevation_deg,
                          std::uint32_t max_side = 1000);

// Per-pixel values placed on the picture grid of a site: mean of the finite values whose ground
// point falls in each picture cell (NaN where none does).
struct SiteGriddedValues {
  SitePictureGrid picture;
  std::vector<float> mean;            // rows * cols, row 0 north
  std::vector<std::uint32_t> count;   // values averaged per cell
  std::uint64_t placed = 0;           // pixels placed on the site
  std::uint64_t off_site = 0;         // ground point outside the grid
  std::uint64_t no_ground_point = 0;  // NaN latitude or longitude (off site, no data)
  std::uint64_t no_value = 0;         // a ground point but a NaN value
};
// lat_deg, lon_deg, values: one entry per pixel (the igm product's first two bands and the
// quantity, in the same pixel order). InputError when the sizes differ.
SiteGriddedValues grid_pixels_on_site(const site::SiteReader& pack,
                                      const std::vector<double>& lat_deg,
                                      const std::vector<double>& lon_deg,
                                      const std::vector<float>& values,
                                      std::uint32_t max_side = 1000);

// The gridded values as a picture over the shaded DEM (grey). Returns the colour range used
// (style.lo/hi, or the 1st-99th percentile of the cells' means).
std::pair<double, double> write_georeferenced_map_png(const std::string& path,
                                                      const site::SiteReader& pack,
                                                      const SiteGriddedValues& values,
                                                      const MapStyle& style);

}  // namespace brdf::host
