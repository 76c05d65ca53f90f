#pragma once
// A synthetic flight line for the demo and the tests: what a recording of a real flight looks
// like on disk (an ENVI BIL float32 radiance cube with wavelength and fwhm, a navigation file
// in the firmware's record format, a material map), rendered with the double-precision
// reference chain so that the truth is known.
//
// Flight: straight and level at `height_m` above the ellipsoid, heading `yaw_deg`, `speed_m_s`,
// one line every `line_period_s` from `t0_utc_s`; attitude wanders smoothly (roll and pitch
// sinusoids of `attitude_amplitude_deg`) plus white attitude noise (`attitude_noise_deg`,
// 1 sigma). Navigation is written at each line's time in the firmware's record format (its
// fixed precision), and the geometry is computed from the values as read back, through the
// firmware's sensor model and ephemeris (host/flight_inputs.h NavGeometry), flat terrain.
// Ground: a matte paint background; rough-metal roofs (rectangles); polished-metal panels in
// strips across the whole swath at several along-track positions, so that the one
// across-track position where the sun's specular reflection reaches the sensor glints.
// Surface temperature: a smooth field, `T_mean_K` +- `T_amplitude_K`, metals a few kelvin warmer.
// Radiance: eqs 2-3 forward (bake::Reference::forward) per pixel and band with the model's BRDF
// and rho_H (Chebyshev interpolant of exact HDR integrals, host/validate.h), plus Gaussian noise
// of NEdT `nedt_K` (sigma_b = nedt dL_b/dT at T_mean), fixed seed.
#include <cstdint>
#include <string>
#include <vector>

#include "firmware/geometry/sensor_model.h"
#include "lut/bake/reference.h"

namespace brdf::host {

class ReferenceRho;  // host/validate.h

struct SyntheticFlightConfig {
  std::size_t lines = 240, samples = 128;
  double t0_utc_s = 1718999400.0;  // 2024-06-21T19:50:00Z, near local noon at -117 deg
  double line_period_s = 0.01;
  double lat_deg = 35.0, lon_deg = -117.0, height_m = 1500.0;
  double yaw_deg = 90.0, speed_m_s = 60.0;
  double attitude_amplitude_deg = 0.6, attitude_noise_deg = 0.02;
  double fov_deg = 40.0;
  double T_mean_K = 300.0, T_amplitude_K = 6.0;
  double nedt_K = 0.05;
  std::uint64_t seed = 20240621;
  // Material indices in the scene: polished metal, rough metal, paint.
  std::uint32_t polished = 0, rough = 1, paint = 2;
};

struct SyntheticFlight {
  std::string cube, nav, materials, truth;  // paths (.bil / .csv)
  double sun_zenith_deg = 0, sun_azimuth_deg = 0;
  std::size_t glint_sample = 0;  // across-track position of the specular point
  double view_zenith_max_deg = 0;
  double seconds = 0;
};

// The sun and the largest view zenith of a flight (for the scene's [sun] and [view] ranges).
struct FlightGeometrySummary {
  double sun_zenith_deg = 0, sun_azimuth_deg = 0, view_zenith_max_deg = 0;
  std::size_t glint_sample = 0;
};
FlightGeometrySummary summarize_flight(const SyntheticFlightConfig& c);

// Writes the flight into `dir` (created) as PREFIX_radiance.bil/.hdr, PREFIX_nav.csv,
// PREFIX_materials.bil/.hdr and PREFIX_truth_temperature.bil/.hdr. The reference's scene gives
// the bands and materials; theta_s_lo/hi bound the rho_H interpolant (the table's range); `rho`,
// when given, is that interpolant already built (validate.h) and is used instead of a new one.
SyntheticFlight write_synthetic_flight(const std::string& dir, const std::string& prefix,
                                       const SyntheticFlightConfig& c, const bake::Reference& ref,
                                       double theta_s_lo_rad, double theta_s_hi_rad,
                                       unsigned threads, const ReferenceRho* rho = nullptr);

}  // namespace brdf::host
