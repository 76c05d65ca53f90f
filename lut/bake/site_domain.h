#pragma once
// The geometry a scene needs, from its site pack (`[site] file = "..."`, lut/site/site_pack.h):
// per material, the local sun and view zenith ranges over the facets where that material lies,
// instead of one tilt bound for the whole scene. Normative description: docs/site.md ("The
// baker's domains from the site").
//
// For every cell of a material (holes skipped) the stored unit normal n (the one the per-line
// correction gives the kernel: decoded from the pack's Q1.15, so nothing is interpolated) meets
//  * the sun: directions s with zenith in [z_lo, z_hi] and azimuth in the flight's arc (any
//    azimuth for a zenith range without a time window): theta_i = angle(n, s) over that box,
//    in closed form (incidence_range);
//  * the sensor: any heading, view zenith up to v_max (fov/2 + roll and pitch, lut/bake/
//    domain.h): theta_s in [0, tilt + v_max].
// A material's domain is the union over its cells: the largest tilt, not a quantile, because the
// kernel receives exactly these normals and a quantile would flag the pixels on the steepest
// cells as outside the domain (lost), while the maximum only costs table size. The 99th
// percentile is reported beside it to show how far outliers stretch it. A material of the scene
// with no cell in the pack is not baked. The table's domain is the envelope of its materials'
// domains: a table has one domain that every material's axes cover (lut/runtime).
#include <cstdint>
#include <string>
#include <vector>

namespace brdf::site {
class SiteReader;
}

namespace brdf::bake {

// The sun's directions over the flight: zenith [zenith_lo_deg, zenith_hi_deg] and azimuth
// (clockwise from true north) on the arc from azimuth_lo_deg clockwise to azimuth_hi_deg, or
// any azimuth.
struct SunBox {
  double zenith_lo_deg = 0, zenith_hi_deg = 0;
  bool any_azimuth = true;
  double azimuth_lo_deg = 0, azimuth_hi_deg = 360;
};

struct AngleRange {
  double lo_deg = 0, hi_deg = 0;
};

// The smallest and largest angle between a facet normal of the given tilt and aspect (azimuth
// of its horizontal part, clockwise from north) and the sun's directions in the box.
AngleRange incidence_range(double tilt_deg, double aspect_deg, const SunBox& sun);

struct SiteMaterialDomain {
  std::string name;
  std::uint64_t cells = 0;
  double tilt_max_deg = 0, tilt_p99_deg = 0;
  double theta_i_lo_deg = 0, theta_i_hi_deg = 0, theta_s_hi_deg = 0;
  std::string line;  // one line: what was chosen and why
};

struct SiteDomain {
  std::string file;                           // the pack (resolved path)
  std::vector<SiteMaterialDomain> materials;  // present materials, in the scene's order
  std::vector<std::string> absent;            // scene materials without a cell: not baked
  std::vector<std::string> lines;             // per material (present and absent), then the table
  double theta_i_lo_deg = 0, theta_i_hi_deg = 0, theta_s_hi_deg = 0;  // envelope
  double tilt_max_deg = 0;
  std::uint64_t none_cells = 0, hole_cells = 0;
};

// Reads every tile of the pack once. phys::InputError (one line naming the scene and the pack)
// when the pack names a material the scene lacks or no scene material lies on the site.
SiteDomain site_domain(const site::SiteReader& pack, const std::vector<std::string>& materials,
                       const SunBox& sun, double view_zenith_max_deg, const std::string& source);

}  // namespace brdf::bake
