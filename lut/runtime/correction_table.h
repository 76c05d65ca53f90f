#pragma once
// The contents of a correction file (one scene's tables) and their load/save with full
// validation. Standard library only (linked by the firmware). docs/lut-format.md describes
// every section; this header is the normative layout.
//
// Physics the tables encode (eqs 2-3 of the seed with transmission and path radiance), per
// band b of the sensor and material m at the pixel:
//   L_p = tau_b (L_S + L_e + L_d) + L_path,b
//   L_S = E_sun,b cos(theta_i) f_b(w_i, w_s)       solar reflection
//   L_e = (1 - rho_H,b(theta_s)) L_B,b(T_o)         self-emission (Kirchhoff)
//   L_d = rho_H,b(theta_s) L_down,b                  reflected downwelling
// where L_B,b is the band-integrated Planck radiance (Gaussian response of the band's FWHM).
//
// Geometry coordinates (local surface frame, z = normal; phi_i = 0 so forward specular is at
// phi_s = 180 deg): theta_i and theta_s are the polar angles of w_i (to the sun) and w_s (to the
// sensor); (v_x, v_y) = (sin theta_s cos(phi_s - phi_i), |sin theta_s sin(phi_s - phi_i)|) is the
// view direction projected on the surface plane, in the frame where the sun's azimuth is 0. The
// solar table uses the slopes of the half vector h = w_i + w_s in that frame,
//   (p, q) = (h_x, |h_y|) / h_z = tan(theta_h) (cos phi_h, |sin phi_h|),
// "half-vector space centred on the specular direction": the specular direction is p = q = 0
// for every theta_i, so a lobe stays in place while the sun moves, a Beckmann-like lobe
// exp(-tan^2 theta_h / m^2) is exactly a paraboloid in the log domain, and q >= 0 by the
// symmetry of isotropic materials. The domain (theta_i in [lo, hi], theta_s <= theta_s_hi, any
// relative azimuth) covers p in [tan((theta_i_lo - theta_s_hi) / 2), tan((theta_i_hi +
// theta_s_hi) / 2)] and q in [0, sin(theta_s_hi) / (cos(theta_i_hi) + cos(theta_s_hi))].
#include <cstdint>
#include <string>
#include <vector>

#include "lut/format/lut_file.h"
#include "lut/runtime/interpolation.h"
#include "lut/runtime/scaled_columns.h"

