#pragma once
// The site's part of the per-line correction (docs/site.md): every pixel of a push-broom line
// georeferenced on a site pack (lut/site/georef.h), then its own facet frame from the terrain
// normal of the cell it sees, w_i and w_s in that frame, its material resolved against the
// table, the terrain shadow and the flags the correction presets.
//
// Frames. Inputs are in the local east-north-up frame of the aircraft's position (the board's
// sensor model, flat configuration, gives each pixel's w_s there; the ephemeris gives the sun's
// direction there). The look ray -w_s is straight in ECEF (lut/site/georef.h). At the ground
// point both directions are rotated into the ENU frame of that point (true north; the verticals
// of a 3 km site tilt by 0.03 deg), then into the facet frame of the cell's unit normal
// (lut/line/facet_frame.h; the stored normal has up > 0, so the frame is never degenerate).
//
// Per pixel, from the ray's fate:
//   hit, material      w_i, w_s in the facet frame; the table's material index; sun_blocked when
//                      the sun is below the cell's terrain horizon in its azimuth sector
//                      (site::terrain_shadowed: L_S = 0)
//   hit, `none`        material rt::kNoMaterial (no correction, NaN products)
//   off site           kFlagOffSite preset, material rt::kNoMaterial; w_i, w_s in the flat frame
//                      of the aircraft (finite, never used for a product)
//   no data (DEM hole) kFlagNoData preset, likewise
// Standard library, lut/runtime and lut/site only (the board links it).
#include <cstdint>
#include <string>
#include <vector>

#include "lut/runtime/kernel.h"
#include "lut/site/georef.h"
#include "lut/site/site_pack.h"

namespace brdf::line {

// Flags the per-line correction presets (docs/per-pixel-inputs.md: bits 16 and 20).
inline constexpr std::uint32_t kFlagOffSite = 1u << 16;  // the look ray leaves the site
inline constexpr std::uint32_t kFlagNoData = 1u << 20;   // the look ray meets a DEM hole

// One line's per-pixel results, sized once by the geometry (no allocation per line).
struct SiteLine {
  std::vector<double> wi, ws;  // 3 per pixel, facet frame (wi: towards the sun)
  std::vector<std::uint32_t> material;
  std::vector<std::uint32_t> preset_flags;
  std::vector<std::uint8_t> sun_blocked;
  std::vector<site::GroundHit> hits;
};

// Counts of a run (pixels by the ray's fate).
struct SiteCounts {
  std::uint64_t hits = 0, off_site = 0, no_data = 0, no_material = 0, shadowed = 0;
};

class SiteLineGeometry {
 public:
  // The pack's material names are resolved against the table's (site::resolve_materials): a
  // pack naming a material the table lacks is refused with one lut::FormatError line naming
  // both files and the missing names.
  SiteLineGeometry(const site::SiteReader& site, const std::vector<std::string>& table_materials,
                   const std::string& table_source, std::uint32_t pixels);
  std::uint32_t pixels() const { return pixels_; }
  const site::SiteReader& site() const { return site_; }
  SiteLine make_line() const;

  // position: the sensor (WGS-84, ellipsoidal height); ws_enu: 3 per pixel, unit, towards the
  // sensor, in the ENU frame of the position; sun_enu: unit, towards the sun, same frame.
  void georeference(const site::Geodetic& position, const double* ws_enu, const double sun_enu[3],
                    SiteLine& out, SiteCounts& counts) const;

  // The table's material index of a hit (rt::kNoMaterial when none, off site or no data).
  std::uint32_t table_material(const site::GroundHit& hit) const;

 private:
  void facet_pixel(const site::GroundHit& hit, const site::Vec3& ws_ecef,
                   const site::Vec3& sun_ecef, double* wi, double* ws, std::uint8_t& blocked) const;

  const site::SiteReader& site_;
  std::vector<std::uint8_t> site_to_table_;
  std::uint32_t pixels_;
};

}  // namespace brdf::line
