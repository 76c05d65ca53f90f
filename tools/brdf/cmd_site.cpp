// `brdf site`: a site pack (terrain, materials, horizons) for a flight, from a DEM and a
// material map (host/site_build.h; the format is lut/site/site_pack.h, docs/site.md).
#include <cstdio>
#include <optional>
#include <string>

#include "host/site_build.h"
#include "lut/format/signature.h"
#include "lut/site/site_pack.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {
namespace {

const char* kHelp =
    "usage: brdf site --dem DEM.tif --materials MAP.tif --classes CLASSES.csv --out SITE.site\n"
    "                 [--dem-vertical ellipsoid|egm96|egm2008] [--nav NAV.csv | --bbox W,S,E,N]\n"
    "                 [--cell-m M] [--sign KEY]\n"
    "\n"
    "Prepares the site pack of a flight: one file in the table container (sections, CRC-32,\n"
    "provenance, optional Ed25519 signature) that the board reads tile by tile without GDAL.\n"
    "\n"
    "Inputs (any GDAL raster with a CRS; a raster without one is refused):\n"
    "  --dem DEM.tif          terrain heights in metres. Navigation heights are above the WGS-84\n"
    "                         ellipsoid (GNSS), so the DEM's vertical datum is never guessed:\n"
    "                         it comes from the DEM's vertical CRS (compound with an EPSG\n"
    "                         vertical CRS, or a 3-D CRS = ellipsoidal), or from\n"
    "  --dem-vertical D       ellipsoid (heights are already ellipsoidal), egm96 or egm2008\n"
    "                         (geoid heights, converted through PROJ's grid: egm96_15.gtx from\n"
    "                         Debian's proj-data; EGM2008 needs us_nga_egm08_25.tif installed in\n"
    "                         PROJ's data directory). Without the grid the command refuses.\n"
    "                         A flag that contradicts the DEM's own vertical CRS is an error.\n"
    "  --materials MAP.tif    integer class codes (own CRS and resolution), resampled by nearest\n"
    "                         neighbour; a nodata pixel becomes `none`.\n"
    "  --classes CLASSES.csv  header `code,material`, then one row per code: a material name\n"
    "                         of the correction table, or `none` (no BRDF correction: NaN\n"
    "                         products and a flag). A code of the map missing here is an error\n"
    "                         that lists the codes. Names are resolved when pack and table meet.\n"
    "Area (one of):\n"
    "  --nav NAV.csv          navigation records (t_utc_s,lat_deg,lon_deg,height_m,roll_deg,\n"
    "                         pitch_deg,yaw_deg) or a firmware lines CSV: the box around the\n"
    "                         positions widened by the largest height above the DEM's lowest\n"
    "                         point (a 90 deg full field of view at level flight).\n"
    "  --bbox W,S,E,N         WGS-84 degrees.\n"
    "  --cell-m M             grid cell in metres (default: the DEM's finest pixel side at the\n"
    "                         area's centre).\n"
    "  --sign KEY             sign the pack with the secret key file KEY (`brdf keygen`).\n"
    "\n"
    "Grid: a local tangent-plane grid, the ellipsoidal orthographic projection about the area's\n"
    "centre (x east, y north in the centre's ENU frame of the point on the ellipsoid), chosen\n"
    "over UTM because the board inverts it exactly with two closed forms (no PROJ) and it has\n"
    "no zone edges. Heights are above the WGS-84 ellipsoid (m). Per cell: height, the unit\n"
    "normal in the cell's own local east-north-up frame (true north: the grid's meridian\n"
    "convergence removed; Horn's method, as gdaldem), the material, the terrain horizon per\n"
    "azimuth sector (16 sectors centred on 0, 22.5, ... deg clockwise from true north, with the\n"
    "Earth's curvature drop d^2/2R, no refraction; stored in 90/255 deg steps) and the\n"
    "cosine-weighted sky-view factor (the facet's irradiance from a uniform sky relative to\n"
    "open flat ground; sky lies above the terrain horizon and above the horizontal: 1 on open\n"
    "flat ground, (1 + cos slope)/2 on an open slope). Rays meet the bilinear surface through\n"
    "the cell-centre heights. DEM holes (nodata) stay holes: rays reaching one are flagged,\n"
    "never filled.\n"
    "Exit status 0; 2 on bad input (one line naming the file and the problem); 1 on a failure\n"
    "to write.\n";

std::array<double, 4> parse_bbox(const Args& args) {
  const auto v = args.number_list("bbox");
  if (v.size() != 4) throw UsageError("--bbox needs W,S,E,N (4 numbers, WGS-84 degrees)");
  return {v[0], v[1], v[2], v[3]};
}

int run_site(int argc, char** argv) {
  Args args(argc, argv,
            {"dem", "materials", "classes", "out", "dem-vertical", "nav", "bbox", "cell-m", "sign"},
            {});
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (!args.positional().empty())
    throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  host::SiteBuildOptions o;
  o.dem_path = args.require("dem");
  o.materials_path = args.require("materials");
  o.classes_path = args.require("classes");
  const std::string out = args.require("out");
  if (const auto v = args.get("dem-vertical")) o.dem_vertical = host::parse_vertical_datum(*v);
  if (args.has("nav") == args.has("bbox"))
    throw UsageError("give exactly one of --nav NAV.csv and --bbox W,S,E,N");
  if (args.has("nav")) o.nav_path = args.require("nav");
  if (args.has("bbox")) o.bbox = parse_bbox(args);
  o.cell_m = args.number("cell-m", 0.0);
  if (args.has("cell-m") && !(o.cell_m > 0))
    throw UsageError("--cell-m must be a positive number of metres");
  o.tool_version = "brdf 0.1.0";
  std::optional<lut::SecretKey> key;
  if (const auto k = args.get("sign")) {
    try {
      key.emplace(lut::SecretKey::read(*k));  // before the long work
    } catch (const lut::SignatureError& e) {
      std::fprintf(stderr, "brdf site: %s\n", e.what());
      return 2;
    }
  }
  host::SiteBuildReport report;
  const site::SiteContent content = host::build_site(o, report);
  try {
    lut::FileWriter w = site::site_file_writer(content);
    if (key) lut::sign(w, *key);
    w.write(out);
  } catch (const lut::FormatError& e) {
    std::fprintf(stderr, "brdf site: %s\n", e.what());
    return 1;
  }
  std::printf("wrote %s: %u x %u cells of %.3f m about %.7f N %.7f E; %s\n", out.c_str(), report.nx,
              report.ny, report.cell_m, report.lat0_deg, report.lon0_deg, report.datum.c_str());
  for (std::size_t m = 0; m < content.material_names.size(); ++m)
    std::printf("  %-20s %llu cells\n", content.material_names[m].c_str(),
                static_cast<unsigned long long>(report.material_cells[m]));
  std::printf("  %-20s %llu cells (%llu without a class)\n", "none",
              static_cast<unsigned long long>(report.material_cells.back()),
              static_cast<unsigned long long>(report.no_class));
  std::printf("  holes (no DEM height): %llu cells%s\n",
              static_cast<unsigned long long>(report.holes), key ? "" : "");
  if (key) std::printf("  signed, key id %s\n", key->public_key().id_hex().c_str());
  return 0;
}

const Registration reg{
    {"site", "prepare a site pack (terrain, materials, horizons) from a DEM", &run_site}};

}  // namespace
}  // namespace brdf::cli
