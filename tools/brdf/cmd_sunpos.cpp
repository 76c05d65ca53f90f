// `brdf sunpos`: topocentric sun position (NREL SPA) for rows of time and place.
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "lut/io/csv.h"
#include "lut/physics/errors.h"
#include "lut/physics/sun_position.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"
#include "tools/brdf/geometry_rows.h"

namespace brdf::cli {
namespace {

const char* kHelp =
    "usage: brdf sunpos --csv IN.csv [--out OUT.csv]\n"
    "\n"
    "Sun position from UTC time and place with the NREL Solar Position Algorithm (Reda &\n"
    "Andreas 2004; quoted accuracy +-0.0003 deg over -2000..6000).\n"
    "\n"
    "IN.csv header: time_utc,lat_deg,lon_deg,elevation_m[,delta_t_s]\n"
    "  time_utc     ISO 8601 UTC, e.g. 2003-10-17T19:30:30Z (fractional seconds and a +00:00\n"
    "               offset accepted)\n"
    "  lat_deg      geodetic latitude, north positive, [-90, 90]\n"
    "  lon_deg      longitude, east positive, [-180, 180]\n"
    "  elevation_m  observer height above the ellipsoid/sea level, m\n"
    "  delta_t_s    optional TT - UT1 in s; when absent a built-in Delta-T model is used\n"
    "               (Espenak & Meeus polynomials)\n"
    "\n"
    "Adds columns:\n"
    "  zenith_deg           topocentric zenith angle WITHOUT atmospheric refraction, deg\n"
    "  azimuth_deg          topocentric azimuth, eastward from north, [0, 360) deg\n"
    "  apparent_zenith_deg  zenith with SPA's refraction at 1013.25 hPa and 12 C, deg\n"
    "A sun below the horizon is a normal result (zenith > 90 deg).\n";

int run_sunpos(int argc, char** argv) {
  Args args(argc, argv, {"csv", "out"}, {});
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  const io::CsvTable t = io::read_csv(args.require("csv"));
  const size_t c_time = t.require("time_utc"), c_lat = t.require("lat_deg"),
               c_lon = t.require("lon_deg"), c_elev = t.require("elevation_m");
  const auto c_dt = t.find("delta_t_s");
  OutputTable out(t, {"zenith_deg", "azimuth_deg", "apparent_zenith_deg"});
  for (size_t r = 0; r < t.rows.size(); ++r) {
    try {
      const phys::UtcTime time = phys::parse_iso8601_utc(t.rows[r][c_time]);
      std::optional<double> dt;
      if (c_dt && !t.rows[r][*c_dt].empty()) dt = t.number(r, *c_dt);
      const phys::SunPosition p =
          phys::sun_position(time, t.number(r, c_lat), t.number(r, c_lon), t.number(r, c_elev), dt);
      out.add_row(r, {io::format_double(p.zenith_deg), io::format_double(p.azimuth_deg),
                      io::format_double(p.apparent_zenith_deg)});
    } catch (const phys::InputError& e) {
      const std::string what = e.what();
      if (what.rfind(t.source + ":", 0) == 0) throw;  // already located
      throw phys::InputError(t.where(r) + ": " + what);
    }
  }
  out.write(args.get("out"));
  return 0;
}

const Registration reg{
    {"sunpos", "sun zenith/azimuth from UTC time and place (NREL SPA)", &run_sunpos}};

}  // namespace
}  // namespace brdf::cli
