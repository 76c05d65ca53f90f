#pragma once
// The geometry domain a scene needs: local sun and view zenith ranges on the surface facets.
//
// Derivation (conservative, every relative azimuth allowed):
//  * sun zenith z in [z_min, z_max]: given, or the apparent zenith (NREL SPA with refraction)
//    sampled every 60 s over the time window (plus its ends);
//  * view zenith of a pixel at cross-track angle alpha with roll r and pitch p:
//    cos(theta_v) = cos(alpha + r) cos(p), so theta_v <= acos(cos(fov/2 + r_max) cos(p_max));
//  * a facet tilted by t <= t_max (any azimuth) sees the sun at theta_i in
//    [max(0, z_min - t_max), z_max + t_max] and the sensor at theta_s in [0, theta_v + t_max];
//  * with a site pack ([site], lut/bake/site_domain.h) the theta_i and theta_s ranges are the
//    envelope of the site's per-material domains instead (each material's line in `notes`).
// theta_i above 88 deg (sun grazing a facet) is left outside the domain: such pixels are
// flagged; a sun below a facet's horizon is handled by the kernel (no solar term).
// A degenerate theta_i range (flat terrain, fixed sun) is widened to +-0.01 deg so that the
// table axis has a span.
#include <string>
#include <vector>

#include "lut/bake/scene.h"

namespace brdf::bake {

struct GeometryDomain {
  double theta_i_lo_rad = 0, theta_i_hi_rad = 0;
  double theta_s_lo_rad = 0, theta_s_hi_rad = 0;
  double sun_zenith_min_deg = 0, sun_zenith_max_deg = 0, view_zenith_max_deg = 0;
  // The sun's azimuth over a time window (clockwise from north, the arc from lo clockwise to
  // hi); unknown for a zenith range (any azimuth).
  bool sun_azimuth_known = false;
  double sun_azimuth_lo_deg = 0, sun_azimuth_hi_deg = 360;
  std::vector<std::string> notes;
};

// Throws phys::InputError when the sun is below the horizon during the window or the view
// reaches a facet's horizon.
GeometryDomain derive_domain(const Scene& scene);

}  // namespace brdf::bake
