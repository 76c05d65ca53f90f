#pragma once
// The scene's spectral atmosphere (docs/atmosphere.md): per-band constants from the file for
// today's one-value-per-band tables, and the full-resolution at-sensor truth that tables are
// measured against (`brdf lut-check --atmosphere-truth`).
//
// Band constants (DECISION; io::band_atmosphere): L_path,b = int R L_path; tau_b the minimax
// constant for the emission over the object temperatures; L_down,b = int R tau L_down / tau_b;
// E_sun,b = int R tau E_sun / tau_b. The path, downwelling and solar terms are then exact for
// any line structure; the emission is inverted through the atmosphere-weighted band Planck
// B~_b(T) = int R tau L_B(T) (reference.h, correction_table.h: exact at every temperature).
// emission_error_K per band is what the plain band Planck with the minimax tau_b would leave.
// Sun: the file's solar_irradiance column; or [[atmosphere.sun]] files (solar_irradiance at
// several sun zeniths), the band solar integrals interpolated linearly in the sun zenith to the
// middle of the scene's sun zenith range (the table holds one value per band; the spread over
// the range is reported); or, with neither, the scene's blackbody sun Omega L_B(T_sun) reaching
// the ground unattenuated (tau_sun = 1: the file's transmission is the view path's, not the
// sun's), times the view path's tau.
#include <cstddef>
#include <memory>
#include <string>
#include <vector>

#include "lut/bake/reference.h"
#include "lut/bake/scene.h"
#include "lut/io/atmosphere_bands.h"

namespace brdf::bake {

// Fills scene.transmission, path_radiance, downwelling and solar_irradiance (and
// scene.atmosphere_bands) from scene.atmosphere and scene.atmosphere_sun. sun_zenith_min/max:
// the scene's sun zenith range (deg). Throws phys::InputError (coverage of a band, an opaque
// band, sun nodes that do not cover the range).
void apply_atmosphere(Scene& scene, double sun_zenith_min_deg, double sun_zenith_max_deg);

// A few lines for the bake report: what the file gave and what it leaves.
std::string describe_atmosphere(const Scene& scene);

// What the band model leaves with the atmosphere-weighted emission: the material's eps and f
// varying inside the band, which the model takes at the band centre (reference.h). Estimated
// (DECISION) from the model's own spectral variation: eps and f at lambda_c and lambda_c +- FWHM,
// the parabola through the three evaluated at the band's quadrature nodes over the file, and
//   emission + reflected sky: dL = int R tau (eps(lambda) - eps_c) (L_B(lambda, T) - L_down),
//   solar:                    dL = int R tau E_sun cos(theta_i) (f(lambda) - f_c),
//   dT = |dL| / (eps_c int R tau dL_B/dT),   the worst of T_lo and T_hi of the object range,
// eps at theta_s (one HDR per wavelength), f at the specular geometry theta_i = theta_s (the
// largest lobe value; E_sun the file's column, else the blackbody sun's shape). Requires
// reference.weighted_emission().
struct InBandVariation {
  double emissivity_K = 0, brdf_K = 0;  // worst over the bands
  std::size_t emissivity_band = 0, brdf_band = 0;
};
InBandVariation in_band_variation(const Reference& reference, std::size_t material,
                                  double theta_s_rad);

// The at-sensor band radiance at the file's full resolution:
//   L_b = int R [tau (E_sun cos(theta_i) f + (1 - rho_H) L_B(T) + rho_H L_down) + L_path],
// with the material's f and rho_H at the band centre (the band model's decision,
// reference.h) and every atmospheric spectrum and Planck's curve inside the band.
class AtmosphereTruth {
 public:
  // Throws phys::InputError when the file does not cover a band. The solar term is the file's
  // solar_irradiance; else the scene's [[atmosphere.sun]] table at the zenith it was read at
  // (through this file's tau); else the scene's blackbody sun as above.
  AtmosphereTruth(std::shared_ptr<const io::AtmosphereSpectrum> spectrum, const Scene& scene);
  const io::AtmosphereSpectrum& spectrum() const { return *spectrum_; }
  // cos_f = cos(theta_i) f (1/sr; 0 with the sun below the facet's horizon).
  double radiance(std::size_t b, double cos_f, double rho_H, double T_K) const;

 private:
  std::shared_ptr<const io::AtmosphereSpectrum> spectrum_;
  std::vector<io::BandQuadrature> q_;
  std::vector<double> path_, tau_down_, tau_sun_;
};

}  // namespace brdf::bake
