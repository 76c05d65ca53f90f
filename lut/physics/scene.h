#pragma once
// The scene model of seed chapter II (eqs 2-3), with atmospheric transmission and path
// radiance, at one wavelength:
//
//   L_S = E_sun cos(theta_i) f_r(w_i, w_s, lambda),  E_sun = Omega_sun L_B(T_sun, lambda)
//   L_e = (1 - rho_H(w_s)) L_B(T_o, lambda)          (Kirchhoff, opaque surface)
//   L_d = rho_H(w_s) L_B(T_a, lambda)                (downwelling from a blackbody shell)
//   L_p = tau (L_S + L_e + L_d) + L_path,            T_b = BT(L_p)  (eq 5)
//
// Conventions: local surface frame (z = surface normal); w_i points to the Sun, w_s to the
// sensor; wavelengths in um, radiances in W m^-2 sr^-1 um^-1, temperatures in K.
// The components of SceneRadiance are given as they arrive at the sensor pupil (the three
// surface terms multiplied by tau), so L_sun + L_emit + L_down + L_path = L_total and
// L_sun / L_total is the solar-glint fraction of the observed radiance.
#include <string>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"

namespace brdf::phys {

struct SceneConditions {
  double T_sun_K = 5800.0;     // solar blackbody temperature (seed section 2.1)
  double T_object_K = 300.0;   // object (graybody) temperature
  double T_atm_K = 250.0;      // downwelling shell blackbody temperature
  double transmission = 1.0;   // tau, surface -> sensor, in [0, 1]
  double path_radiance = 0.0;  // L_path, W m^-2 sr^-1 um^-1, >= 0
  double sun_radius_m = kSunRadius_m;
  double sun_distance_m = kSunDistance_m;
};

struct SceneRadiance {
  double L_sun = 0.0;    // tau L_S, reflected sunlight
  double L_emit = 0.0;   // tau L_e, self-emission
  double L_down = 0.0;   // tau L_d, reflected downwelling
  double L_path = 0.0;   // path radiance
  double L_total = 0.0;  // L_p at the pupil
  double T_b_K = 0.0;    // brightness temperature of L_total (eq 5)
};

// eqs 2-3 from the BRDF value f_r (1/sr) of the sun-surface-sensor geometry, the cosine of the
// solar incidence angle on the surface, and rho_H(w_s) (HDR, eq 1; rho_d for a Lambertian).
// cos_theta_i <= 0 means the Sun is below the local horizon of the surface: L_S = 0.
// Throws InputError for NaN anywhere, f_r < 0, rho_H outside [0, 1], a negative temperature,
// tau outside [0, 1], L_path < 0, or an invalid sun radius/distance.
SceneRadiance scene_radiance_from_brdf(double brdf_per_sr, double cos_theta_i, double rho_H,
                                       double wavelength_um,
                                       const SceneConditions& conditions = {});

// eqs 2-3 for a model in a geometry (w_i = Sun, w_s = sensor). rho_H is computed by the caller
// (hdr() of reflectance.h, or rho_d for a Lambertian surface).
SceneRadiance scene_radiance(const BrdfModel& model, const ScatterGeometry& geometry,
                             double wavelength_um, double rho_H,
                             const SceneConditions& conditions = {});

// Table 2.1 of the seed: ratios of each component to L_P for a Lambertian surface (eq 4,
// rho_H = rho_d) at lambda = 8 um and theta_i = 45 deg, for rho_d = 0.1, 0.5, 0.9.
struct Table21Column {
  double rho_d = 0.0;
  double sun_fraction = 0.0;   // L_S / L_P
  double emit_fraction = 0.0;  // L_e / L_P
  double down_fraction = 0.0;  // L_d / L_P
};
std::vector<Table21Column> table_2_1(const SceneConditions& conditions = {},
                                     double wavelength_um = 8.0, double theta_i_deg = 45.0);

// The table as text, laid out as in the seed (4 decimals), with the conditions used.
std::string format_table_2_1(const SceneConditions& conditions = {});

}  // namespace brdf::phys
