// The per-band inversion and the per-band solar sum with AVX-512 (x86-64-v4: AVX-512 F, BW,
// DQ, VL), for CPUs that have them: 16 bands a vector for the inversion (the formula of
// inversion.h on X86V4Lanes), 8 doubles a vector for the solar exponent, and mask registers for
// the validity tests and the partial last block. It computes the x86-64-v3 version's operations (kernel_x86_v3.cpp) in the same order on wider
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
#define BRDF_LANE_TARGET __attribute__((target("avx512f,avx512bw,avx512dq,avx512vl,avx2,fma")))
#include "lut/runtime/inversion.h"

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

#define BRDF_V4_OP \
  __attribute__((target("avx512f,avx512bw,avx512dq,avx512vl,avx2,fma"), always_inline)) static

// The lanes of the inversion (inversion.h) on AVX-512: X86V3Lanes's operations (kernel_x86_v3.cpp:
// the same FMAs, the same IEEE division, the same gathers of node pairs) on 16 bands an
// __m512, with the masks in mask registers, so that the results are X86V3Lanes's bits. The
// band constants are loaded from the padded per-band arrays, everything of a partial block
// under the mask of its live lanes (the other lanes read 0). Brightness lookup: the pairs of
// lanes 0-7 (lo) and 8-15 (hi), one gather of 8 pairs each, one two-source permutation puts
// every T0, and every T1, in lane order; the Lambertian lookup gathers only the lanes inside its
// table whose pair differs from the emission lookup's, skipping a half with none.
struct X86V4Lanes {
  static constexpr std::uint32_t kLanes = 16;
  using F = __m512;
  using M = __mmask16;
  using I = __m512i;
  struct Bands {
    __m512 path, inv_tau, tau, down, sun, sat;
    __m512i first_pos, last_pos, last, offset;
  };
  struct Pixel {
    const long long* pairs;
    __m128i shift;
    __m512i rem_mask;
    __m512 frac_scale, lamb_scale, glint_threshold;
  };
  struct Pairs {
    __m512i lo, hi;  // the pairs of lanes 0-7 and 8-15
  };

