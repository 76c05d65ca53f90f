// The per-band inversion and the per-band solar sum with AVX-512 (x86-64-v4: AVX-512 F, BW,
// DQ, VL), for CPUs that have them: 16 bands a vector for the inversion, 8 doubles a vector for
// the solar exponent, and mask registers for the validity tests and the partial last block.
// It computes the x86-64-v3 version's operations (kernel_x86_v3.cpp) in the same order on wider
// vectors (same FMAs, same gathers of node pairs, the same IEEE division), so its outputs are
// bit-identical to that version's; tests/lut/test_kernel.cpp checks that, and the agreement of
// both with the portable loops. The solar coefficients (a sum over 64 table rows of at most 16
// doubles) and the emissivity are the x86-64-v3 functions: they gain nothing from wider vectors.
// As in the v3 file, only the functions below carry the target attribute; the kernel calls them
// only when cpu_runs_x86_v4() says so.
#include "lut/runtime/kernel_paths.h"

#if defined(BRDF_KERNEL_HAS_X86_V3)

// GCC 12 reports every AVX-512 intrinsic as reading an uninitialized value (its headers start
// vectors as `__Y = __Y`, GCC bug 105593, fixed in GCC 13): not our code's, silenced here only.
#if !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#pragma GCC diagnostic ignored "-Wuninitialized"
#endif
#include <immintrin.h>

#include <cstdint>

#include "lut/runtime/fast_math.h"
#include "lut/runtime/kernel.h"

