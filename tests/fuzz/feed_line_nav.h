#pragma once
// Fuzz feed: navigation files of a replay (host/flight_inputs.h read_line_nav): the firmware's
// per-line CSV or navigation records, for a 3-line cube whose header has no line times (one record
// per line) and for one with "line time utc" (records interpolated at the line times).
// Property of an accepted file: one LineNav per cube line, every field finite and inside the
// ranges of the record format (firmware/drivers/nav_source.h).
#include <cmath>
#include <string>
#include <vector>

#include "host/envi_header.h"
#include "host/flight_inputs.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline void check_line_nav(const std::vector<host::LineNav>& nav, std::size_t lines) {
  if (nav.size() != lines) property_failed("line_nav: not one entry per cube line");
  for (const host::LineNav& n : nav) {
    const double v[7] = {n.t_utc_s,  n.lat_deg,   n.lon_deg, n.height_m,
                         n.roll_deg, n.pitch_deg, n.yaw_deg};
    for (double x : v)
      if (!std::isfinite(x))
        property_failed("line_nav: accepted navigation with a non-finite value");
    if (!(n.t_utc_s > 0) || std::abs(n.lat_deg) > 90 || std::abs(n.lon_deg) > 180 ||
        n.height_m < -1000 || n.height_m > 1e5 || std::abs(n.roll_deg) > 180 ||
        std::abs(n.pitch_deg) > 90 || std::abs(n.yaw_deg) > 360)
      property_failed("line_nav: accepted navigation outside the record format's ranges");
  }
}

inline Outcome feed_line_nav(Bytes data) {
  MemFile file;
  file.assign(data);
  const char* kHeaders[2] = {
      "ENVI\nsamples = 2\nlines = 3\nbands = 1\ndata type = 4\ninterleave = bil\n",
      "ENVI\nsamples = 2\nlines = 3\nbands = 1\ndata type = 4\ninterleave = bil\n"
      "line time utc = {1718964000.02, 1718964000.03, 1718964000.05}\n"};
  bool accepted = false;
  for (const char* text : kHeaders) {
    const host::EnviHeader h = host::parse_envi_header(text, "cube.hdr");
    try {
      check_line_nav(host::read_line_nav(file.path(), 3, h, "cube.bil"), 3);
      accepted = true;
    } catch (const phys::InputError&) {
      // Refused: documented.
    }
  }
  return accepted ? Outcome::kAccepted : Outcome::kRejected;
}

}  // namespace brdf::fuzz
