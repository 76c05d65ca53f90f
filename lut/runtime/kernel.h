#pragma once
// The per-pixel correction kernel: one pixel's geometry is looked up once, then every band is
// inverted with a few multiply-adds and two table lookups (no transcendental function per
// sample). Standard library only; the firmware and the host replay link this same code.
//
// Inputs per pixel:
//   * radiance_W_m2_sr_um[b]: calibrated at-sensor band radiance L_p (float32, one value per
//     band, contiguous: band-interleaved-by-pixel);
//   * PixelGeometry: local sun and view directions (prepare_geometry), computed once per pixel;
//   * material index into the table's materials;
//   (the last two, with the caller's preset flags and the terrain shadow, in PixelInputs).
// Outputs per pixel and band (float32, contiguous per pixel), inverting eqs 2-3:
//   emission[b]      surface-leaving emission L_e = L_p' - L_S - rho_H L_down, with
//                    L_p' = (L_p - L_path) / tau (W m^-2 sr^-1 um^-1);
//   temperature_K[b] the band's brightness temperature of L_e / (1 - rho_H), i.e. the surface
//                    temperature T_o recovered in that band (NaN when not defined, see flags);
//   glint[b]         tau L_S / L_p, the fraction of the signal that is reflected sun;
//   lambertian_delta_K[b]  T_o from the same inversion with a Lambertian BRDF of equal rho_H
//                    (f = rho_H / pi) minus T_o from the BRDF (NaN when either is undefined).
// Returned: the pixel's flags (PixelFlag bits, OR over its bands, and the caller's presets).
#include <cmath>
#include <cstdint>
#include <span>

#include "lut/runtime/correction_table.h"
#include "lut/runtime/kernel_paths.h"

namespace brdf::rt {

enum PixelFlag : std::uint32_t {
  kFlagOutsideDomain = 1u << 0,     // geometry outside the baked domain: evaluated at the domain
                                    // edge (clamped), NOT validated against the budget
  kFlagSaturated = 1u << 1,         // some band's L_p >= L_sat: that band's outputs are NaN
  kFlagInvalidInput = 1u << 2,      // NaN/inf or negative L_p, or unknown material: NaN outputs
  kFlagNonPhysical = 1u << 3,       // recovered L_e <= 0 in some band: no temperature (NaN)
  kFlagTemperatureRange = 1u << 4,  // recovered T_o outside the brightness table: NaN
  kFlagLambertianRange = 1u << 5,   // Lambertian-treatment T outside the table: delta NaN
  kFlagSunBelowHorizon = 1u << 6,   // sun below the local horizon: L_S = 0 (information)
  kFlagViewBelowHorizon = 1u << 7,  // sensor below the local horizon (facet not visible): NaN
  kFlagGlint = 1u << 8,             // glint fraction above the table's threshold in some band
  // Bits 9-16 belong to the board and the per-line correction (docs/per-pixel-inputs.md).
  kFlagNoMaterial = 1u << 17,     // material kNoMaterial (`none`): NaN outputs, no lookup
  kFlagTerrainShadow = 1u << 18,  // PixelInputs::sun_blocked: the terrain hides the sun, L_S = 0
  kFlagCoherentGlint = 1u << 19,  // the pixel's cone overlaps the sun's mirror image
};

// The material index that means "no material here" (a site's `none`): the pixel is not
// corrected (NaN outputs, kFlagNoMaterial), no table is read.
inline constexpr std::uint32_t kNoMaterial = 0xFFFFFFFFu;

// Per-pixel geometry in the table's coordinates (see correction_table.h).
struct PixelGeometry {
  double cos_theta_i = 1, sin_theta_i = 0, theta_i_rad = 0;
  double cos_theta_s = 1, theta_s_rad = 0;
  double vx = 0, vy = 0;  // view direction projected on the surface, sun azimuth = 0
  // Solar-table coordinates: the slopes of the half vector h = w_i + w_s in the frame where the
  // sun's azimuth is 0, (p, q) = (h_x, |h_y|) / h_z, i.e. tan(theta_h) (cos phi_h, |sin phi_h|).
  // The specular direction is (0, 0) for every theta_i.
  double p() const { return (vx + sin_theta_i) / (cos_theta_i + cos_theta_s); }
  double q() const { return vy / (cos_theta_i + cos_theta_s); }
  bool sun_below_horizon = false, view_below_horizon = false;
};

// From unit vectors in the local surface frame (z = normal): w_i towards the sun, w_s towards
// the sensor. Guard: when w_i is the normal (sin theta_i = 0) the sun azimuth is undefined and
// phi_i = 0 is taken (an isotropic BRDF does not depend on the choice).
PixelGeometry prepare_geometry(const double wi[3], const double ws[3]);
// From interface angles in degrees (phi_s - phi_i relative azimuth; 180 = forward).
PixelGeometry geometry_from_angles_deg(double theta_i_deg, double theta_s_deg, double dphi_deg);

struct PixelOutputs {
  std::span<float> emission, temperature_K, glint, lambertian_delta_K;
};

// Everything the kernel reads about one pixel besides its radiances (docs/per-pixel-inputs.md),
// filled once per pixel by whoever knows the pixel (the board's line stage, the host replay).
struct PixelInputs {
  PixelGeometry geometry;          // facet frame (site) or the swath's one facet
  std::uint32_t material = 0;      // table index; kNoMaterial = no correction (NaN, flag)
  std::uint32_t preset_flags = 0;  // bits the caller already knows (off site, nav
                                   // extrapolated ...), OR-ed into the result unchanged
  float path_cos_zenith = 1.0f;    // cos of the ground-to-sensor ray's zenith at the ground
                                   // point; unused until a table has path-zenith nodes
  float ground_height_m = 0.0f;    // unused until a table has height nodes
  bool sun_blocked = false;        // terrain shadow: L_S = 0 (no solar lookup),
                                   // kFlagTerrainShadow
};

// Which version of the per-band work (the inversion, the solar term, the emissivity) a Corrector
// runs. kPortable: plain loops the compiler vectorizes for the target (SSE2 on any x86-64, NEON
// on the aarch64 board). kX86V3: AVX2 + FMA intrinsics with hardware gathers for the
// brightness lookups (x86-64 CPUs since 2013-2015). kX86V4: the same operations on AVX-512
// vectors (16 bands, 8 doubles) with mask registers (x86-64 CPUs with AVX-512 F/BW/DQ/VL),
// bit-identical to kX86V3.
// The portable and the x86 paths compute the same float32 formulas in the same order and differ
// by rounding only (the x86 ones contract a * b + c into one FMA); tests/lut/test_kernel.cpp
// compares them.
enum class KernelPath : std::uint32_t { kPortable = 0, kX86V3 = 1, kX86V4 = 2 };
// The fastest path this build and this CPU run: kX86V4 on an x86-64 CPU with AVX-512, else
// kX86V3 with AVX2 and FMA, else kPortable.
KernelPath best_kernel_path();
// Whether this build and this CPU run `p`.
bool kernel_path_available(KernelPath p);
const char* kernel_path_name(KernelPath p);  // "portable", "x86-64-v3", "x86-64-v4"

class Corrector {
 public:
  // The table must outlive the corrector (the firmware swaps both together between lines).
  // `path`: the version to run; a path the CPU cannot run is refused (std::invalid_argument).
  explicit Corrector(const CorrectionTable& table, KernelPath path = best_kernel_path());