namespace brdf::rt::detail {

bool cpu_runs_x86_v4() {
  __builtin_cpu_init();
  return cpu_runs_x86_v3() && __builtin_cpu_supports("avx512f") &&
         __builtin_cpu_supports("avx512bw") && __builtin_cpu_supports("avx512dq") &&
         __builtin_cpu_supports("avx512vl");
}

namespace {

#define BRDF_V4 \
  __attribute__((target("avx512f,avx512bw,avx512dq,avx512vl,avx2,fma"), always_inline)) inline
#define BRDF_V4_FN __attribute__((target("avx512f,avx512bw,avx512dq,avx512vl,avx2,fma")))

// Per-pixel values of the inversion, in registers.
struct PixelConstants16 {
  const long long* pairs;
  __m128i shift;
  __m512i rem_mask;
  __m512 frac_scale, lamb_scale, glint_threshold;
};

// The band constants of 16 bands from the padded per-band arrays; lanes outside `live` are 0.
struct Bands16 {
  __m512 path, inv_tau, tau, down, sun, sat;
  __m512i first_pos, last_pos, last, offset;
};

BRDF_V4 Bands16 load_bands16(const InversionArgs& a, std::uint32_t b0, __mmask16 live) {
  const __m128i shift = _mm_cvtsi32_si128(static_cast<int>(a.bt_shift));
  const __m512i last = _mm512_maskz_loadu_epi32(live, a.bt_last + b0);
  return {_mm512_maskz_loadu_ps(live, a.path + b0),
          _mm512_maskz_loadu_ps(live, a.inv_tau + b0),
          _mm512_maskz_loadu_ps(live, a.tau + b0),
          _mm512_maskz_loadu_ps(live, a.down + b0),
          _mm512_maskz_loadu_ps(live, a.sun + b0),
          _mm512_maskz_loadu_ps(live, a.sat + b0),
          _mm512_sll_epi32(_mm512_maskz_loadu_epi32(live, a.bt_first + b0), shift),
          _mm512_sll_epi32(last, shift),
          last,
          _mm512_maskz_loadu_epi32(live, a.bt_offset + b0)};
}

// The v3 version's brightness lookup (bt_position8, gather_pairs8, regather_pairs8,
// bt_interpolate8) on 16 lanes: pos <= last_pos (unsigned) is the whole guard, the pair of node
// j0 = min(j, last) is gathered for every lane (lanes 0-7 and 8-15, one gather of 8 pairs each;
// one two-source permutation puts every T0, and every T1, in lane order), and the Lambertian
// lookup gathers only the lanes inside its table whose segment differs from the emission
// lookup's, skipping a half with none.
struct BtPosition16 {
  __mmask16 inside;
  __m512i idx;  // index of the segment's node pair
  __m512 frac;
};

BRDF_V4 BtPosition16 bt_position16(const Bands16& c, const PixelConstants16& k, __m512 radiance) {
  const __m512i pos = _mm512_sub_epi32(_mm512_castps_si512(radiance), c.first_pos);
  const __mmask16 in = _mm512_cmple_epu32_mask(pos, c.last_pos);
  const __m512i j = _mm512_srl_epi32(pos, k.shift);
  const __m512i j0 = _mm512_min_epu32(j, c.last);
  const __m512 frac =
      _mm512_mul_ps(_mm512_cvtepi32_ps(_mm512_and_si512(pos, k.rem_mask)), k.frac_scale);
  return {in, _mm512_add_epi32(c.offset, j0), frac};
}

// The pairs of lanes 0-7 (lo) and 8-15 (hi).
struct BtPairs16 {
  __m512i lo, hi;
};

BRDF_V4 BtPairs16 gather_pairs16(const PixelConstants16& k, const BtPosition16& p) {
  return {_mm512_i32gather_epi64(_mm512_castsi512_si256(p.idx), k.pairs, 8),
          _mm512_i32gather_epi64(_mm512_extracti64x4_epi64(p.idx, 1), k.pairs, 8)};
}

BRDF_V4 BtPairs16 regather_pairs16(const PixelConstants16& k, const BtPosition16& p,
                                   const BtPosition16& known, BtPairs16 known_pairs) {
  const __mmask16 need = _mm512_mask_cmpneq_epi32_mask(p.inside, p.idx, known.idx);
  const auto need_lo = static_cast<__mmask8>(need), need_hi = static_cast<__mmask8>(need >> 8);
  if (need_lo)
    known_pairs.lo = _mm512_mask_i32gather_epi64(known_pairs.lo, need_lo,
                                                 _mm512_castsi512_si256(p.idx), k.pairs, 8);
  if (need_hi)
    known_pairs.hi = _mm512_mask_i32gather_epi64(known_pairs.hi, need_hi,
                                                 _mm512_extracti64x4_epi64(p.idx, 1), k.pairs, 8);
  return known_pairs;
}

BRDF_V4 __m512 bt_interpolate16(const BtPairs16& g, const BtPosition16& p) {
  const __m512i even = _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
  const __m512i odd = _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
  const __m512 lo = _mm512_castsi512_ps(g.lo), hi = _mm512_castsi512_ps(g.hi);
  const __m512 t0 = _mm512_permutex2var_ps(lo, even, hi);
  const __m512 t1 = _mm512_permutex2var_ps(lo, odd, hi);
  const __m512 t = _mm512_fmadd_ps(p.frac, _mm512_sub_ps(t1, t0), t0);
  return _mm512_mask_blend_ps(p.inside, _mm512_set1_ps(__builtin_nanf("")), t);
}

// The flag bit in the lanes of `m`, OR-ed into the lanes' words.
BRDF_V4 __m512i or_bit(__m512i flags, __mmask16 m, std::uint32_t flag) {
  return _mm512_mask_or_epi32(flags, m, flags, _mm512_set1_epi32(static_cast<int>(flag)));
}

// invert_block8 (kernel_x86_v3.cpp) on 16 lanes: the same operations in the same order, the
// selections as mask blends. `live`: the lanes that are bands of the pixel.
BRDF_V4 void invert_block16(const Bands16& c, const PixelConstants16& k, const float* ls_b,
                            const float* eps_b, __m512 l, __mmask16 live, __m512i* flags,
                            __m512* e_out, __m512* t_out, __m512* g_out, __m512* d_out) {
  const __m512 nan = _mm512_set1_ps(__builtin_nanf(""));
  const __m512 zero = _mm512_setzero_ps();
  const __m512 one = _mm512_set1_ps(1.0f);
  const __m512 e = _mm512_maskz_loadu_ps(live, eps_b);
  const __m512 ls = _mm512_maskz_loadu_ps(live, ls_b);
  const __m512 inv_e = _mm512_div_ps(one, e);
  const __m512 rho = _mm512_sub_ps(one, e);
  const __m512 lq = _mm512_mul_ps(_mm512_sub_ps(l, c.path), c.inv_tau);
  // eq 3 inverted: L_e = L_p' - L_S - rho_H L_down
  const __m512 le = _mm512_fnmadd_ps(rho, c.down, _mm512_sub_ps(lq, ls));
  const __m512 lb = _mm512_mul_ps(le, inv_e);
  // Lambertian treatment with the same rho_H: L_S,lamb = E_sun cos(theta_i) rho_H / pi.
  const __m512 sun_l = _mm512_mul_ps(_mm512_mul_ps(c.sun, k.lamb_scale), rho);
  const __m512 lbl = _mm512_fmadd_ps(_mm512_sub_ps(ls, sun_l), inv_e, lb);
  // Glint fraction, 0 for a zero radiance (the quotient is selected away there).
  const __m512 quotient = _mm512_div_ps(_mm512_mul_ps(c.tau, ls), l);
  const __m512 g_frac = _mm512_maskz_mov_ps(_mm512_cmp_ps_mask(l, zero, _CMP_GT_OQ), quotient);
  // Ordered comparisons: false for NaN.
  const __mmask16 finite = _mm512_cmp_ps_mask(l, zero, _CMP_GE_OQ) &
                           _mm512_cmp_ps_mask(l, _mm512_set1_ps(__builtin_inff()), _CMP_LT_OQ);
  const __mmask16 saturated = finite & _mm512_cmp_ps_mask(l, c.sat, _CMP_GE_OQ);
  const __mmask16 valid = static_cast<__mmask16>(finite & ~saturated);
  const __mmask16 physical =
      _mm512_cmp_ps_mask(le, zero, _CMP_GT_OQ) & _mm512_cmp_ps_mask(e, zero, _CMP_GT_OQ);
  const BtPosition16 pt = bt_position16(c, k, lb), pl = bt_position16(c, k, lbl);
  const BtPairs16 gt = gather_pairs16(k, pt);
  const __m512 t_raw = bt_interpolate16(gt, pt);
  const __m512 tl = bt_interpolate16(regather_pairs16(k, pl, pt, gt), pl);
  const __mmask16 t_inside = pt.inside, l_inside = pl.inside;
  const __m512 t = _mm512_mask_blend_ps(physical, nan, t_raw);
  const __mmask16 glint = _mm512_cmp_ps_mask(g_frac, k.glint_threshold, _CMP_GT_OQ);
  const __mmask16 live_valid = live & valid;
  __m512i f = *flags;
  f = or_bit(f, live & saturated, kFlagSaturated);
  f = or_bit(f, static_cast<__mmask16>(live & ~finite), kFlagInvalidInput);
  f = or_bit(f, live_valid & glint, kFlagGlint);
  f = or_bit(f, static_cast<__mmask16>(live_valid & ~physical), kFlagNonPhysical);
  f = or_bit(f, static_cast<__mmask16>(live_valid & physical & ~t_inside), kFlagTemperatureRange);
  f = or_bit(f, static_cast<__mmask16>(live_valid & ~l_inside), kFlagLambertianRange);
  *flags = f;
  *e_out = _mm512_mask_blend_ps(valid, nan, le);
  *t_out = _mm512_mask_blend_ps(valid, nan, t);
  *g_out = _mm512_mask_blend_ps(valid, nan, g_frac);
  *d_out = _mm512_mask_blend_ps(valid, nan, _mm512_sub_ps(tl, t));
}

// exp2_minus_floor4 (kernel_x86_v3.cpp) on 8 lanes: exp2_clamped's steps and constants
// (fast_math.h) in the same order, so that the two paths give the same bits.
BRDF_V4 __m512d exp2_minus_floor8(__m512d y, __m512d floor) {
  const __m512d shifter = _mm512_set1_pd(kExp2Shifter);
  const __m512d t = _mm512_add_pd(y, shifter);
  const __m512d n = _mm512_sub_pd(t, shifter);
  const __m512d x = _mm512_mul_pd(_mm512_sub_pd(y, n), _mm512_set1_pd(kLn2));
  __m512d p = _mm512_set1_pd(kExp2Taylor[0]);
#pragma GCC unroll 8
  for (int i = 1; i < 8; ++i) p = _mm512_fmadd_pd(p, x, _mm512_set1_pd(kExp2Taylor[i]));
  const __m512i bits = _mm512_add_epi64(_mm512_castpd_si512(t), _mm512_set1_epi64(1023));
  return _mm512_fmsub_pd(p, _mm512_castsi512_pd(_mm512_slli_epi64(bits, 52)), floor);
}

}  // namespace

BRDF_V4_FN void solar_table_x86_v4(const SolarArgs& x, const Stencil& s0, const Stencil& s1,
                                   const Stencil& s2, float* ls) {
  alignas(64) double c[kMaxRank];  // rank_padded <= kMaxRank
  solar_coefficients_x86_v3(x, s0, s1, s2, c);
  if (solar_below_floor(x, c)) {  // kernel_paths.h: every band's L_S is below the floor
    for (std::uint32_t b0 = 0; b0 < x.padded_bands; b0 += kBlock)
      _mm256_storeu_ps(ls + b0, _mm256_setzero_ps());
    return;
  }
  // Per band (8 a vector: the padded band count is a multiple of 8): y_b = offset_b +
  // sum_k c_k V_k(b) in double, then L_S = 2^y - floor clamped at 0, as in the v3 version.
  const std::uint32_t np = x.padded_bands, rank = x.rank;
  const __m512d floor = _mm512_set1_pd(x.floor);
  const __m512d lo = _mm512_set1_pd(-1000.0), hi = _mm512_set1_pd(1000.0);
  for (std::uint32_t b0 = 0; b0 < np; b0 += kBlock) {
    __m512d y = _mm512_loadu_pd(x.offset + b0);
    for (std::uint32_t k = 0; k < rank; ++k)
      y = _mm512_fmadd_pd(_mm512_set1_pd(c[k]),
                          _mm512_loadu_pd(x.weight + std::size_t{k} * np + b0), y);
    if (x.needs_exp2_clamp) y = _mm512_min_pd(hi, _mm512_max_pd(lo, y));
    const __m256 f = _mm512_cvtpd_ps(exp2_minus_floor8(y, floor));
    _mm256_storeu_ps(ls + b0, _mm256_max_ps(f, _mm256_setzero_ps()));
  }
}

BRDF_V4_FN std::uint32_t invert_bands_x86_v4(const InversionArgs& a, const float* radiance,
                                             std::uint32_t bands, const InversionOutputs& out) {
  const PixelConstants16 k{reinterpret_cast<const long long*>(a.bt_pairs_K),
                           _mm_cvtsi32_si128(static_cast<int>(a.bt_shift)),
                           _mm512_set1_epi32(static_cast<int>((1u << a.bt_shift) - 1u)),
                           _mm512_set1_ps(a.bt_frac_scale),
                           _mm512_set1_ps(a.lamb_scale),
                           _mm512_set1_ps(a.glint_threshold)};
  __m512i flags = _mm512_setzero_si512();
  __m512 e, t, g, d;
  std::uint32_t b0 = 0;
  for (; b0 + 16 <= bands; b0 += 16) {
    const __mmask16 all = 0xFFFF;
    invert_block16(load_bands16(a, b0, all), k, a.ls + b0, a.eps + b0,
                   _mm512_loadu_ps(radiance + b0), all, &flags, &e, &t, &g, &d);
    _mm512_storeu_ps(out.emission + b0, e);
    _mm512_storeu_ps(out.temperature_K + b0, t);
    _mm512_storeu_ps(out.glint + b0, g);
    _mm512_storeu_ps(out.lambertian_delta_K + b0, d);
  }
  if (b0 < bands) {
    // The last partial block: everything read and written under the mask of the live lanes
    // (nothing beyond the spans); the other lanes compute on zeros and add no flag.
    const auto live = static_cast<__mmask16>((1u << (bands - b0)) - 1u);
    invert_block16(load_bands16(a, b0, live), k, a.ls + b0, a.eps + b0,
                   _mm512_maskz_loadu_ps(live, radiance + b0), live, &flags, &e, &t, &g, &d);
    _mm512_mask_storeu_ps(out.emission + b0, live, e);
    _mm512_mask_storeu_ps(out.temperature_K + b0, live, t);
    _mm512_mask_storeu_ps(out.glint + b0, live, g);
    _mm512_mask_storeu_ps(out.lambertian_delta_K + b0, live, d);
  }
  return static_cast<std::uint32_t>(_mm512_reduce_or_epi32(flags));
}

}  // namespace brdf::rt::detail

#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#endif  // BRDF_KERNEL_HAS_X86_V3
