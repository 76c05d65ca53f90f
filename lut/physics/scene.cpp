#include "lut/physics/scene.h"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "lut/physics/errors.h"
#include "lut/physics/radiometry.h"

namespace brdf::phys {

namespace {

[[noreturn]] void reject(const char* name, double value, const char* requirement) {
  std::ostringstream os;
  os.precision(10);
  os << "scene: " << name << " = " << value << " " << requirement;
  throw InputError(os.str());
}

bool finite_nonnegative(double v) { return v >= 0.0 && !std::isinf(v); }

void validate(const SceneConditions& c) {
  if (!finite_nonnegative(c.T_sun_K))
    reject("T_sun_K", c.T_sun_K, "must be a finite temperature >= 0 K");
  if (!finite_nonnegative(c.T_object_K))
    reject("T_object_K", c.T_object_K, "must be a finite temperature >= 0 K");
  if (!finite_nonnegative(c.T_atm_K))
    reject("T_atm_K", c.T_atm_K, "must be a finite temperature >= 0 K");
  if (!(c.transmission >= 0.0 && c.transmission <= 1.0))
    reject("transmission", c.transmission, "must be in [0, 1]");
  if (!finite_nonnegative(c.path_radiance))
    reject("path_radiance", c.path_radiance, "must be finite and >= 0 W m^-2 sr^-1 um^-1");
}

}  // namespace

SceneRadiance scene_radiance_from_brdf(double brdf_per_sr, double cos_theta_i, double rho_H,
                                       double wavelength_um, const SceneConditions& c) {
  validate(c);
  if (!finite_nonnegative(brdf_per_sr)) reject("f_r", brdf_per_sr, "must be finite and >= 0 1/sr");
  if (!(rho_H >= 0.0 && rho_H <= 1.0))
    reject("rho_H", rho_H, "must be in [0, 1] (HDR of an opaque surface)");
  if (std::isnan(cos_theta_i)) reject("cos_theta_i", cos_theta_i, "is NaN");
  if (!(wavelength_um > 0.0) || std::isinf(wavelength_um))
    reject("wavelength_um", wavelength_um, "must be a positive wavelength");

  const double omega_sun_sr = sun_solid_angle_sr(c.sun_radius_m, c.sun_distance_m);
  const double tau = c.transmission;
  SceneRadiance r;
  // Guard: the Sun below the local horizon of the surface (cos theta_i <= 0) adds no direct
  // reflection; the BRDF value is not used then.
  if (cos_theta_i > 0.0) {
    const double E_sun = omega_sun_sr * planck_radiance(wavelength_um, c.T_sun_K);
    // eq 3 (solar term)
    r.L_sun = tau * E_sun * std::fmin(cos_theta_i, 1.0) * brdf_per_sr;
  }
  // eq 3 (self-emission, Kirchhoff: emissivity 1 - rho_H)
  r.L_emit = tau * (1.0 - rho_H) * planck_radiance(wavelength_um, c.T_object_K);
  // eq 3 (reflected downwelling from a blackbody shell at T_a)
  r.L_down = tau * rho_H * planck_radiance(wavelength_um, c.T_atm_K);
  r.L_path = c.path_radiance;
  // eq 2 with transmission
  r.L_total = r.L_sun + r.L_emit + r.L_down + r.L_path;
  // eq 5
  r.T_b_K = brightness_temperature(wavelength_um, r.L_total);
  return r;
}

SceneRadiance scene_radiance(const BrdfModel& model, const ScatterGeometry& geometry,
                             double wavelength_um, double rho_H, const SceneConditions& c) {
  const double f = geometry.cos_theta_i > 0.0 ? model.eval(geometry, wavelength_um) : 0.0;
  return scene_radiance_from_brdf(f, geometry.cos_theta_i, rho_H, wavelength_um, c);
}

std::vector<Table21Column> table_2_1(const SceneConditions& c, double wavelength_um,
                                     double theta_i_deg) {
  std::vector<Table21Column> out;
  const double cos_theta_i = std::cos(theta_i_deg * kDegToRad);
  for (double rho_d : {0.1, 0.5, 0.9}) {
    // eq 4: a Lambertian surface, f_r = rho_d / pi and rho_H = rho_d.
    const SceneRadiance s =
        scene_radiance_from_brdf(rho_d / kPi, cos_theta_i, rho_d, wavelength_um, c);
    out.push_back({rho_d, s.L_sun / s.L_total, s.L_emit / s.L_total, s.L_down / s.L_total});
  }
  return out;
}

std::string format_table_2_1(const SceneConditions& c) {
  const auto cols = table_2_1(c);
  std::ostringstream os;
  char buf[160];
  os << "Table 2.1. Ratio of radiance component to total radiance, assuming Lambertian BRDF\n";
  std::snprintf(buf, sizeof buf,
                "(lambda = 8 um, theta_i = 45 deg, T_sun = %g K, T_o = %g K, T_a = %g K, "
                "Omega_sun = %.5g sr)\n",
                c.T_sun_K, c.T_object_K, c.T_atm_K,
                sun_solid_angle_sr(c.sun_radius_m, c.sun_distance_m));
  os << buf;
  os << "         ";
  for (const auto& col : cols) {
    std::snprintf(buf, sizeof buf, "  rho_d = %.1f", col.rho_d);
    os << buf;
  }
  os << "\n";
  const auto row = [&](const char* label, double Table21Column::*field) {
    std::snprintf(buf, sizeof buf, "%-9s", label);
    os << buf;
    for (const auto& col : cols) {
      std::snprintf(buf, sizeof buf, "  %11.4f", col.*field);
      os << buf;
    }
    os << "\n";
  };
  row("L_S/L_P", &Table21Column::sun_fraction);
  row("L_e/L_P", &Table21Column::emit_fraction);
  row("L_d/L_P", &Table21Column::down_fraction);
  return os.str();
}

}  // namespace brdf::phys