  KernelPath path() const { return path_kind_; }
  std::uint32_t bands() const { return bands_; }
  const CorrectionTable& table() const { return table_; }

  // One pixel. Spans must hold bands() values (a shorter span is a programmer error: the
  // pixel gets kFlagInvalidInput | in.preset_flags and no output is written).
  // in.material == kNoMaterial: NaN outputs, kFlagNoMaterial, nothing looked up. An index beyond
  // the table's materials: NaN outputs, kFlagInvalidInput. in.sun_blocked: the solar term is 0
  // in every band (its lookup skipped) and kFlagTerrainShadow is set; the rest of the inversion
  // is unchanged. in.preset_flags are OR-ed into the result in every case.
  std::uint32_t correct_pixel(std::span<const float> radiance_W_m2_sr_um, const PixelInputs& in,
                              const PixelOutputs& out) const;
  // The same with only a geometry and a material (no presets, the sun not blocked): the same
  // result bit for bit as PixelInputs{g, material}.
  std::uint32_t correct_pixel(std::span<const float> radiance_W_m2_sr_um, const PixelGeometry& g,
                              std::uint32_t material, const PixelOutputs& out) const {
    PixelInputs in;
    in.geometry = g;
    in.material = material;
    return correct_pixel(radiance_W_m2_sr_um, in, out);
  }

  // Solar reflection term L_S,b of the table at one geometry (for diagnostics and tests).
  void solar_radiance(const PixelGeometry& g, std::uint32_t material, std::span<float> out) const;
  // eps_b = 1 - rho_H,b at theta_s.
  void emissivity(const PixelGeometry& g, std::uint32_t material, std::span<float> out) const;
  // Band brightness temperature of L from the plain band Planck table (table.bt, never the
  // atmosphere-weighted emission table); NaN and `*flag` set when out of range.
  float brightness_temperature(std::uint32_t band, float radiance, bool* outside = nullptr) const;

