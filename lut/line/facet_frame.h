#pragma once
// The local facet frame of a unit normal given in east-north-up (the sensor model's convention,
// firmware/geometry/sensor_model.h): z = the normal, x = east with its component along the
// normal removed, normalized, y = z cross x. Guard: a vertical facet facing east or west, where
// east is the normal itself, takes x = north. The kernel uses relative azimuths only
// (rt::prepare_geometry), so the choice of x changes no result. One implementation for the
// host's normals rasters (host/flight_inputs.h) and the site's cells (lut/line/site_line.h).
namespace brdf::line {

struct FacetFrame {
  double x[3], y[3], z[3];
  static FacetFrame from_normal_enu(const double n_enu[3]);
  // The components of an ENU vector in the frame.
  void to_surface(const double enu[3], double out[3]) const;
};

}  // namespace brdf::line
