#include "lut/bake/domain.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/sun_position.h"

namespace brdf::bake {

using phys::InputError;
using phys::kDegToRad;
using phys::kRadToDeg;

GeometryDomain derive_domain(const Scene& s) {
  GeometryDomain d;
  if (s.sun.from_time) {
    const double jd0 = phys::julian_day(phys::parse_iso8601_utc(s.sun.time_start));
    const double jd1 = phys::julian_day(phys::parse_iso8601_utc(s.sun.time_end));
    if (!(jd1 >= jd0)) throw InputError(s.source + ": [sun] time_end is before time_start");
    const double step = 60.0 / 86400.0;
    const long n = std::min<long>(static_cast<long>((jd1 - jd0) / step) + 1, 20000);
    double zmin = 1e9, zmax = -1e9;
    // The azimuth unwrapped along the window (the sun moves less than 180 deg a minute), so
    // that an arc across north stays one arc.
    double az_prev = 0, az_unwrapped = 0, az_lo = 1e9, az_hi = -1e9;
    for (long k = 0; k <= n; ++k) {
      const double jd =
          k == n ? jd1 : jd0 + (jd1 - jd0) * static_cast<double>(k) / static_cast<double>(n);
      const phys::SunPosition p =
          phys::sun_position_at_julian_day(jd, s.sun.latitude_deg, s.sun.longitude_deg,
                                           s.sun.elevation_m, phys::RefractionAtmosphere{});
      zmin = std::min(zmin, p.apparent_zenith_deg);
      zmax = std::max(zmax, p.apparent_zenith_deg);
      az_unwrapped =
          k == 0 ? p.azimuth_deg : az_unwrapped + std::remainder(p.azimuth_deg - az_prev, 360.0);
      az_prev = p.azimuth_deg;
      az_lo = std::min(az_lo, az_unwrapped);
      az_hi = std::max(az_hi, az_unwrapped);
    }
    if (az_hi - az_lo < 360.0) {
      d.sun_azimuth_known = true;
      d.sun_azimuth_lo_deg = az_lo;
      d.sun_azimuth_hi_deg = az_hi;
    }
    if (!(zmax < 90))
      throw InputError(
          s.source +
          ": the sun is below the horizon during the time window (apparent zenith up to " +
          std::to_string(zmax) + " deg)");
    d.sun_zenith_min_deg = zmin;
    d.sun_zenith_max_deg = zmax;
    std::ostringstream os;
    os << "sun zenith " << zmin << ".." << zmax << " deg from NREL SPA over " << s.sun.time_start
       << " .. " << s.sun.time_end;
    d.notes.push_back(os.str());
  } else {
    d.sun_zenith_min_deg = s.sun.zenith_min_deg;
    d.sun_zenith_max_deg = s.sun.zenith_max_deg;
  }
  const double half = 0.5 * s.fov_deg + s.roll_max_deg;
  if (!(half < 90))
    throw InputError(s.source + ": [view] fov_deg/2 + roll_max_deg reaches the horizon");
  d.view_zenith_max_deg =
      std::acos(std::cos(half * kDegToRad) * std::cos(s.pitch_max_deg * kDegToRad)) * kRadToDeg;

  double ti_lo = std::max(0.0, d.sun_zenith_min_deg - s.tilt_max_deg);
  double ti_hi = d.sun_zenith_max_deg + s.tilt_max_deg;
  double ts_hi = d.view_zenith_max_deg + s.tilt_max_deg;
  if (s.site) {
    ti_lo = s.site->theta_i_lo_deg;
    ti_hi = s.site->theta_i_hi_deg;
    ts_hi = s.site->theta_s_hi_deg;
    for (const auto& line : s.site->lines) d.notes.push_back(line);
  }
  if (ti_hi > 88.0) {
    d.notes.push_back(
        "sun within 2 deg of a facet horizon (theta_i > 88 deg) is outside the domain (flagged)");
    ti_hi = 88.0;
  }
  if (ti_hi - ti_lo < 0.02) {
    const double mid = 0.5 * (ti_lo + ti_hi);
    ti_lo = std::max(0.0, mid - 0.01);
    ti_hi = ti_lo + 0.02;
  }
  if (!(ts_hi < 89.0))
    throw InputError(s.source + ": view zenith on a facet reaches " + std::to_string(ts_hi) +
                     " deg (fov/2 + roll + tilt" + (s.site ? " of the site's steepest cell" : "") +
                     "): the facet's horizon; reduce the field of view or tilt");
  d.theta_i_lo_rad = ti_lo * kDegToRad;
  d.theta_i_hi_rad = ti_hi * kDegToRad;
  d.theta_s_lo_rad = 0.0;
  d.theta_s_hi_rad = std::max(ts_hi, 0.02) * kDegToRad;
  return d;
}

}  // namespace brdf::bake
