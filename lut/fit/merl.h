#pragma once
// MERL isotropic BRDF files (Matusik et al. 2003; the seed's chapters III and V fit them).
//
// Format (little-endian): three int32 dimensions (90, 90, 180), then 90*90*180*3 float64
// values: the red, green and blue channels as consecutive blocks. Within a channel the index is
//   phi_d_index + 180 * (theta_d_index + 90 * theta_h_index)
// in Rusinkiewicz half/difference coordinates:
//   theta_h_index = floor(sqrt(theta_h / (pi/2)) * 90)   (sqrt mapping: fine near specular)
//   theta_d_index = floor(theta_d / (pi/2) * 90)
//   phi_d_index   = floor(phi_d / pi * 180), phi_d folded into [0, pi) (isotropy +
//                   reciprocity: phi_d and phi_d + pi are the same sample)
// each clamped to its range. Stored values times the channel scale (red 1/1500, green
// 1.15/1500, blue 1.66/1500) are the BRDF in 1/sr; negative stored values mean "not measured".
//
// Grids other than 90 x 90 x 180 (downsampled copies, small test files) use the same mappings
// with their own dimensions (theta_h_index = floor(sqrt(theta_h / (pi/2)) * dims[0]), ...).
//
// Directions: MERL's own convention matches this project's: w_i towards the light, w_s towards
// the observer, phi_i = 0, in-plane specular at phi_s = 180 deg. theta_d/phi_d are the angles of
// w_i in the frame where the half vector is the pole (MERL's rotation by -phi_h about the normal,
// then by -theta_h about the binormal).
#include <array>
#include <string>
#include <vector>

#include "lut/fit/measurements.h"
#include "lut/physics/vec3.h"

namespace brdf::fit {

inline constexpr int kMerlThetaH = 90, kMerlThetaD = 90, kMerlPhiD = 180;
inline constexpr size_t kMerlChannelSize = size_t{kMerlThetaH} * kMerlThetaD * kMerlPhiD;
// Per-channel factors from stored value to 1/sr (MERL's BRDFRead.cpp).
inline constexpr std::array<double, 3> kMerlScale = {1.0 / 1500.0, 1.15 / 1500.0, 1.66 / 1500.0};

struct MerlBrdf {
  std::array<int, 3> dims = {kMerlThetaH, kMerlThetaD, kMerlPhiD};  // theta_h, theta_d, phi_d
  std::vector<double> stored;  // 3 * channel_size() values, as in the file (unscaled)
  size_t channel_size() const { return size_t(dims[0]) * size_t(dims[1]) * size_t(dims[2]); }
};

struct MerlIndex {
  int theta_h = 0, theta_d = 0, phi_d = 0;
};

// Throws InputError naming the file: unreadable, non-positive or absurd dimensions,
// truncated or longer than the dimensions say.
MerlBrdf read_merl_binary(const std::string& path);
void write_merl_binary(const MerlBrdf& brdf, const std::string& path);

// Channel from its name ("red", "green", "blue"); InputError otherwise.
int merl_channel(const std::string& name);

// Bin of a direction pair (unit vectors, z >= 0) on a grid of `dims`.
MerlIndex merl_index(phys::Vec3 wi, phys::Vec3 ws,
                     const std::array<int, 3>& dims = {kMerlThetaH, kMerlThetaD, kMerlPhiD});
// Directions (w_i, w_s) at the centre of a bin: theta_h = ((i + 0.5) / 90)^2 pi/2,
// theta_d = (j + 0.5) / 90 * pi/2, phi_d = (k + 0.5) / 180 * pi, phi_h = 0 (so w_i is generally
// not at phi = 0: isotropic data only depend on the relative azimuth). w_s may point below the
// horizon for large theta_h + theta_d (such bins hold "not measured" in real files).
std::array<phys::Vec3, 2> merl_bin_directions(const MerlIndex& bin,
                                              const std::array<int, 3>& dims = {
                                                  kMerlThetaH, kMerlThetaD, kMerlPhiD});
// phi_d + dims[2] * (theta_d + dims[1] * theta_h): the offset within a channel.
size_t merl_offset(const MerlIndex& bin,
                   const std::array<int, 3>& dims = {kMerlThetaH, kMerlThetaD, kMerlPhiD});

// BRDF (1/sr) of one channel at a direction pair, nearest bin (no interpolation, as MERL's
// reference lookup). NaN when the bin is "not measured".
double merl_lookup(const MerlBrdf& brdf, int channel, phys::Vec3 wi, phys::Vec3 ws);

// In-plane samples of one channel, for fitting: every theta_i of the list, theta_s from 0 to
// theta_s_max_deg in steps of theta_s_step_deg on both sides (forward phi_s = 180, backscatter
// phi_s = 0), each valued by merl_lookup and tagged with `wavelength_um` (the channel's nominal
// wavelength; the seed uses 610/540/460 nm for red/green/blue, 650 nm for Fig 41's red).
// Samples whose bin is not measured are skipped; sigma is not given (NaN).
std::vector<Measurement> merl_in_plane_samples(const MerlBrdf& brdf, int channel,
                                               double wavelength_um,
                                               const std::vector<double>& theta_i_deg,
                                               double theta_s_step_deg = 1.0,
                                               double theta_s_max_deg = 89.0);

}  // namespace brdf::fit
