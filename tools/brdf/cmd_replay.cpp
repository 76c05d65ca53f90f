// `brdf replay`: a recorded flight line through the firmware's correction kernel.
#include <cstdio>
#include <sstream>
#include <string>

#include "host/replay.h"
#include "host/validate.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {

// Shared with cmd_validate.cpp.
struct ReplaySetup {
  host::ReplayInputs inputs;
  host::ReplayOptions options;
  std::string compare;  // firmware product prefix
  std::string report;
};
std::set<std::string> replay_value_options();
std::set<std::string> replay_flag_options();
ReplaySetup replay_setup(const Args& args);
int compare_with_firmware(const ReplaySetup& s);
extern const char* kReplayOptionsHelp;

const char* kReplayOptionsHelp =
    "Inputs:\n"
    "  --cube C          recorded cube (ENVI BIL/BIP/BSQ, data file or .hdr) read through GDAL:\n"
    "                    float32/64 radiance (W m^-2 sr^-1 um^-1), or 16-bit counts converted\n"
    "                    with the header's 'data gain values'/'data offset values' or "
    "--calibration\n"
    "  --lut S.lut       correction table (brdf bake); its bands must be the cube's\n"
    "  --nav N           navigation: the firmware's PREFIX_NNNN_lines.csv, or nav records\n"
    "                    (t_utc_s,lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg) one per\n"
    "                    line or at any rate when the cube header has 'line time utc'\n"
    "  --geometry G      or: the firmware's 6-band geometry product (w_i, w_s in the surface\n"
    "                    frame): the board's exact inputs, for bit-for-bit replays\n"
    "  --normals N       optional per-pixel normals: 3 bands (east, north, up) or 2 bands\n"
    "                    (slope_deg, aspect_deg, e.g. from `gdaldem slope` / `gdaldem aspect`)\n"
    "  --materials M     optional per-pixel material index raster (1 integer band)\n"
    "  --site SITE.site  with --nav: a site pack (brdf site): every pixel georeferenced on the\n"
    "                    terrain, w_i and w_s in its own facet frame, its material from the\n"
    "                    pack (by name: a pack naming a material the table lacks is refused),\n"
    "                    the terrain shadow (L_S = 0); off-site and DEM-hole pixels get NaN\n"
    "                    products (flag bits 16 and 20); writes PREFIX_igm (lat_deg, lon_deg,\n"
    "                    height_m, float64, WGS-84 ellipsoidal) and PREFIX_material (uint8,\n"
    "                    255 = none)\n"
    "  --material NAME   the cube's material (name or index in the table; default: the header's\n"
    "                    'lut material', else the table's only material)\n"
    "  --calibration CAL counts cubes: the firmware's calibration file (per pixel-band gain,\n"
    "                    offset, bad elements), applied exactly as on board; default: the\n"
    "                    file the header's 'calibration file' names (the firmware copies it\n"
    "                    beside its products)\n"
    "Sensor model (with --nav; the firmware's firmware/geometry/sensor_model.h). A firmware\n"
    "product header declares the board's ('sensor fov deg', ...), used unless one of these is\n"
    "given (then they all apply, and a difference from the header is warned about):\n"
    "  --fov DEG (40)  --boresight ROLL,PITCH,YAW (0,0,0 deg)  --flip-across-track\n"
    "  --slope DEG --aspect DEG (flat)  --delta-t SECONDS (TT-UT1; default built in)\n"
    "Outputs:\n"
    "  --out DIR (.)  --prefix P (replay)  --format envi|geotiff (envi)  --interleave bil|bip|bsq\n"
    "  (bil)  --geotiff (also write GeoTIFF copies)  --no-pictures  --spectrum X,L[;X,L...]\n"
    "  (sample,line pixels for spectrum plots; default: largest glint, largest Lambertian error)\n"
    "  --report FILE.md  a Markdown report of the run\n"
    "Run: --block-lines N (64)  --threads N (all cores)  --lines N (first N lines only)\n"
    "  --no-progress   --compare PREFIX  compare every product byte for byte with the firmware's\n"
    "  PREFIX_NAME.bil (e.g. DIR/flight_0000); exit 1 on any difference\n";

namespace {

const char* kHelp =
    "usage: brdf replay --cube C --lut S.lut (--nav N | --geometry G) [options]\n"
    "\n"
    "Replays a recorded cube through the firmware's correction kernel (lut/runtime, the same\n"
    "library and fixed-point table the board runs), streaming blocks of lines in bounded memory,\n"
    "multi-threaded over lines, with a progress bar and ETA on a terminal. Writes per band:\n"
    "emission (W m^-2 sr^-1 um^-1), temperature (K), glint fraction, Lambertian minus BRDF\n"
    "temperature (K); and glint_mask (uint8) and flags (uint16) per pixel, as ENVI with full\n"
    "headers (wavelength, fwhm, units); PNG maps of temperature, glint and the Lambertian\n"
    "difference, and spectrum plots of chosen pixels.\n"
    "Bad input (header/data size mismatch, unsupported type or interleave, navigation shorter\n"
    "than the cube) is refused naming the file; NaN or negative radiances give masked pixels,\n"
    "counted and located in the summary.\n"
    "\n";

}  // namespace

std::set<std::string> replay_value_options() {
  return {"cube",     "lut",      "nav",         "geometry", "normals",   "materials",
          "site",     "material", "calibration", "fov",      "boresight", "slope",
          "aspect",   "delta-t",  "out",         "prefix",   "format",    "interleave",
          "spectrum", "report",   "block-lines", "threads",  "lines",     "compare"};
}
std::set<std::string> replay_flag_options() {
  return {"flip-across-track", "geotiff", "no-pictures", "no-progress"};
}

