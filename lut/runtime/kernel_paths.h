#pragma once
// Internal to the kernel (kernel.cpp and its instruction-set versions): the per-band work of one
// pixel (the inversion, the solar term, the emissivity) as functions of plain arrays, in three
// versions: portable loops that the compiler vectorizes for any target (SSE2, NEON on the
// board), AVX2 + FMA intrinsics (x86-64-v3) and AVX-512 intrinsics (x86-64-v4) where the CPU
// has them. The inversion is written once (inversion.h), as templates over a lane type that
// each version instantiates with its traits: there the x86 brightness lookups are hardware
// gathers of node pairs (the Lambertian lookup gathers only the lanes that leave the emission
// lookup's segment and stay inside the table) and each lane's flags one word until the end of
// the pixel, which the compiler does not find by itself. All compute the same formulas in the
// same order (the x86 ones contract a * b + c into one FMA where the portable one multiplies
// and adds), so they differ by rounding only; tests/lut/test_kernel.cpp compares them.
// Standard library only (the x86 files add the compiler's <immintrin.h>).
#include <cmath>
#include <cstddef>
#include <cstdint>

#include "lut/runtime/interpolation.h"

namespace brdf::rt::detail {

// Bands per block: the per-band arrays are padded to a multiple of it with benign values.
inline constexpr std::uint32_t kBlock = 8;

// The band constants of one block of 8 bands as the x86-64-v3 inversion reads them: one
// 32-byte row per quantity, so that a block is a few adjacent cache lines behind one pointer.
// Brightness tables: first_pos = bits of the band's first node (first << shift), last_pos =
// last << shift (the last node's position), last = count - 1, offset of the band's nodes.
struct alignas(32) BandBlock {
  float path[kBlock], inv_tau[kBlock], tau[kBlock], down[kBlock], sun[kBlock], sat[kBlock];
  std::uint32_t first_pos[kBlock], last_pos[kBlock], last[kBlock], offset[kBlock];
};

// Everything the inversion reads for one pixel. Per-band arrays hold the padded band count.
struct InversionArgs {
  const float *path, *inv_tau, *tau, *down, *sun, *sat;  // atmosphere, saturation
  const float *ls, *eps;  // this pixel: L_S and eps_b (32-byte aligned)
  // Brightness tables: per band the segment of the first node, the last node's index
  // (count - 1), the offset of the band's nodes; the nodes in kelvin (float32: the UQ16.16
  // values times 2^-16, rounded once, see kernel.cpp), followed by one padding node (the
  // portable lookup reads the node after the one it interpolates from).
  const std::uint32_t *bt_first, *bt_last, *bt_offset;
  const float* bt_nodes_K;
  // x86-64-v3 only: the band constants by block. Both x86 paths: per node j of a band the pair
  // (T_j, T_j+1) (at the band's last node: (T_last, T_last)).
  const BandBlock* blocks;
  const float* bt_pairs_K;
  std::uint32_t bt_shift;
  float bt_frac_scale;
  float lamb_scale;       // cos(theta_i) / pi (0 with the sun below the horizon)
  float glint_threshold;  // glint fraction above which kFlagGlint is set
};

struct InversionOutputs {
  float *emission, *temperature_K, *glint, *lambertian_delta_K;
};

// A material's solar table (log2 domain, spectral x angular factorization; correction_table.h)
// as the kernel expands it: L_S,b = 2^(offset_b + sum_k c_k V_k(b)) - floor, where c_k is the
// tricubic interpolation of the basis at (theta_i, p, q).
struct SolarArgs {
  const std::int32_t* basis;                // nodes x rank_padded (zero columns beyond rank)
  std::uint32_t rank, rank_padded, n1, n2;  // n1, n2: nodes of the p and q axes
  std::uint32_t padded_bands;
  const double* basis_scale;  // per padded column: 2^-n of the basis raw values
  const double* weight;       // rank x padded bands: V_k(b)
  const double* offset;       // padded bands
  double floor;               // W m^-2 sr^-1 um^-1
  bool needs_exp2_clamp;      // |y| may exceed 1000 (never for a baked table)
  // The floor test (solar_below_floor): coefficients of the table's floor pattern, per k
  // max_b |V_k(b)|, and max_b (offset_b + sum_k floor_c_k V_k(b)) - log2(floor).
  const double* floor_c;
  const double* weight_max;
  double floor_slack;
};

// True when the pixel's coefficients c_k (k < rank) prove that every band's L_S = 2^y_b - floor
// is at most the floor, so that the per-band sum and 2^y can be skipped and L_S set to 0. The
// floor is 1 % of the smallest radiance tolerance of the scene (docs/lut-format.md section 3):
// an L_S below it cannot matter, and setting it to 0 moves the result by at most that 1 %.
// Far from a narrow lobe every node the pixel interpolates holds log2(floor) in every band (the
// floor pattern, coefficients floor_c), so c is close to floor_c and the bound
//   y_b - log2(floor) <= floor_slack + sum_k |c_k - floor_c_k| max_b |V_k(b)| <= 1
// (2^y_b <= 2 floor) holds: polished aluminium's pixels off its lobe, most of them on a scene.
// The bound holds for any floor_c (floor_slack is computed from it); 1e-9 covers the rounding
// of y_b in double. One test per pixel, rank multiply-adds.
inline bool solar_below_floor(const SolarArgs& a, const double* c) {
  double bound = a.floor_slack;
  for (std::uint32_t k = 0; k < a.rank; ++k)
    bound += std::abs(c[k] - a.floor_c[k]) * a.weight_max[k];
  return bound <= 1.0 - 1e-9;  // false for NaN
}
// L_S for all padded bands into ls, from the three axis stencils.
void solar_table_portable(const SolarArgs& a, const Stencil& s0, const Stencil& s1,
                          const Stencil& s2, float* ls);
// A 4-point Lagrange stencil over a table of rows (nodes x padded bands), as both versions of
// the emissivity read it: the four rows and their float32 weights. An axis of 2 or 3 nodes
// leaves slots unused: they repeat the first row (always readable), and axis_stencil already
// gives them weight 0.
struct Lagrange4Rows {
  const float* row[4];
  float w[4];
};
inline Lagrange4Rows lagrange4_rows(const float* rows, std::uint32_t padded_bands,
                                    const Stencil& s) {
  Lagrange4Rows r{};
  for (std::uint32_t d = 0; d < 4; ++d) {
    r.row[d] = rows + std::size_t{d < s.count ? s.first + d : s.first} * padded_bands;
    r.w[d] = static_cast<float>(s.w[d]);
  }
  return r;
}

// eps_b = sum_d w_d row_d(b) (float32: eps to 6e-8 relative, which moves T by < 2e-5 K) for
// all padded bands into eps.
void emissivity_table_portable(const Lagrange4Rows& s, std::uint32_t padded_bands, float* eps);

// Bands 0 .. bands-1 of one pixel: radiances in, outputs written for those bands only (the
// outputs may not overlap the inputs). Returns the pixel's flags (PixelFlag bits).
std::uint32_t invert_bands_portable(const InversionArgs& a, const float* radiance,
                                    std::uint32_t bands, const InversionOutputs& out);
#if defined(__x86_64__) && defined(__GNUC__)
#define BRDF_KERNEL_HAS_X86_V3 1
std::uint32_t invert_bands_x86_v3(const InversionArgs& a, const float* radiance,
                                  std::uint32_t bands, const InversionOutputs& out);
void solar_table_x86_v3(const SolarArgs& a, const Stencil& s0, const Stencil& s1, const Stencil& s2,
                        float* ls);
// The tricubic coefficients c_k (k < rank_padded) of solar_table_x86_v3, which the x86-64-v4
// version shares (its per-band part is the one that gains from 8 doubles a vector).
void solar_coefficients_x86_v3(const SolarArgs& a, const Stencil& s0, const Stencil& s1,
                               const Stencil& s2, double* c);
void emissivity_table_x86_v3(const Lagrange4Rows& s, std::uint32_t padded_bands, float* eps);
// True when this CPU runs AVX2 + FMA (and the OS saves the YMM state).
bool cpu_runs_x86_v3();
// x86-64-v4 (kernel_x86_v4.cpp): the inversion 16 bands a vector and the solar exponent 8
// doubles a vector, bit-identical to the v3 functions; the coefficients and the emissivity are
// the v3 ones.
std::uint32_t invert_bands_x86_v4(const InversionArgs& a, const float* radiance,
                                  std::uint32_t bands, const InversionOutputs& out);
void solar_table_x86_v4(const SolarArgs& a, const Stencil& s0, const Stencil& s1, const Stencil& s2,
                        float* ls);
// True when this CPU runs AVX-512 F, BW, DQ and VL besides AVX2 + FMA (and the OS saves the
// ZMM state).
bool cpu_runs_x86_v4();
#endif

}  // namespace brdf::rt::detail
