// The per-band work with AVX2 + FMA intrinsics (x86-64-v3), for CPUs that have them: the
// inversion (the formula of inversion.h on X86V3Lanes), the solar term and the emissivity; the
// portable loops in kernel.cpp are the reference it must agree with (kernel_paths.h). Only the
// functions below carry the target attribute (the translation unit is compiled for the
// baseline), so nothing else in the program can pick up an AVX2 instruction by accident; the
// kernel calls them only when cpu_runs_x86_v3() says so.
#include "lut/runtime/kernel_paths.h"

#if defined(BRDF_KERNEL_HAS_X86_V3)

#include <immintrin.h>

#include <cstdint>

#include "lut/runtime/fast_math.h"
#include "lut/runtime/kernel.h"
#define BRDF_LANE_TARGET __attribute__((target("avx2,fma")))
#include "lut/runtime/inversion.h"

namespace brdf::rt::detail {

bool cpu_runs_x86_v3() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

namespace {

#define BRDF_V3 __attribute__((target("avx2,fma"), always_inline)) inline
#define BRDF_V3_OP __attribute__((target("avx2,fma"), always_inline)) static

// The lane permutation to gather order: lanes {0, 1, 4, 5}, then {2, 3, 6, 7}.
BRDF_V3 __m256i to_gather_order(__m256i lanes) {
  return _mm256_permutevar8x32_epi32(lanes, _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7));
}

// The lanes of the inversion (inversion.h) on AVX2 + FMA: 8 bands an __m256, a mask as all-ones
// lanes of an __m256, a * b + c as one FMA. The band constants come by block (BandBlock: one
// aligned row per quantity); the per-pixel arrays are read whole (padded to kBlock), the
// radiances and the outputs of a partial block under the mask of its live lanes.
// Brightness lookup: both nodes of a segment in one 64-bit element (bt_pairs_K), two hardware
// gathers of 4 pairs (half a: lanes {0, 1, 4, 5}, half b: {2, 3, 6, 7}, the pair indices
// permuted to that order by pair_order), so that one in-lane shuffle puts every T0 (and every
// T1) in lane order. The Lambertian lookup (regather_pairs) gathers only the lanes inside its
// table whose pair differs from the emission lookup's, and skips a half with no such lane: it
// often lands in the emission lookup's segment, or outside the table (a metal's Lambertian
// solar term is far larger than its BRDF's off the specular direction).
struct X86V3Lanes {
  static constexpr std::uint32_t kLanes = 8;
  using F = __m256;
  using M = __m256;
  using I = __m256i;
  struct Bands {
    __m256 path, inv_tau, tau, down, sun, sat;
    __m256i first_pos, last_pos, last, offset;
  };
  struct Pixel {
    const long long* pairs;
    __m128i shift;
    __m256i rem_mask;
    __m256 frac_scale, lamb_scale, glint_threshold;
  };
  struct Pairs {
    __m256i a, b;  // gather halves: lanes {0, 1, 4, 5} and {2, 3, 6, 7}
  };

