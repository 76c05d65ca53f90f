#pragma once
// Per-pixel direct georeferencing of push-broom lines on a site pack, and the georeferenced
// products of a replay: PREFIX_igm and PREFIX_material (docs/site.md).
//
// The look ray of pixel p: the firmware's sensor model (firmware/geometry/sensor_model.h, flat
// configuration: w_s in the local ENU frame of the aircraft's position) gives the direction
// -w_s; it starts at the navigation position (WGS-84 latitude, longitude, ellipsoidal height)
// and meets the site's terrain (lut/site/georef.h). The sensor model's own flat-Earth note
// does not apply here: the ray is straight in ECEF and the terrain is on the ellipsoid.
//
// Products (ENVI, BIP, little-endian, one line per cube line, pixels = samples):
//   PREFIX_igm       float64, 3 bands lat_deg, lon_deg, height_m of each pixel's ground point
//                    (WGS-84, ellipsoidal height); NaN off site and where the ray reaches a
//                    DEM hole
//   PREFIX_material  uint8, the correction table's material index of the pixel's cell;
//                    255 = none (the site's `none`, off site, no data)
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "firmware/geometry/sensor_model.h"
#include "host/cube_io.h"
#include "host/flight_inputs.h"
#include "lut/line/site_line.h"
#include "lut/site/georef.h"

namespace brdf::host {

// The ground points of a line through the per-line correction's own georeferencing
// (lut/line/site_line.h, the board's and the replay's), for the products alone.
class SiteLineGeoref {
 public:
  // The pack's material names are resolved against the table's (lut::FormatError naming the
  // missing ones).
  SiteLineGeoref(const site::SiteReader& site, const fw::SensorModelConfig& sensor,
                 const std::vector<std::string>& table_materials, const std::string& table_source);
  std::uint32_t pixels() const { return flat_.pixels(); }
  // The ground hit of every pixel of one line (out is resized to pixels()).
  void line(const LineNav& nav, std::vector<site::GroundHit>& out) const;
  // The table's material index of a hit (255 when none, off site or no data).
  std::uint8_t table_material(const site::GroundHit& hit) const;

 private:
  fw::SensorModel flat_;
  line::SiteLineGeometry geometry_;
  mutable line::SiteLine line_;
  mutable std::vector<double> ws_;
};

class SiteProducts {
 public:
  // Creates PREFIX_igm.bip / PREFIX_material.bip (and their .hdr). phys::InputError naming the
  // path when it cannot.
  SiteProducts(const std::string& prefix, std::size_t samples, std::size_t lines);
  void write_line(std::size_t line, const std::vector<site::GroundHit>& hits,
                  const SiteLineGeoref& georef);
  void close();

 private:
  RasterWriter igm_, material_;
  std::vector<double> igm_line_;
  std::vector<std::uint8_t> material_line_;
};

}  // namespace brdf::host
