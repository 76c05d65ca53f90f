#pragma once
// The demo's synthetic site, made by the product (no downloaded data): a DEM GeoTIFF and a
// material map GeoTIFF in UTM (WGS-84, the zone of the centre), a classes CSV, the site pack
// built from them by host::build_site (the library, as `brdf site`), and its pictures (the
// material map and the shaded DEM, host/site_pictures.h).
//
// Terrain (heights above the WGS-84 ellipsoid by construction: the pack is built with
// dem_vertical = ellipsoid, and the DEM's own CRS is horizontal only), in metres east (x) and
// north (y) of the centre:
//   h = base + regional slope (0.5 % rising east)
//       + a Gaussian hill (45 m high, sigma 120 m, at (0, 320): steepest 12.8 deg)
//       + a four-sided pyramid (faces planar, 12 deg, 190 m from its centre (0, -250) to its
//         foot, a flat top 60 m from the centre): four planar slopes facing N, E, S, W.
// Materials (codes): 1 matte paint (the ground), 2 rough aluminium (a roof on flat ground at
// (-160..-80, -40..40) and a patch on the pyramid's east face), 3 polished nickel: glossy panels
// on the pyramid's south face (facing the summer noon sun), 9 none (a pond).
// The centre of the flight line is the centre of the site, so the line's swath crosses the hill,
// the flat ground and the pyramid with its panels.
#include <string>

#include "host/site_build.h"

namespace brdf::host {

struct DemoSiteConfig {
  double lat_deg = 35.0, lon_deg = -117.0;  // centre
  double half_width_m = 650;                // the site: +-this east and north of the centre
  double dem_cell_m = 5, map_cell_m = 2.5;  // raster resolutions (the pack takes the DEM's)
  double base_height_m = 600;               // above the ellipsoid
  // The material names of the codes 1, 2, 3 (the scene's).
  std::string paint = "matte-paint", rough = "rough-aluminium", glossy = "polished-nickel";
  // The shaded DEM's light (deg): the cartographic convention, from the north-west at 45 deg
  // (the noon sun, nearly overhead, would show little relief).
  double sun_azimuth_deg = 315, sun_elevation_deg = 45;
  std::string tool_version = "brdf";
};

struct DemoSite {
  std::string dem, materials, classes, pack;  // paths
  std::string material_png, shaded_dem_png;
  SiteBuildReport report;
  double seconds = 0;
};

// Writes everything into `dir` (created). InputError / FormatError as build_site.
DemoSite write_demo_site(const std::string& dir, const DemoSiteConfig& config);

// The terrain height (m above the ellipsoid) at x east, y north of the centre (m).
double demo_site_height_m(const DemoSiteConfig& config, double x_m, double y_m);
// The class code at x east, y north of the centre (1 paint, 2 rough, 3 glossy, 9 none).
int demo_site_class(double x_m, double y_m);

}  // namespace brdf::host