  BRDF_V3_OP Pixel pixel(const InversionArgs& a) {
    return {reinterpret_cast<const long long*>(a.bt_pairs_K),
            _mm_cvtsi32_si128(static_cast<int>(a.bt_shift)),
            _mm256_set1_epi32(static_cast<int>((1u << a.bt_shift) - 1u)),
            _mm256_set1_ps(a.bt_frac_scale),
            _mm256_set1_ps(a.lamb_scale),
            _mm256_set1_ps(a.glint_threshold)};
  }
  BRDF_V3_OP __m256i load_i(const std::uint32_t* p) {
    return _mm256_load_si256(reinterpret_cast<const __m256i*>(p));
  }
  BRDF_V3_OP Bands load_bands(const InversionArgs& a, std::uint32_t b0, M) {
    const BandBlock& c = a.blocks[b0 / kBlock];
    return {_mm256_load_ps(c.path), _mm256_load_ps(c.inv_tau), _mm256_load_ps(c.tau),
            _mm256_load_ps(c.down), _mm256_load_ps(c.sun),     _mm256_load_ps(c.sat),
            load_i(c.first_pos),    load_i(c.last_pos),        load_i(c.last),
            load_i(c.offset)};
  }
  BRDF_V3_OP F load_padded(const float* p, M) { return _mm256_load_ps(p); }
  BRDF_V3_OP F loadu(const float* p) { return _mm256_loadu_ps(p); }
  BRDF_V3_OP F maskload(const float* p, M live) {
    return _mm256_maskload_ps(p, _mm256_castps_si256(live));
  }
  BRDF_V3_OP void storeu(float* p, F x) { _mm256_storeu_ps(p, x); }
  BRDF_V3_OP void maskstore(float* p, M live, F x) {
    _mm256_maskstore_ps(p, _mm256_castps_si256(live), x);
  }
  BRDF_V3_OP M all_lanes() { return _mm256_castsi256_ps(_mm256_set1_epi32(-1)); }
  BRDF_V3_OP M first_lanes(std::uint32_t n) {
    return _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(static_cast<int>(n)),
                                                  _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7)));
  }
  BRDF_V3_OP I zero_i() { return _mm256_setzero_si256(); }
  // OR of the 8 lanes' words.
  BRDF_V3_OP std::uint32_t reduce_or(I flags) {
    __m128i f = _mm_or_si128(_mm256_castsi256_si128(flags), _mm256_extracti128_si256(flags, 1));
    f = _mm_or_si128(f, _mm_shuffle_epi32(f, _MM_SHUFFLE(1, 0, 3, 2)));
    f = _mm_or_si128(f, _mm_shuffle_epi32(f, _MM_SHUFFLE(2, 3, 0, 1)));
    return static_cast<std::uint32_t>(_mm_cvtsi128_si32(f));
  }

  BRDF_V3_OP F set1(float x) { return _mm256_set1_ps(x); }
  BRDF_V3_OP F sub(F a, F b) { return _mm256_sub_ps(a, b); }
  BRDF_V3_OP F mul(F a, F b) { return _mm256_mul_ps(a, b); }
  BRDF_V3_OP F div(F a, F b) { return _mm256_div_ps(a, b); }
  BRDF_V3_OP F fmadd(F a, F b, F c) { return _mm256_fmadd_ps(a, b, c); }
  BRDF_V3_OP F fnmadd(F a, F b, F c) { return _mm256_fnmadd_ps(a, b, c); }
  BRDF_V3_OP M gt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GT_OQ); }
  BRDF_V3_OP M ge(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_GE_OQ); }
  BRDF_V3_OP M lt(F a, F b) { return _mm256_cmp_ps(a, b, _CMP_LT_OQ); }
  BRDF_V3_OP M and_(M a, M b) { return _mm256_and_ps(a, b); }
  BRDF_V3_OP M andnot(M a, M b) { return _mm256_andnot_ps(a, b); }
  BRDF_V3_OP F select(M m, F a, F b) { return _mm256_blendv_ps(b, a, m); }
  BRDF_V3_OP F zero_unless(M m, F a) { return _mm256_and_ps(a, m); }
  BRDF_V3_OP I bits(F x) { return _mm256_castps_si256(x); }
  BRDF_V3_OP I sub_i(I a, I b) { return _mm256_sub_epi32(a, b); }
  BRDF_V3_OP I add_i(I a, I b) { return _mm256_add_epi32(a, b); }
  BRDF_V3_OP I and_i(I a, I b) { return _mm256_and_si256(a, b); }
  BRDF_V3_OP I min_u(I a, I b) { return _mm256_min_epu32(a, b); }
  BRDF_V3_OP M le_u(I a, I b) {
    return _mm256_castsi256_ps(_mm256_cmpeq_epi32(_mm256_min_epu32(a, b), a));
  }
  BRDF_V3_OP I srl(I a, __m128i shift) { return _mm256_srl_epi32(a, shift); }
  BRDF_V3_OP F to_float(I a) { return _mm256_cvtepi32_ps(a); }
  BRDF_V3_OP I pair_order(I idx) { return to_gather_order(idx); }
  BRDF_V3_OP Pairs gather_pairs(const Pixel& k, const BtPosition<X86V3Lanes>& p) {
    return {_mm256_i32gather_epi64(k.pairs, _mm256_castsi256_si128(p.order), 8),
            _mm256_i32gather_epi64(k.pairs, _mm256_extracti128_si256(p.order, 1), 8)};
  }
  BRDF_V3_OP Pairs regather_pairs(const Pixel& k, const BtPosition<X86V3Lanes>& p,
                                  const BtPosition<X86V3Lanes>& known, Pairs known_pairs) {
    // In gather order: the lanes inside, compared by pair index.
    const __m256i need = _mm256_andnot_si256(_mm256_cmpeq_epi32(p.order, known.order),
                                             to_gather_order(_mm256_castps_si256(p.inside)));
    const __m128i need_a = _mm256_castsi256_si128(need), need_b = _mm256_extracti128_si256(need, 1);
    if (!_mm_testz_si128(need_a, need_a))
      known_pairs.a =
          _mm256_mask_i32gather_epi64(known_pairs.a, k.pairs, _mm256_castsi256_si128(p.order),
                                      _mm256_cvtepi32_epi64(need_a), 8);
    if (!_mm_testz_si128(need_b, need_b))
      known_pairs.b =
          _mm256_mask_i32gather_epi64(known_pairs.b, k.pairs, _mm256_extracti128_si256(p.order, 1),
                                      _mm256_cvtepi32_epi64(need_b), 8);
    return known_pairs;
  }
  BRDF_V3_OP void pair_nodes(const Pairs& g, F* t0, F* t1) {
    const __m256 ga = _mm256_castsi256_ps(g.a), gb = _mm256_castsi256_ps(g.b);
    *t0 = _mm256_shuffle_ps(ga, gb, _MM_SHUFFLE(2, 0, 2, 0));
    *t1 = _mm256_shuffle_ps(ga, gb, _MM_SHUFFLE(3, 1, 3, 1));
  }
  BRDF_V3_OP I flag_bits(M m, std::uint32_t bit) {
    return _mm256_and_si256(_mm256_castps_si256(m), _mm256_set1_epi32(static_cast<int>(bit)));
  }
  BRDF_V3_OP I or_i(I a, I b) { return _mm256_or_si256(a, b); }
};