 private:
  // Per-band loops run over blocks of kBlock bands (the per-band arrays below are padded to a
  // multiple of it with benign values), so that they have a constant trip count and vectorize
  // without an epilogue; scratch arrays live on the stack (no allocation per pixel).
  static constexpr std::uint32_t kBlock = 8;
  // Per-material tables expanded once from the fixed point (raw * 2^-n as double is exact, so
  // the expanded tables give the same values as decoding on the fly).
  struct Expanded {
    // kTable: the basis with each node's row padded from `rank` to `rank_padded` (a multiple
    // of 4, zero columns) so the coefficient interpolation runs over whole vectors.
    std::uint32_t rank = 0, rank_padded = 0;
    std::vector<std::int32_t> basis;  // nodes x rank_padded
    std::vector<double> basis_scale;  // per padded rank k: 2^-n_k of the basis columns (0 pad)
    std::vector<double> weight;       // rank x padded bands: V_k(b) (log2 units)
    std::vector<double> offset;       // padded bands (log2 units)
    AxisFrame theta_i, p, q;          // the solar table's axes
    std::vector<float> lambertian;    // padded bands: c_b
    std::vector<float> eps;           // kTable: n_theta_s x padded bands, eps_b at the nodes
    std::vector<float> eps_constant;  // kConstant: padded bands, eps_b as the kernel uses it
    AxisFrame theta_s;                // the emissivity table's axis
    bool needs_exp2_clamp = false;    // |y_b| could exceed 1000 (never for a baked table)
    // The floor test (kernel_paths.h: solar_below_floor; set_floor_pattern): floor_c and
    // max_b |V_k(b)| per k < rank, the slack of the floor pattern (log2 units; +inf: the test
    // never passes).
    std::vector<double> floor_c, weight_max;
    double floor_slack = HUGE_VAL;
    // The coherent part (coherent_glint.h), empty for a material without one: C_b at the
    // nodes of `coherent_theta_i` (n x padded bands).
    std::vector<float> coherent;
    AxisFrame coherent_theta_i;
  };
  // The coherent-glint test of one pixel of a material with a coherent part: 0 when its cone
  // misses the sun's mirror image, else kFlagCoherentGlint, and the radiances copied to
  // `radiance_out` with every band whose predicted at-sensor signal reaches saturation set to
  // +FLT_MAX (so that each kernel path treats it as saturated).
  std::uint32_t coherent_glint(const PixelGeometry& g, const Expanded& x, const float* radiance,
                               float* radiance_out) const;
  static void set_floor_pattern(double floor_radiance, std::uint32_t bands, std::uint32_t padded,
                                Expanded* x);
  void solar_block(const PixelGeometry& g, std::uint32_t material, float* ls) const;
  void emissivity_block(const PixelGeometry& g, std::uint32_t material, float* eps) const;

  const CorrectionTable& table_;
  std::uint32_t bands_, padded_;
  // Per-band constants expanded once from the fixed-point table (padded).
  std::vector<float> inv_tau_, tau_, path_, down_, sun_, sat_;
  // Coherent glint: per padded band tau_b L_sun,b and the signal at which it saturates the band
  // (L_sat,b - L_path,b); the pixel cone's and the sun image's radii (rad).
  std::vector<float> sun_at_sensor_, coherent_saturation_;
  double pixel_radius_rad_ = 0, image_radius_rad_ = 0;
  std::vector<Expanded> mat_;
  // A brightness table expanded for lookups, per padded band (padding lanes repeat band 0):
  // segment of the first node, index of the last node (count - 1), offset of the band's nodes;
  // the nodes (UQ16.16) as float32 kelvin with the last node repeated once at the end.
  struct BrightnessNodes {
    std::vector<std::uint32_t> first, last, offset;
    std::vector<float> nodes_K;
    std::uint32_t shift = 0;
    float frac_scale = 0;
  };
  static BrightnessNodes expand_brightness(const BrightnessTable& bt, std::uint32_t bands,
                                           std::uint32_t padded);
  // The emission inversion's table (the atmosphere-weighted one when the file has it,
  // correction_table.h), and the plain band Planck table for brightness_temperature, expanded
  // only when it differs from bt_ (else empty: plain_bt() is bt_).
  BrightnessNodes bt_, plain_;
  const BrightnessNodes& plain_bt() const { return plain_.nodes_K.empty() ? bt_ : plain_; }
  // x86 paths: per band node j the pair (T_j, T_j+1) (at the last node (T_last, T_last));
  // x86-64-v3: the band constants by block (kernel_paths.h).
  std::vector<float> bt_pairs_K_;
  std::vector<detail::BandBlock> blocks_;
  KernelPath path_kind_;
};

}  // namespace brdf::rt
