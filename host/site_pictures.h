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

}  // namespace brdf::host