// 2^y - floor on 4 lanes: exp2_clamped (fast_math.h) step by step, the final product and the
// subtraction of the floor as one FMA.
BRDF_V3 __m256d exp2_minus_floor4(__m256d y, __m256d floor) {
  const __m256d shifter = _mm256_set1_pd(kExp2Shifter);
  const __m256d t = _mm256_add_pd(y, shifter);
  const __m256d n = _mm256_sub_pd(t, shifter);
  const __m256d x = _mm256_mul_pd(_mm256_sub_pd(y, n), _mm256_set1_pd(kLn2));
  __m256d p = _mm256_set1_pd(kExp2Taylor[0]);
#pragma GCC unroll 8
  for (int i = 1; i < 8; ++i) p = _mm256_fmadd_pd(p, x, _mm256_set1_pd(kExp2Taylor[i]));
  const __m256i bits = _mm256_add_epi64(_mm256_castpd_si256(t), _mm256_set1_epi64x(1023));
  return _mm256_fmsub_pd(p, _mm256_castsi256_pd(_mm256_slli_epi64(bits, 52)), floor);
}

// The basis at 4 int32 as doubles (exact).
BRDF_V3 __m256d load_int4_pd(const std::int32_t* p) {
  return _mm256_cvtepi32_pd(_mm_loadu_si128(reinterpret_cast<const __m128i*>(p)));
}

// The q-axis stencil as row offsets (in int32) and weights, broadcast once per pixel; unused
// slots: row 0, weight 0.
struct QRows {
  std::uint32_t d1, d2, d3;
  __m256d w0, w1, w2, w3;
};

