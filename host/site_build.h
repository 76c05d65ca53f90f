#pragma once
// `brdf site`: a site pack (lut/site/site_pack.h) from a DEM and a material map, through GDAL
// and PROJ. Conventions and decisions: docs/site.md; the command's --help says them too.
//
//   * Grid: the ellipsoidal orthographic projection about the centre of the area (the site
//     grid of lut/site/geodesy.h; the board inverts it without PROJ), at the DEM's resolution
//     (its finest pixel side in metres at the centre) unless cell_m is given.
//   * Heights: above the WGS-84 ellipsoid. The DEM's vertical datum comes from its vertical
//     CRS (a compound CRS with an EPSG vertical CRS, or a 3-D CRS: ellipsoidal) or from
//     dem_vertical; never guessed. Geoid heights are converted through PROJ with its grid
//     (Debian's proj-data ships egm96_15.gtx; EGM2008 needs us_nga_egm08_25.tif installed);
//     without the grid the build is refused (PROJ's ballpark "no-op" is disallowed).
//   * Warping: GDAL's warper with the exact transformer, bilinear for the DEM, nearest
//     neighbour for the class map; a cell without a DEM value stays a hole (NaN, counted).
//   * Normals: Horn's method (as `gdaldem slope/aspect`) on the grid, the meridian convergence
//     of the grid removed, so each normal is in its cell's local ENU frame, true north. At the
//     grid's edge and beside holes a missing neighbour is replaced by the centre cell's value.
//     The orthographic scale factor (1 - 1.2e-6 at 10 km) is neglected.
//   * Horizons: per sector, along the sector's centre azimuth, the largest elevation of the
//     terrain (bilinear in the warped DEM) seen from the cell's surface, with the curvature drop
//     d^2 / 2R (R = sqrt(M N) at the centre) and no refraction, sampled at 1..8 cells, then at
//     distances growing by 5 % per step out to the grid's edge (or horizon_distance_m).
//     Rows are computed by one worker per core; the result does not depend on their number.
//   * Sky view: the cosine-weighted sky-view factor of the facet under those horizons
//     (the sky above the highest of the terrain horizon, the horizontal and the facet's plane
//     in each sector, integrated in closed form over elevation), 1 for flat open ground,
//     (1 + cos slope) / 2 for an open slope.
#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "lut/site/site_pack.h"

namespace brdf::host {

enum class VerticalDatum { kEllipsoid, kEgm96, kEgm2008 };
const char* vertical_datum_name(VerticalDatum d);
// "ellipsoid" | "egm96" | "egm2008"; phys::InputError otherwise.
VerticalDatum parse_vertical_datum(const std::string& text);

struct SiteBuildOptions {
  std::string dem_path, materials_path, classes_path;
  std::optional<VerticalDatum> dem_vertical;
  std::string nav_path;                       // either this
  std::optional<std::array<double, 4>> bbox;  // or W, S, E, N (deg, WGS-84)
  double cell_m = 0;                          // 0: the DEM's resolution
  std::uint32_t sectors = site::kDefaultSectors;
  double horizon_distance_m = 0;  // 0: to the grid's edge
  bool progress = true;           // a bar on a terminal
  std::string tool_version;
};

struct SiteBuildReport {
  std::uint32_t nx = 0, ny = 0;
  double cell_m = 0, lat0_deg = 0, lon0_deg = 0;
  std::string datum;                          // how heights were made ellipsoidal
  std::uint64_t holes = 0;                    // cells without a DEM height
  std::uint64_t no_class = 0;                 // cells without a class (nodata in the map): none
  std::vector<std::uint64_t> material_cells;  // per material name, then none last
};

struct ClassMapping {
  std::vector<std::string> names;           // materials, first appearance order (no "none")
  std::vector<std::pair<long, int>> codes;  // code -> index into names, or -1 for none
};
// CLASSES.csv: header `code,material`, one integer code per row, a material name or `none`.
// phys::InputError "FILE:LINE: ..." for anything else (duplicate code, bad integer, ...).
ClassMapping read_classes(const std::string& path);

// The area of --nav: navigation records (firmware/drivers/nav_source.h) or a lines CSV
// (PREFIX_lines.csv): the box around the positions, widened on every side by the largest
// height above `ground_min_m` (a 90 deg full field of view at level flight).
std::array<double, 4> nav_area(const std::string& path, double ground_min_m);

// Horn's gradient normal of the cell (i, j) of a grid of heights (row j north), in grid axes.
site::Vec3 horn_normal(const std::vector<float>& h, std::uint32_t nx, std::uint32_t ny,
                       std::uint32_t i, std::uint32_t j, double cell_m);
// The cosine-weighted sky-view factor of a facet with unit normal n (ENU) under horizon
// elevations (rad, per sector k centred on azimuth 2 pi k / S; NaN = no terrain). Below the
// horizontal is ground, never sky.
double sky_view_factor(const site::Vec3& n, const std::vector<double>& horizon_rad);

// Everything: read, warp, compute. phys::InputError for bad input (one line).
site::SiteContent build_site(const SiteBuildOptions& options, SiteBuildReport& report);

}  // namespace brdf::host
