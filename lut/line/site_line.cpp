#include "lut/line/site_line.h"

#include <array>
#include <cmath>

#include "lut/line/facet_frame.h"

namespace brdf::line {
namespace {

constexpr double kDeg = 180.0 / 3.14159265358979323846;

double dot(const site::Vec3& a, const site::Vec3& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2];
}

// ENU components (basis of enu_basis) to ECEF.
site::Vec3 enu_to_ecef_dir(const std::array<site::Vec3, 3>& basis, const double* v) {
  site::Vec3 d{};
  for (std::size_t k = 0; k < 3; ++k)
    d[k] = v[0] * basis[0][k] + v[1] * basis[1][k] + v[2] * basis[2][k];
  return d;
}

}  // namespace

SiteLineGeometry::SiteLineGeometry(const site::SiteReader& site,
                                   const std::vector<std::string>& table_materials,
                                   const std::string& table_source, std::uint32_t pixels)
    : site_(site),
      site_to_table_(site::resolve_materials(site.material_names(), table_materials, site.path(),
                                             table_source)),
      pixels_(pixels) {}

SiteLine SiteLineGeometry::make_line() const {
  SiteLine l;
  l.wi.resize(3 * std::size_t{pixels_});
  l.ws.resize(3 * std::size_t{pixels_});
  l.material.resize(pixels_);
  l.preset_flags.resize(pixels_);
  l.sun_blocked.resize(pixels_);
  l.hits.resize(pixels_);
  return l;
}

std::uint32_t SiteLineGeometry::table_material(const site::GroundHit& hit) const {
  if (hit.status != site::HitStatus::kHit || hit.cell.material == site::kMaterialNone ||
      hit.cell.material >= site_to_table_.size())
    return rt::kNoMaterial;
  const std::uint8_t m = site_to_table_[hit.cell.material];
  return m == site::kMaterialNone ? rt::kNoMaterial : m;
}

void SiteLineGeometry::facet_pixel(const site::GroundHit& hit, const site::Vec3& ws_ecef,
                                   const site::Vec3& sun_ecef, double* wi, double* ws,
                                   std::uint8_t& blocked) const {
  const auto local = site::enu_basis(hit.geodetic.lat_deg, hit.geodetic.lon_deg);
  const site::Vec3 ws_l{dot(ws_ecef, local[0]), dot(ws_ecef, local[1]), dot(ws_ecef, local[2])};
  const site::Vec3 sun_l{dot(sun_ecef, local[0]), dot(sun_ecef, local[1]), dot(sun_ecef, local[2])};
  const FacetFrame f = FacetFrame::from_normal_enu(hit.cell.normal_enu.data());
  f.to_surface(sun_l.data(), wi);
  f.to_surface(ws_l.data(), ws);
  const double sun_azimuth_deg = std::atan2(sun_l[0], sun_l[1]) * kDeg;
  const double sun_elevation_deg = std::asin(std::fmax(-1.0, std::fmin(1.0, sun_l[2]))) * kDeg;
  blocked = site::terrain_shadowed(hit.cell, sun_azimuth_deg, sun_elevation_deg) ? 1 : 0;
}

void SiteLineGeometry::georeference(const site::Geodetic& position, const double* ws_enu,
                                    const double sun_enu[3], SiteLine& out,
                                    SiteCounts& counts) const {
  const site::Vec3 origin = site::geodetic_to_ecef(position);
  const site::RayOrigin start = site::ray_origin(site_, origin);  // shared by the line's rays
  const auto basis = site::enu_basis(position.lat_deg, position.lon_deg);
  const site::Vec3 sun_ecef = enu_to_ecef_dir(basis, sun_enu);
  for (std::size_t p = 0; p < pixels_; ++p) {
    const site::Vec3 ws_ecef = enu_to_ecef_dir(basis, ws_enu + 3 * p);
    const site::Ray ray{origin, {-ws_ecef[0], -ws_ecef[1], -ws_ecef[2]}};
    site::GroundHit& hit = out.hits[p];
    hit = site::intersect(site_, ray, start);
    double* wi = &out.wi[3 * p];
    double* ws = &out.ws[3 * p];
    out.sun_blocked[p] = 0;
    out.preset_flags[p] = 0;
    out.material[p] = table_material(hit);
    if (hit.status == site::HitStatus::kHit) {
      facet_pixel(hit, ws_ecef, sun_ecef, wi, ws, out.sun_blocked[p]);
      ++counts.hits;
      counts.no_material += out.material[p] == rt::kNoMaterial;
      counts.shadowed += out.sun_blocked[p];
      continue;
    }
    // Off site or a DEM hole: finite directions of the flat frame, no material, the flag.
    for (std::size_t k = 0; k < 3; ++k) {
      wi[k] = sun_enu[k];
      ws[k] = ws_enu[3 * p + k];
    }
    if (hit.status == site::HitStatus::kOffSite) {
      out.preset_flags[p] = kFlagOffSite;
      ++counts.off_site;
    } else {
      out.preset_flags[p] = kFlagNoData;
      ++counts.no_data;
    }
  }
}

}  // namespace brdf::line