// Node pair (theta_i node a, p node bb): its 4 q-rows summed with the q weights (two FMA
// chains), then times the pair's weight w_a w_b into acc (solar_table_portable's order).
template <std::uint32_t V>
BRDF_V3 void add_pair(const SolarArgs& x, const Stencil& s0, const Stencil& s1,
                      std::uint32_t q_first, const QRows& q, std::uint32_t a, std::uint32_t bb,
                      __m256d* acc) {
  constexpr std::uint32_t RP = 4 * V;
  const std::int32_t* rows =
      x.basis + ((std::size_t{s0.first + a} * x.n1 + (s1.first + bb)) * x.n2 + q_first) * RP;
  const __m256d wab = _mm256_set1_pd(s0.w[a] * s1.w[bb]);
#pragma GCC unroll 4
  for (std::uint32_t v = 0; v < V; ++v) {
    const __m256d t01 = _mm256_fmadd_pd(q.w1, load_int4_pd(rows + q.d1 + 4 * v),
                                        _mm256_mul_pd(q.w0, load_int4_pd(rows + 4 * v)));
    const __m256d t23 = _mm256_fmadd_pd(q.w3, load_int4_pd(rows + q.d3 + 4 * v),
                                        _mm256_mul_pd(q.w2, load_int4_pd(rows + q.d2 + 4 * v)));
    acc[v] = _mm256_fmadd_pd(wab, _mm256_add_pd(t01, t23), acc[v]);
  }
}

// c_k for k < 4 V: the tricubic sum of solar_table_portable, with the (theta_i, p) node pairs
// taken two at a time into two accumulators (independent chains), each pair's 4 q-rows summed
// as two FMA chains with the q weights, then weighted by the pair. Unused q slots read the first row with weight 0. The accumulators are
// named, never indexed by a run-time value: an indexed array would live in memory, and every
// pair would wait for the store of the one before it.
template <std::uint32_t V>
BRDF_V3 void solar_coefficients(const SolarArgs& x, const Stencil& s0, const Stencil& s1,
                                const Stencil& s2, __m256d* c) {
  constexpr std::uint32_t RP = 4 * V;
  // Unused q slots (an axis of 2 or 3 nodes): the first row, with the weight 0 axis_stencil
  // gives them.
  const QRows q{s2.count > 1 ? RP : 0,   s2.count > 2 ? 2 * RP : 0, s2.count > 3 ? 3 * RP : 0,
                _mm256_set1_pd(s2.w[0]), _mm256_set1_pd(s2.w[1]),   _mm256_set1_pd(s2.w[2]),
                _mm256_set1_pd(s2.w[3])};
  __m256d even[V], odd[V];
#pragma GCC unroll 4
  for (std::uint32_t v = 0; v < V; ++v) even[v] = odd[v] = _mm256_setzero_pd();
  for (std::uint32_t a = 0; a < s0.count; ++a) {
    std::uint32_t bb = 0;
    for (; bb + 1 < s1.count; bb += 2) {
      add_pair<V>(x, s0, s1, s2.first, q, a, bb, even);
      add_pair<V>(x, s0, s1, s2.first, q, a, bb + 1, odd);
    }
    if (bb < s1.count) add_pair<V>(x, s0, s1, s2.first, q, a, bb, even);
  }
#pragma GCC unroll 4
  for (std::uint32_t v = 0; v < V; ++v)
    c[v] = _mm256_mul_pd(_mm256_add_pd(even[v], odd[v]), _mm256_loadu_pd(x.basis_scale + 4 * v));
}

}  // namespace

__attribute__((target("avx2,fma"))) void solar_coefficients_x86_v3(const SolarArgs& x,
                                                                   const Stencil& s0,
                                                                   const Stencil& s1,
                                                                   const Stencil& s2, double* c) {
  __m256d cv[4];
  const std::uint32_t v = x.rank_padded / 4;
  switch (v) {  // the rank fixed at compile time: the sums stay in registers
    case 1: solar_coefficients<1>(x, s0, s1, s2, cv); break;
    case 2: solar_coefficients<2>(x, s0, s1, s2, cv); break;
    case 3: solar_coefficients<3>(x, s0, s1, s2, cv); break;
    default: solar_coefficients<4>(x, s0, s1, s2, cv); break;
  }
  for (std::uint32_t k = 0; k < v && k < 4; ++k) _mm256_storeu_pd(c + 4 * k, cv[k]);
}

