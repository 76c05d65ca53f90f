#pragma once
// Synthetic measurements: a CASI-like in-plane scan of any model with the instrument's
// uncertainty (seed section 4.3) and noise, for testing fits against known parameters.
//
// Scan (seed sections 4.2, 5.1): for each wavelength and incident angle theta_i (phi_i = 0),
// in-plane scatter angles on both sides of the normal (signed theta_s: forward side
// phi_s = 180 deg positive, backscatter side phi_s = 0 negative) from -theta_s_max to
// +theta_s_max: a coarse grid of coarse_step_deg plus the offsets near_specular_offsets_deg
// on both sides of the specular direction theta_s = theta_i, where CASI scans finely (its
// smallest step is 0.011 deg). Points where the receiver arm blocks the incident beam, within
// occultation_half_width_deg of the backscatter direction -theta_i, are skipped (Figures 38-39).
//
// Uncertainty: the relative 1-sigma error of eq 136 (Stover 7.30, after Cady) with the seed's
// CASI values (m = 2, R = 50 +- 0.5 cm, dy = 30 um, NL = 0.02, dr/r = 0.03 within 0.38 deg of
// specular and 0.02 beyond, dtheta_s = 0.5 deg), the aperture-distance term (2 dR/R)^2 for the
// solid angle pi r^2 / R^2, and the factor sqrt(2) for summing the s and p measurements
// (eq 135); the offset from specular is clamped to the smallest step 0.011 deg where eq 136
// diverges. This reproduces Table 4.1 to within 0.001 (see the tests). The temporal
// uncertainty near the noise floor (~1e-4 1/sr) adds in quadrature:
//   sigma = sqrt((u_rel * f)^2 + floor^2).
// Noise: f_meas = f (1 + u_rel z1) + floor z2 (z independent standard normal), reported no
// lower than the floor (a detector reports its noise-equivalent level, not negative BRDF).
// Random numbers: std::mt19937_64 (its output sequence is fixed by the C++ standard) turned into
// uniforms and Box-Muller normals here, so a seed gives the same file on every platform.
#include <cstdint>
#include <random>
#include <vector>

#include "lut/fit/measurements.h"
#include "lut/physics/model.h"

namespace brdf::fit {

struct CasiUncertaintyModel {
  double log_slope = 2.0;                 // m: slope of the BRDF on a log plot
  double distance_m = 0.50;               // R
  double distance_error_m = 0.005;        // dR
  double aperture_offset_m = 30e-6;       // dy
  double nonlinearity = 0.02;             // NL
  double aperture_rel_error_near = 0.03;  // dr/r within near_specular_deg (300 um aperture)
  double aperture_rel_error_far = 0.02;   // dr/r beyond (larger apertures)
  double near_specular_deg = 0.38;
  double theta_s_error_deg = 0.5;  // dtheta_s
  double min_offset_deg = 0.011;   // smallest measured offset from specular
  bool s_plus_p = true;            // sqrt(2) for f = f_s + f_p (eq 135)
};

// eq 136 (+ (2 dR/R)^2, x sqrt 2): relative 1-sigma uncertainty of a CASI BRDF value at
// in-plane signed scatter angle theta_s (forward side positive) for incidence theta_i.
double casi_relative_uncertainty(double theta_i_deg, double signed_theta_s_deg,
                                 const CasiUncertaintyModel& u = {});

struct ScanPlan {
  std::vector<double> wavelengths_um = {3.39, 8.0, 10.6};
  std::vector<double> theta_i_deg = {20, 30, 40, 50};
  double theta_s_max_deg = 65.0;  // the seed's largest measured theta_s
  double coarse_step_deg = 1.0;
  std::vector<double> near_specular_offsets_deg = {0.0, 0.011, 0.022, 0.05, 0.1, 0.2, 0.35,
                                                   0.5, 0.75,  1.0,   1.5,  2.0, 3.0, 4.0};
  double occultation_half_width_deg = 3.0;
  bool noise = true;
  double noise_floor_per_sr = 1e-4;
  std::uint64_t seed = 1;
  CasiUncertaintyModel uncertainty;
};

// The scan's geometries (brdf and sigma left 0/NaN), in the order synthesize_scan emits them:
// by wavelength, theta_i, then signed theta_s ascending.
std::vector<Measurement> scan_geometry(const ScanPlan& plan);

// Evaluates the model on the scan and adds noise per the plan. sigma_per_sr is always filled
// (also without noise, so fits can weight). InputError from the model propagates.
std::vector<Measurement> synthesize_scan(const phys::BrdfModel& model, const ScanPlan& plan);

// A reproducible random stream (std::mt19937_64 bits; platform-independent transforms).
class RandomStream {
 public:
  explicit RandomStream(std::uint64_t seed) : engine_(seed) {}
  double uniform();  // [0, 1), 53 random bits
  double normal();   // standard normal (Box-Muller, one value per pair of uniforms)

 private:
  std::mt19937_64 engine_;
};

}  // namespace brdf::fit