ReplaySetup replay_setup(const Args& a) {
  ReplaySetup s;
  host::ReplayInputs& in = s.inputs;
  in.cube = a.require("cube");
  in.lut = a.require("lut");
  in.nav = a.get("nav").value_or("");
  in.geometry = a.get("geometry").value_or("");
  in.normals = a.get("normals").value_or("");
  in.materials = a.get("materials").value_or("");
  in.site = a.get("site").value_or("");
  in.material = a.get("material").value_or("");
  in.calibration = a.get("calibration").value_or("");
  in.sensor.fov_deg = a.number("fov", 40.0);
  if (a.has("boresight")) {
    const auto b = a.number_list("boresight");
    if (b.size() != 3) throw UsageError("--boresight takes ROLL,PITCH,YAW in degrees");
    in.sensor.boresight_roll_deg = b[0];
    in.sensor.boresight_pitch_deg = b[1];
    in.sensor.boresight_yaw_deg = b[2];
  }
  in.sensor.flip_across_track = a.has("flip-across-track");
  in.sensor.slope_deg = a.number("slope", 0.0);
  in.sensor.aspect_deg = a.number("aspect", 0.0);
  in.delta_t_s = a.number("delta-t", -1.0);
  for (const char* k : {"fov", "boresight", "flip-across-track", "slope", "aspect", "delta-t"})
    in.sensor_explicit = in.sensor_explicit || a.has(k);
  host::ReplayOptions& o = s.options;
  o.out_dir = a.get("out").value_or(".");
  o.prefix = a.get("prefix").value_or("replay");
  const std::string fmt = a.get("format").value_or("envi");
  if (fmt == "envi")
    o.format = host::RasterFormat::kEnvi;
  else if (fmt == "geotiff")
    o.format = host::RasterFormat::kGeoTiff;
  else
    throw UsageError("--format is envi or geotiff, not '" + fmt + "'");
  const std::string il = a.get("interleave").value_or("bil");
  if (il == "bil")
    o.interleave = host::Interleave::kBil;
  else if (il == "bip")
    o.interleave = host::Interleave::kBip;
  else if (il == "bsq")
    o.interleave = host::Interleave::kBsq;
  else
    throw UsageError("--interleave is bil, bip or bsq, not '" + il + "'");
  o.geotiff_too = a.has("geotiff");
  o.pictures = !a.has("no-pictures");
  o.progress = !a.has("no-progress");
  const long block = a.integer("block-lines", 64), threads = a.integer("threads", 0),
             lines = a.integer("lines", 0);
  if (block < 1) throw UsageError("--block-lines must be at least 1");
  if (threads < 0 || lines < 0) throw UsageError("--threads and --lines must not be negative");
  o.block_lines = static_cast<std::size_t>(block);
  o.threads = static_cast<unsigned>(threads);
  o.max_lines = static_cast<std::size_t>(lines);
  if (auto sp = a.get("spectrum")) {
    std::stringstream ss(*sp);
    std::string item;
    while (std::getline(ss, item, ';')) {
      unsigned long x = 0, l = 0;
      char tail = 0;
      if (std::sscanf(item.c_str(), "%lu,%lu%c", &x, &l, &tail) != 2)
        throw UsageError("--spectrum wants SAMPLE,LINE pairs separated by ';', not '" + item + "'");
      o.spectrum_pixels.push_back({x, l});
    }
  }
  s.compare = a.get("compare").value_or("");
  s.report = a.get("report").value_or("");
  return s;
}

int compare_with_firmware(const ReplaySetup& s) {
  if (s.compare.empty()) return 0;
  int status = 0;
  for (const char* name :
       {"emission", "temperature", "glint", "lambertian_delta", "glint_mask", "flags"}) {
    const std::string ours = s.options.out_dir + "/" + s.options.prefix + "_" + name + ".bil";
    const std::string theirs = s.compare + "_" + name + ".bil";
    const host::ProductComparison c = host::compare_products(ours, theirs);
    if (c.differing == 0) {
      std::printf("compare %-17s identical to %s (%llu samples, bit for bit)\n", name,
                  theirs.c_str(), static_cast<unsigned long long>(c.samples));
    } else {
      std::printf("compare %-17s DIFFERS from %s in %llu of %llu samples; first at %s\n", name,
                  theirs.c_str(), static_cast<unsigned long long>(c.differing),
                  static_cast<unsigned long long>(c.samples), c.first_difference.c_str());
      status = 1;
    }
  }
  return status;
}

namespace {

int run_replay(int argc, char** argv) {
  Args args(argc, argv, replay_value_options(), replay_flag_options());
  if (args.help()) {
    std::fputs(kHelp, stdout);
    std::fputs(kReplayOptionsHelp, stdout);
    return 0;
  }
  const ReplaySetup s = replay_setup(args);
  if (!s.compare.empty() && (s.options.format != host::RasterFormat::kEnvi ||
                             s.options.interleave != host::Interleave::kBil))
    throw UsageError("--compare needs ENVI BIL products (the firmware's format)");
  const host::ReplayStats st = host::replay(s.inputs, s.options);
  std::fputs(host::format_replay_summary(st).c_str(), stdout);
  if (!s.report.empty()) {
    host::write_report(s.report, "Replay of " + s.inputs.cube, s.inputs, st, nullptr);
    std::printf("report: %s\n", s.report.c_str());
  }
  return compare_with_firmware(s);
}

const Registration reg{
    {"replay", "replay a recorded cube through the firmware kernel", &run_replay}};

}  // namespace
}  // namespace brdf::cli