__attribute__((target("avx2,fma"))) void solar_table_x86_v3(const SolarArgs& x, const Stencil& s0,
                                                            const Stencil& s1, const Stencil& s2,
                                                            float* ls) {
  alignas(32) double c[kMaxRank];  // rank_padded <= kMaxRank
  solar_coefficients_x86_v3(x, s0, s1, s2, c);
  if (solar_below_floor(x, c)) {  // kernel_paths.h: every band's L_S is below the floor
    for (std::uint32_t b0 = 0; b0 < x.padded_bands; b0 += kBlock)
      _mm256_storeu_ps(ls + b0, _mm256_setzero_ps());
    return;
  }
  // Per band: y_b = offset_b + sum_k c_k V_k(b) in double, then L_S = 2^y - floor clamped at 0
  // (max with +0: NaN and -0 give +0, as in the portable select).
  const std::uint32_t np = x.padded_bands, rank = x.rank;
  const __m256d floor = _mm256_set1_pd(x.floor);
  const __m256d lo = _mm256_set1_pd(-1000.0), hi = _mm256_set1_pd(1000.0);
  for (std::uint32_t b0 = 0; b0 < np; b0 += kBlock) {
    __m256d y0 = _mm256_loadu_pd(x.offset + b0), y1 = _mm256_loadu_pd(x.offset + b0 + 4);
    for (std::uint32_t k = 0; k < rank; ++k) {
      const __m256d ck = _mm256_broadcast_sd(c + k);
      const double* wk = x.weight + std::size_t{k} * np + b0;
      y0 = _mm256_fmadd_pd(ck, _mm256_loadu_pd(wk), y0);
      y1 = _mm256_fmadd_pd(ck, _mm256_loadu_pd(wk + 4), y1);
    }
    if (x.needs_exp2_clamp) {  // exp2_clamp: NaN stays NaN (max/min return it as the second operand)
      y0 = _mm256_min_pd(hi, _mm256_max_pd(lo, y0));
      y1 = _mm256_min_pd(hi, _mm256_max_pd(lo, y1));
    }
    const __m128 f0 = _mm256_cvtpd_ps(exp2_minus_floor4(y0, floor));
    const __m128 f1 = _mm256_cvtpd_ps(exp2_minus_floor4(y1, floor));
    _mm256_storeu_ps(ls + b0, _mm256_max_ps(_mm256_set_m128(f1, f0), _mm256_setzero_ps()));
  }
}

__attribute__((target("avx2,fma"))) void emissivity_table_x86_v3(const Lagrange4Rows& s,
                                                                 std::uint32_t np, float* eps) {
  const __m256 w0 = _mm256_set1_ps(s.w[0]), w1 = _mm256_set1_ps(s.w[1]),
               w2 = _mm256_set1_ps(s.w[2]), w3 = _mm256_set1_ps(s.w[3]);
  for (std::uint32_t b = 0; b < np; b += kBlock) {
    __m256 t = _mm256_mul_ps(w0, _mm256_loadu_ps(s.row[0] + b));
    t = _mm256_fmadd_ps(w1, _mm256_loadu_ps(s.row[1] + b), t);
    t = _mm256_fmadd_ps(w2, _mm256_loadu_ps(s.row[2] + b), t);
    t = _mm256_fmadd_ps(w3, _mm256_loadu_ps(s.row[3] + b), t);
    _mm256_storeu_ps(eps + b, t);
  }
}

__attribute__((target("avx2,fma"))) std::uint32_t invert_bands_x86_v3(const InversionArgs& a,
                                                                      const float* radiance,
                                                                      std::uint32_t bands,
                                                                      const InversionOutputs& out) {
  return invert_bands_lanes<X86V3Lanes>(a, radiance, bands, out);
}

}  // namespace brdf::rt::detail

#endif  // BRDF_KERNEL_HAS_X86_V3