  BRDF_V4_OP Pixel pixel(const InversionArgs& a) {
    return {reinterpret_cast<const long long*>(a.bt_pairs_K),
            _mm_cvtsi32_si128(static_cast<int>(a.bt_shift)),
            _mm512_set1_epi32(static_cast<int>((1u << a.bt_shift) - 1u)),
            _mm512_set1_ps(a.bt_frac_scale),
            _mm512_set1_ps(a.lamb_scale),
            _mm512_set1_ps(a.glint_threshold)};
  }
  BRDF_V4_OP Bands load_bands(const InversionArgs& a, std::uint32_t b0, M live) {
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
  BRDF_V4_OP F load_padded(const float* p, M live) { return _mm512_maskz_loadu_ps(live, p); }
  BRDF_V4_OP F loadu(const float* p) { return _mm512_loadu_ps(p); }
  BRDF_V4_OP F maskload(const float* p, M live) { return _mm512_maskz_loadu_ps(live, p); }
  BRDF_V4_OP void storeu(float* p, F x) { _mm512_storeu_ps(p, x); }
  BRDF_V4_OP void maskstore(float* p, M live, F x) { _mm512_mask_storeu_ps(p, live, x); }
  BRDF_V4_OP M all_lanes() { return 0xFFFF; }
  BRDF_V4_OP M first_lanes(std::uint32_t n) { return static_cast<__mmask16>((1u << n) - 1u); }
  BRDF_V4_OP I zero_i() { return _mm512_setzero_si512(); }
  BRDF_V4_OP std::uint32_t reduce_or(I flags) {
    return static_cast<std::uint32_t>(_mm512_reduce_or_epi32(flags));
  }

  BRDF_V4_OP F set1(float x) { return _mm512_set1_ps(x); }
  BRDF_V4_OP F sub(F a, F b) { return _mm512_sub_ps(a, b); }
  BRDF_V4_OP F mul(F a, F b) { return _mm512_mul_ps(a, b); }
  BRDF_V4_OP F div(F a, F b) { return _mm512_div_ps(a, b); }
  BRDF_V4_OP F fmadd(F a, F b, F c) { return _mm512_fmadd_ps(a, b, c); }
  BRDF_V4_OP F fnmadd(F a, F b, F c) { return _mm512_fnmadd_ps(a, b, c); }
  BRDF_V4_OP M gt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GT_OQ); }
  BRDF_V4_OP M ge(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_GE_OQ); }
  BRDF_V4_OP M lt(F a, F b) { return _mm512_cmp_ps_mask(a, b, _CMP_LT_OQ); }
  BRDF_V4_OP M and_(M a, M b) { return static_cast<__mmask16>(a & b); }
  BRDF_V4_OP M andnot(M a, M b) { return static_cast<__mmask16>(~a & b); }
  BRDF_V4_OP F select(M m, F a, F b) { return _mm512_mask_blend_ps(m, b, a); }
  BRDF_V4_OP F zero_unless(M m, F a) { return _mm512_maskz_mov_ps(m, a); }
  BRDF_V4_OP I bits(F x) { return _mm512_castps_si512(x); }
  BRDF_V4_OP I sub_i(I a, I b) { return _mm512_sub_epi32(a, b); }
  BRDF_V4_OP I add_i(I a, I b) { return _mm512_add_epi32(a, b); }
  BRDF_V4_OP I and_i(I a, I b) { return _mm512_and_si512(a, b); }
  BRDF_V4_OP I min_u(I a, I b) { return _mm512_min_epu32(a, b); }
  BRDF_V4_OP M le_u(I a, I b) { return _mm512_cmple_epu32_mask(a, b); }
  BRDF_V4_OP I srl(I a, __m128i shift) { return _mm512_srl_epi32(a, shift); }
  BRDF_V4_OP F to_float(I a) { return _mm512_cvtepi32_ps(a); }
  BRDF_V4_OP I pair_order(I idx) { return idx; }
  BRDF_V4_OP Pairs gather_pairs(const Pixel& k, const BtPosition<X86V4Lanes>& p) {
    return {_mm512_i32gather_epi64(_mm512_castsi512_si256(p.order), k.pairs, 8),
            _mm512_i32gather_epi64(_mm512_extracti64x4_epi64(p.order, 1), k.pairs, 8)};
  }
  BRDF_V4_OP Pairs regather_pairs(const Pixel& k, const BtPosition<X86V4Lanes>& p,
                                  const BtPosition<X86V4Lanes>& known, Pairs known_pairs) {
    const __mmask16 need = _mm512_mask_cmpneq_epi32_mask(p.inside, p.order, known.order);
    const auto need_lo = static_cast<__mmask8>(need), need_hi = static_cast<__mmask8>(need >> 8);
    if (need_lo)
      known_pairs.lo = _mm512_mask_i32gather_epi64(known_pairs.lo, need_lo,
                                                   _mm512_castsi512_si256(p.order), k.pairs, 8);
    if (need_hi)
      known_pairs.hi = _mm512_mask_i32gather_epi64(
          known_pairs.hi, need_hi, _mm512_extracti64x4_epi64(p.order, 1), k.pairs, 8);
    return known_pairs;
  }
  BRDF_V4_OP void pair_nodes(const Pairs& g, F* t0, F* t1) {
    const __m512i even =
        _mm512_setr_epi32(0, 2, 4, 6, 8, 10, 12, 14, 16, 18, 20, 22, 24, 26, 28, 30);
    const __m512i odd =
        _mm512_setr_epi32(1, 3, 5, 7, 9, 11, 13, 15, 17, 19, 21, 23, 25, 27, 29, 31);
    const __m512 lo = _mm512_castsi512_ps(g.lo), hi = _mm512_castsi512_ps(g.hi);
    *t0 = _mm512_permutex2var_ps(lo, even, hi);
    *t1 = _mm512_permutex2var_ps(lo, odd, hi);
  }
  BRDF_V4_OP I flag_bits(M m, std::uint32_t bit) {
    return _mm512_maskz_mov_epi32(m, _mm512_set1_epi32(static_cast<int>(bit)));
  }
  BRDF_V4_OP I or_i(I a, I b) { return _mm512_or_si512(a, b); }
};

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
  return invert_bands_lanes<X86V4Lanes>(a, radiance, bands, out);
}

}  // namespace brdf::rt::detail

#if !defined(__clang__)
#pragma GCC diagnostic pop
#endif

#endif  // BRDF_KERNEL_HAS_X86_V3