namespace brdf::rt {

inline constexpr std::uint32_t kMaxBands = 1024;
inline constexpr std::uint32_t kMaxMaterials = 255;
inline constexpr std::uint32_t kMaxRank = 16;

// Columns of the per-band atmosphere/sensor table (rows = bands).
enum AtmosphereColumn : std::uint32_t {
  kColTransmission = 0,     // tau_b (1)
  kColPathRadiance = 1,     // L_path,b (W m^-2 sr^-1 um^-1)
  kColDownwelling = 2,      // L_down,b: hemispherical-mean downwelling radiance
  kColSolarIrradiance = 3,  // E_sun,b = Omega_sun L_B,b(T_sun) (W m^-2 um^-1), normal incidence
  kColSaturation = 4,       // L_sat,b: at-sensor radiance at or above which a sample is saturated
  kAtmosphereColumns = 5,
};

// How a material's solar term is represented.
enum class SolarKind : std::uint32_t {
  kNone = 0,        // dropped: its effect stays below the budget over the domain (L_S = 0)
  kLambertian = 1,  // angle-independent BRDF: L_S,b = c_b cos(theta_i), c_b = E_sun,b f_b
  kTable = 2,       // log2-domain low-rank table over (theta_i, v_x, v_y), see below
};

// How a material's hemispherical-directional reflectance rho_H(theta_s) is represented:
// always through eps = 1 - rho_H (the emissivity), which is what the inversion divides by.
enum class EmissivityKind : std::uint32_t {
  kConstant = 0,  // eps_b independent of theta_s (one row)
  kTable = 1,     // eps_b(theta_s) on axis_theta_s, 4-point Lagrange
};

struct MaterialTable {
  std::string name;
  SolarKind solar = SolarKind::kNone;
  // kLambertian: 1 x bands, c_b in W m^-2 sr^-1 um^-1 (per unit cos theta_i).
  ScaledColumns lambertian;
  // kTable: y_b(theta_i, p, q) = log2(L_S,b + floor_radiance)
  //        = offset_b + sum_k c_k(theta_i, p, q) weights(k, b),
  // c_k = tricubic interpolation of basis(node, k) over the three axes, node index
  // (i * n_p + j) * n_q + k. L_S,b = 2^y_b - floor_radiance (>= 0 after the clamp at 0).
  Axis axis_theta_i, axis_p, axis_q;
  ScaledColumns basis;        // nodes x rank
  ScaledColumns weights;      // rank x bands
  ScaledColumns offset;       // 1 x bands (log2 units)
  double floor_radiance = 0;  // W m^-2 sr^-1 um^-1, > 0 for kTable
  // Emissivity.
  EmissivityKind emissivity = EmissivityKind::kConstant;
  Axis axis_theta_s;  // kTable only
  ScaledColumns eps;  // (1 or n_theta_s) x bands, values in (0, 1]
  // The coherent part (format 2.0; MBK family, coherent_glint.h), absent (coherent.rows == 0)
  // for every other material and in every 1.x table: per band the coefficient
  // C_b(theta_i) = exp(-g_s(theta_i)) F_b(theta_i), band-averaged over the band's response, at
  // the nodes of axis_coherent (theta_i, rad), 4-point Lagrange between them.
  Axis axis_coherent;
  ScaledColumns coherent;  // n_coherent x bands, values in [0, 1]
  bool has_coherent() const { return coherent.rows > 0; }
};

// What the coherent-glint test needs besides the materials' coefficients (format 2.0; present
// when some material has a coherent part): the scene's sensor and sun.
struct CoherentGlint {
  double ifov_rad = 0;           // a pixel's full IFOV; its cone's half-angle is ifov / 2
  double sun_radius_rad = 0;     // the sun's apparent radius (kSunAngularRadiusRad)
  double normal_margin_rad = 0;  // the facet normal's uncertainty: the image's radius grows
                                 // by twice it (a tilt delta turns the mirror by 2 delta)
  ScaledColumns sun_at_sensor;   // 1 x bands: tau_b L_sun,b (W m^-2 sr^-1 um^-1)
  double image_radius_rad() const { return sun_radius_rad + 2.0 * normal_margin_rad; }
};

// Per-band radiance -> brightness temperature: band b has count_b nodes at the float32 radiances
// whose bit patterns are (first_b + j) << segment_shift, j = 0..count_b-1 (geometric spacing:
// 2^(23 - segment_shift) segments per octave, uniform within an octave), with the band's
// brightness temperature at each node in UQ16.16 kelvin; linear interpolation in radiance
// within a segment.
struct BrightnessTable {
  std::uint32_t segment_shift = 17;
  std::vector<std::uint32_t> first, count, offset;  // per band; offset into values
  std::vector<std::uint32_t> values;                // UQ16.16 kelvin
  double t_lo_K = 0, t_hi_K = 0;                    // temperature range covered (info)
};

struct CorrectionTable {
  // Bands (metadata, double).
  std::vector<double> center_um, fwhm_um;
  // Geometry domain (radians): theta_i in [lo, hi], theta_s in [lo, hi]. Outside: flagged.
  double theta_i_lo = 0, theta_i_hi = 0, theta_s_lo = 0, theta_s_hi = 0;
  // A pixel is glint-masked when tau L_S / L_p exceeds this in any band.
  double glint_threshold = 0.1;
  ScaledColumns atmosphere;  // bands x kAtmosphereColumns
  BrightnessTable bt;
  // Optional (format 2.0, section EBT.*; absent: `values` empty): the emission's inverse, T from
  // E_b = B~_b(T) / tau_b with B~_b(T) = int R_b tau(lambda) L_B(lambda, T) d lambda the
  // atmosphere-weighted band Planck of a spectral atmosphere file (docs/atmosphere.md), in the
  // layout of `bt`. Then L_p = tau_b (L_S + eps E_b(T) + rho_H L_down) + L_path holds exactly for
  // any line structure (tau_b L_S and tau_b L_down are the exact band integrals), and the
  // kernel's emission inversion and Lambertian delta read this table instead of `bt`; `bt`
  // (the plain band Planck L_B,b) stays for at-sensor brightness temperatures.
  BrightnessTable emission_bt;
  std::vector<MaterialTable> materials;
  CoherentGlint coherent;  // used only when some material has_coherent()

  bool has_emission_bt() const { return !emission_bt.values.empty(); }

  std::uint32_t bands() const { return static_cast<std::uint32_t>(center_um.size()); }
};

// Sections of a correction file, in order (text sections of provenance are added by the
// caller through `extra_text`: tag -> text).
lut::FileWriter table_writer(const CorrectionTable& t);

// Loads and validates a correction table: every structural invariant (sizes, axes, ranges,
// monotone brightness tables, 0 < eps <= 1, finite values) is checked; any failure is a
// lut::FormatError naming the file and the section. Nothing is used before all checks pass.
// A 1.x file is read as "one path, no coherent part" (sections of 2.0 in it are not read).
CorrectionTable load_table(const lut::LutFile& file);
CorrectionTable load_table_file(const std::string& path);

// The same checks on an in-memory table (the baker runs them before writing).
void validate_table(const CorrectionTable& t, const std::string& source);

// Node radiance of the brightness table for band b, node j.
float bt_node_radiance(const BrightnessTable& bt, std::uint32_t band, std::uint32_t j);

// The nodes a band needs to cover radiances [lo, hi] (0 < lo < hi, finite): the segment that
// contains lo through the node at or above hi. Sets *first and *count.
void bt_node_range(float lo, float hi, std::uint32_t segment_shift, std::uint32_t* first,
                   std::uint32_t* count);

// The (p, q) box a solar table must cover for a geometry domain (formulas above).
struct SlopeBox {
  double p_lo, p_hi, q_hi;
};
SlopeBox slope_box(double theta_i_lo, double theta_i_hi, double theta_s_hi);

}  // namespace brdf::rt
