#include "lut/physics/geometry.h"

#include <cassert>
#include <cmath>
#include <limits>

#include "lut/physics/constants.h"

namespace brdf::phys {

Vec3 direction_from_angles(double theta_rad, double phi_rad) {
  const double st = std::sin(theta_rad);
  return {st * std::cos(phi_rad), st * std::sin(phi_rad), std::cos(theta_rad)};
}

Vec3 direction_from_deg(double theta_deg, double phi_deg) {
  // Exact values at the common angles avoid cos(90 deg) = 6e-17 style residue: a direction
  // given as exactly 90 deg must be exactly on the horizon so that the grazing guards fire.
  const double theta = theta_deg * kDegToRad;
  const double phi = phi_deg * kDegToRad;
  double ct = std::cos(theta), st = std::sin(theta);
  if (theta_deg == 90.0) {
    ct = 0.0;
    st = 1.0;
  }
  if (theta_deg == 0.0) {
    ct = 1.0;
    st = 0.0;
  }
  double cp = std::cos(phi), sp = std::sin(phi);
  const double pr = std::fmod(std::fabs(phi_deg), 90.0);
  if (pr == 0.0) {  // multiples of 90 deg: exact axis values
    const long q = std::lround(phi_deg / 90.0) % 4;
    const long qq = (q + 4) % 4;
    cp = (qq == 0) ? 1.0 : (qq == 2) ? -1.0 : 0.0;
    sp = (qq == 1) ? 1.0 : (qq == 3) ? -1.0 : 0.0;
  }
  return {st * cp, st * sp, ct};
}

ScatterGeometry make_scatter_geometry(Vec3 wi, Vec3 ws) {
  assert(std::fabs(norm(wi) - 1.0) < 1e-9 && std::fabs(norm(ws) - 1.0) < 1e-9);
  assert(wi.z >= -1e-12 && ws.z >= -1e-12);
  ScatterGeometry g;
  g.wi = wi;
  g.ws = ws;
  g.cos_theta_i = wi.z > 0.0 ? wi.z : 0.0;
  g.cos_theta_s = ws.z > 0.0 ? ws.z : 0.0;
  const double rhoi = std::hypot(wi.x, wi.y);
  const double rhos = std::hypot(ws.x, ws.y);
  g.sin_theta_i = rhoi;
  g.sin_theta_s = rhos;

  if (rhoi > 0.0 && rhos > 0.0) {
    g.cos_dphi = (wi.x * ws.x + wi.y * ws.y) / (rhoi * rhos);
    g.sin_dphi = (wi.x * ws.y - wi.y * ws.x) / (rhoi * rhos);
  } else if (rhos > 0.0) {  // w_i along the normal: take phi_i = 0
    g.cos_dphi = ws.x / rhos;
    g.sin_dphi = ws.y / rhos;
  } else {  // w_s along the normal: any azimuth; the specular one is taken
    g.cos_dphi = -1.0;
    g.sin_dphi = 0.0;
  }

  g.h = wi + ws;
  const double hxy = std::hypot(g.h.x, g.h.y);
  const double hn = std::hypot(hxy, g.h.z);
  const Vec3 d = wi - ws;
  const double dn = norm(d);
  g.eta_r = hxy;
  if (hn == 0.0) {
    // w_s = -w_i: both on the horizon, opposite azimuths.
    g.degenerate_half_vector = true;
    g.theta_h_rad = kPi / 2;
    g.cos_theta_h = 0.0;
    g.sin_theta_h = 1.0;
    g.tan_theta_h = std::numeric_limits<double>::infinity();
    g.phi_h_rad = std::atan2(wi.x, -wi.y);  // horizontal, perpendicular to w_i
    g.theta_d_rad = kPi / 2;
    g.cos_theta_d = 0.0;
    g.sin_theta_d = 1.0;
    return g;
  }
  g.theta_h_rad = std::atan2(hxy, g.h.z);
  g.cos_theta_h = g.h.z / hn;
  g.sin_theta_h = hxy / hn;
  g.tan_theta_h = g.h.z > 0.0 ? hxy / g.h.z : std::numeric_limits<double>::infinity();
  g.phi_h_rad = (hxy > 0.0) ? std::atan2(g.h.y, g.h.x) : 0.0;
  // |h|^2 + |d|^2 = 4 for unit vectors; normalizing by hypot keeps cos^2 + sin^2 = 1 exactly.
  const double r = std::hypot(hn, dn);
  g.theta_d_rad = std::atan2(dn, hn);
  g.cos_theta_d = hn / r;
  g.sin_theta_d = dn / r;
  return g;
}

ScatterGeometry scatter_geometry_deg(double theta_i_deg, double phi_i_deg, double theta_s_deg,
                                     double phi_s_deg) {
  return make_scatter_geometry(direction_from_deg(theta_i_deg, phi_i_deg),
                               direction_from_deg(theta_s_deg, phi_s_deg));
}

}  // namespace brdf::phys
