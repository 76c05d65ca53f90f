#pragma once
// The double-precision reference chain: what the fixed-point runtime is measured against.
//
// Band model (DECISION, documented in docs/lut-format.md): per band b with a Gaussian response
// of its FWHM,
//   E_sun,b = Omega_sun L_band,b(T_sun)          band-integrated solar blackbody (radiometry.h)
//   L_down,b = L_band,b(T_atm)                   the seed's blackbody shell (or given per band)
//   L_S,b = E_sun,b cos(theta_i) f(w_i, w_s, lambda_b)
//   rho_H,b = HDR(theta_s, lambda_b)             eqs 1, 29 (reflectance.h, adaptive quadrature)
//                                                plus the model's coherent share (MBK family:
//                                                exp(-g_s) F(theta_s)), so eps = 1 - rho_H is
//                                                1 - (HDR_coherent + HDR_incoherent)
//   L_p = tau_b (L_S,b + (1 - rho_H,b) L_band,b(T_o) + rho_H,b L_down,b) + L_path,b
// i.e. the material's BRDF and rho_H at the band centre and every Planck term integrated over
// the band's response. A material property varies by a fraction of a percent across a 0.05 um
// band (metals, paints), a Planck term by several percent, hence this split. Inversion:
//   L_band,b(T_o) = ((L_p - L_path)/tau - L_S - rho_H L_down) / (1 - rho_H),  T_o by the
// band's brightness temperature (safeguarded Newton on L_band, to 1e-10 K).
//
// With a spectral atmosphere file (docs/atmosphere.md) the emission is exact inside the band:
// the at-sensor emission int R tau eps L_B(T) = eps B~_b(T), B~_b(T) = int R tau L_B(T)
// (the band's own transmission inside the integral), and with the table's one tau_b per band
//   L_p = tau_b (L_S + eps E_b(T) + rho_H L_down) + L_path,   E_b(T) = B~_b(T) / tau_b,
// exactly, because tau_b L_S and tau_b L_down are the exact integrals int R tau E_sun cos f and
// int R tau L_down (atmosphere.h) whatever tau_b is. So the same inversion as above, with E_b in
// place of L_band, recovers T exactly at every temperature: emission_radiance is E_b and
// emission_bt its inverse. Without a file tau is constant inside the band and E_b = L_band.
// band_radiance / band_bt stay the plain band Planck (at-sensor brightness temperatures).
#include <cstddef>
#include <map>
#include <mutex>
#include <vector>

#include "lut/bake/scene.h"
#include "lut/io/atmosphere_bands.h"
#include "lut/physics/geometry.h"

namespace brdf::bake {

struct BandConstants {
  phys::SpectralBand band;
  double tau = 1, path = 0, down = 0, sun = 0, sat = 0;  // see correction_table.h columns
};

// The directions of solar-table coordinates (theta_i, p, q): w_i = (sin, 0, cos theta_i), the
// half vector along (p, q, 1) and w_s = 2 (w_i . h) h - w_i, the mirror image of w_i about h.
// When w_s would be at or below 0.1 deg above the horizon (a node of the bounding box outside
// every domain) the slope is shortened along its direction until w_s is 0.1 deg above the
// horizon, and *clamped is set: the table stays finite and smooth where stencils can reach.
void table_directions(double theta_i_rad, double p, double q, phys::Vec3* wi, phys::Vec3* ws,
                      bool* clamped = nullptr);

class Reference {
 public:
  explicit Reference(const Scene& scene);

  const Scene& scene() const { return scene_; }
  std::size_t bands() const { return bands_.size(); }
  const BandConstants& band(std::size_t b) const { return bands_[b]; }

  double band_radiance(std::size_t b, double T_K) const;
  double band_radiance_dT(std::size_t b, double T_K) const;
  double band_bt(std::size_t b, double L) const;
  // The emission's band radiance E_b(T) (above), its derivative, and its inverse.
  bool weighted_emission() const { return !weighted_.empty(); }
  double emission_radiance(std::size_t b, double T_K) const;
  double emission_radiance_dT(std::size_t b, double T_K) const;
  double emission_bt(std::size_t b, double L) const;
  // The band's quadrature over the scene's atmosphere file (weighted_emission() only).
  const io::BandQuadrature& emission_quadrature(std::size_t b) const { return weighted_[b]; }

  // L_S,b = E_sun,b cos(theta_i) f (W m^-2 sr^-1 um^-1); 0 when the sun is below the horizon.
  // f is the model's eval(), i.e. WITHOUT a coherent delta (MBK family): the reflected image of
  // the sun's disc, exp(-g_s) F L_sun x (overlap of the pixel's cone with the sun's mirror image
  // / pixel solid angle), is excluded here and in the table alike, so the two agree; a pixel
  // whose cone holds the sun's mirror image is not corrected for it (known limitation,
  // docs/lut-format.md section 8).
  double solar(std::size_t m, std::size_t b, const phys::ScatterGeometry& g) const;
  // The coherent glint (lut/runtime/coherent_glint.h), in double from the model and the scene.
  // C_b(theta_i) = exp(-g_s) F(theta_i) (the model's coherent_reflectance) averaged over the
  // band's response R: int R C / int R (Gauss-Legendre on the truncated Gaussian; the centre for
  // a monochromatic band). 0 for models without a coherent part.
  double coherent(std::size_t m, std::size_t b, double theta_i_rad) const;
  // Whether material m has a coherent part at all (its C is positive somewhere in the scene's
  // bands at normal incidence or at 60 deg): materials without one never flag.
  bool has_coherent(std::size_t m) const;
  // tau_b L_sun,b: the sun's radiance at the sensor (L_sun,b = E_sun,b / Omega_sun, the sun as
  // the scene models it), and the sun's angular radius (from Omega_sun = 2 pi (1 - cos r)).
  double sun_at_sensor(std::size_t b) const;
  double sun_radius_rad() const;
  // The IFOV and the normal margin of the scene (rad); coherent_fraction: the share of the
  // pixel's cone covered by the sun's mirror image (radius sun + 2 x margin) at g.
  double pixel_radius_rad() const { return 0.5 * scene_.ifov_rad(); }
  double image_radius_rad() const;
  double coherent_fraction(const phys::ScatterGeometry& g) const;
  // The predicted at-sensor coherent signal tau_b L_sun,b C_b x fraction, and whether it
  // saturates band b (signal + L_path,b >= L_sat,b): such a band is not corrected.
  double coherent_signal(std::size_t m, std::size_t b, const phys::ScatterGeometry& g) const;
  bool coherent_saturates(std::size_t m, std::size_t b, const phys::ScatterGeometry& g) const;
  // rho_H,b(theta_s) by the HDR integral (cached per material, band and theta_s).
  double rho_h(std::size_t m, std::size_t b, double theta_s_rad) const;

  struct Inverse {
    double emission = 0;            // L_e
    double temperature_K = 0;       // NaN when L_e <= 0
    double glint = 0;               // tau L_S / L_p
    double lambertian_delta_K = 0;  // NaN when undefined
  };
  Inverse invert(std::size_t b, double lp, double ls, double rho, double cos_theta_i) const;
  // eqs 2-3 forward.
  double forward(std::size_t b, double ls, double rho, double T_K) const;

 private:
  const Scene& scene_;
  std::vector<BandConstants> bands_;
  std::vector<bool> has_coherent_;            // per material
  std::vector<io::BandQuadrature> weighted_;  // per band, with a spectral atmosphere file
  mutable std::mutex mutex_;
  mutable std::map<std::tuple<std::size_t, std::size_t, double>, double> rho_cache_;
};

}  // namespace brdf::bake
