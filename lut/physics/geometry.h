#pragma once
// Scattering geometry in the local surface frame.
//
// Conventions (used by every physics header):
//  * z is the macro-surface normal. w_i points from the surface towards the source, w_s from
//    the surface towards the observer; both are unit vectors with z >= 0.
//  * Spherical angles: w = (sin(theta) cos(phi), sin(theta) sin(phi), cos(theta)).
//  * Isotropic materials use phi_i = 0; in-plane forward scatter (the specular direction) is
//    phi_s = 180 deg and in-plane backscatter is phi_s = 0 (the seed's convention; Q in
//    eqs 100-104 and the direction cosines of eq 98 carry the matching shift by pi).
//  * Complex index of refraction n + i*kappa with kappa >= 0 (absorbing medium).
//  * Angles are radians inside the library and degrees at the user interfaces.
#include "lut/physics/vec3.h"

namespace brdf::phys {

// Unit vector for polar angle theta (from the normal) and azimuth phi, both in radians.
Vec3 direction_from_angles(double theta_rad, double phi_rad);
Vec3 direction_from_deg(double theta_deg, double phi_deg);

// Mirror direction of w about the macro-surface normal (phi + pi at the same theta).
constexpr Vec3 mirror_direction(Vec3 w) { return {-w.x, -w.y, w.z}; }

// Everything the models need about one (w_i, w_s) pair, computed once and robustly.
//
// Half/difference angles (eqs 33-35) come from the unnormalized half vector h = w_i + w_s:
//   theta_h = atan2(|h_xy|, h_z),  theta_d = atan2(|w_i - w_s|, |h|).
// The literal acos forms of eqs 34-35 lose all accuracy near exact specular (theta_h -> 0)
// and exact backscatter (theta_d -> 0); these forms keep full relative accuracy there.
struct ScatterGeometry {
  Vec3 wi, ws;
  double cos_theta_i = 1, sin_theta_i = 0;
  double cos_theta_s = 1, sin_theta_s = 0;
  // Azimuth of w_s relative to w_i: cos/sin of (phi_s - phi_i). When either direction is the
  // normal the relative azimuth is arbitrary; phi_i = 0 is then taken and, if w_s is the
  // normal too, phi_s = 180 deg (every quantity here is invariant to that choice).
  double cos_dphi = -1, sin_dphi = 0;
  Vec3 h;  // unnormalized half vector w_i + w_s
  double theta_h_rad = 0, cos_theta_h = 1, sin_theta_h = 0;
  double tan_theta_h = 0;  // +inf when h_z == 0 (both directions at the horizon)
  double phi_h_rad = 0;    // azimuth of h (anisotropic distributions)
  double theta_d_rad = 0, cos_theta_d = 1, sin_theta_d = 0;
  // eq 99: eta_r = |(delta alpha, delta beta)| = |h_xy|, the distance in direction-cosine
  // space between the scattered direction and the specular direction.
  double eta_r = 0;
  // w_i + w_s == 0 can only happen with both directions on the horizon; theta_h is then
  // undefined and set to pi/2 (theta_d = pi/2). Models treat this as a grazing case.
  bool degenerate_half_vector = false;
};

// Requires unit vectors in the upper hemisphere (z >= 0, within rounding).
ScatterGeometry make_scatter_geometry(Vec3 wi, Vec3 ws);

// Convenience: from the interface angles in degrees.
ScatterGeometry scatter_geometry_deg(double theta_i_deg, double phi_i_deg, double theta_s_deg,
                                     double phi_s_deg);

}  // namespace brdf::phys
