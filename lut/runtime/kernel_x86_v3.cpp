// The per-band inversion with AVX2 + FMA intrinsics (x86-64-v3), for CPUs that have them; the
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

namespace brdf::rt::detail {

bool cpu_runs_x86_v3() {
  __builtin_cpu_init();
  return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
}

namespace {

#define BRDF_V3 __attribute__((target("avx2,fma"), always_inline)) inline

// The brightness lookup of bt_interpolate (kernel.cpp) on 8 lanes, in three steps (position,
// gather, interpolation) so that the Lambertian lookup can reuse the pairs of the emission
// lookup. Position, with the band constants of BandBlock: pos = bits(L) - bits(first node) is
// the position in the band's table in units of 2^-shift segments, so that one unsigned
// comparison, pos <= last_pos, is the whole guard (below the table pos wraps around above it;
// NaN, infinite, negative and subnormal radiances land outside too; the last node itself is
// inside). The pair at the last node is (T_last, T_last), so j0 = min(j, last) reads a pair of
// the band for every lane, outside ones included, and the last node comes back exactly
// (fraction 0 there). The arithmetic is bt_interpolate's, T0 + frac (T1 - T0) with one FMA.
struct BtPosition8 {
  __m256i inside;  // lanes inside the table (all ones)
  __m256i order;   // index of the segment's node pair, in gather order (to_gather_order)
  __m256 frac;     // position within the segment, [0, 1)
};

// The lane permutation to gather order: lanes {0, 1, 4, 5}, then {2, 3, 6, 7}.
BRDF_V3 __m256i to_gather_order(__m256i lanes) {
  return _mm256_permutevar8x32_epi32(lanes, _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7));
}

BRDF_V3 BtPosition8 bt_position8(const BandBlock& c, __m128i shift, __m256i rem_mask,
                                 __m256 frac_scale, __m256 radiance) {
  const __m256i pos =
      _mm256_sub_epi32(_mm256_castps_si256(radiance),
                       _mm256_load_si256(reinterpret_cast<const __m256i*>(c.first_pos)));
  const __m256i last_pos = _mm256_load_si256(reinterpret_cast<const __m256i*>(c.last_pos));
  const __m256i in =
      _mm256_cmpeq_epi32(_mm256_min_epu32(pos, last_pos), pos);  // pos <= last_pos, unsigned
  const __m256i j = _mm256_srl_epi32(pos, shift);
  const __m256i j0 =
      _mm256_min_epu32(j, _mm256_load_si256(reinterpret_cast<const __m256i*>(c.last)));
  const __m256 frac =
      _mm256_mul_ps(_mm256_cvtepi32_ps(_mm256_and_si256(pos, rem_mask)), frac_scale);
  const __m256i idx =
      _mm256_add_epi32(_mm256_load_si256(reinterpret_cast<const __m256i*>(c.offset)), j0);
  return {in, to_gather_order(idx), frac};
}

// Both nodes of a segment in one 64-bit element: two gathers of 4 pairs (half a: lanes {0, 1,
// 4, 5}, half b: {2, 3, 6, 7}), so that one in-lane shuffle puts every T0 (and every T1) in
// lane order.
struct BtPairs8 {
  __m256i a, b;
};

BRDF_V3 BtPairs8 gather_pairs8(const long long* pairs, const BtPosition8& p) {
  return {_mm256_i32gather_epi64(pairs, _mm256_castsi256_si128(p.order), 8),
          _mm256_i32gather_epi64(pairs, _mm256_extracti128_si256(p.order, 1), 8)};
}

// The pairs of `p` in the lanes that are inside its table and need another segment than
// `known`'s lookup; `known`'s pairs in the others (the same segment, or a lane outside, where
// the value is selected away). A half with no such lane is not gathered: the Lambertian lookup
// often lands in the emission lookup's segment, or outside the table (a metal's Lambertian
// solar term is far larger than its BRDF's off the specular direction).
BRDF_V3 BtPairs8 regather_pairs8(const long long* pairs, const BtPosition8& p,
                                 const BtPosition8& known, BtPairs8 known_pairs) {
  // In gather order: the lanes inside, compared by pair index.
  const __m256i need =
      _mm256_andnot_si256(_mm256_cmpeq_epi32(p.order, known.order), to_gather_order(p.inside));
  const __m128i need_a = _mm256_castsi256_si128(need), need_b = _mm256_extracti128_si256(need, 1);
  if (!_mm_testz_si128(need_a, need_a))
    known_pairs.a = _mm256_mask_i32gather_epi64(
        known_pairs.a, pairs, _mm256_castsi256_si128(p.order), _mm256_cvtepi32_epi64(need_a), 8);
  if (!_mm_testz_si128(need_b, need_b))
    known_pairs.b =
        _mm256_mask_i32gather_epi64(known_pairs.b, pairs, _mm256_extracti128_si256(p.order, 1),
                                    _mm256_cvtepi32_epi64(need_b), 8);
  return known_pairs;
}

// T0 + frac (T1 - T0); NaN outside the table.
BRDF_V3 __m256 bt_interpolate8(const BtPairs8& g, const BtPosition8& p) {
  const __m256 ga = _mm256_castsi256_ps(g.a), gb = _mm256_castsi256_ps(g.b);
  const __m256 t0 = _mm256_shuffle_ps(ga, gb, _MM_SHUFFLE(2, 0, 2, 0));
  const __m256 t1 = _mm256_shuffle_ps(ga, gb, _MM_SHUFFLE(3, 1, 3, 1));
  const __m256 t = _mm256_fmadd_ps(p.frac, _mm256_sub_ps(t1, t0), t0);
  return _mm256_blendv_ps(_mm256_set1_ps(__builtin_nanf("")), t, _mm256_castsi256_ps(p.inside));
}

// The flag bit where the mask is set, 0 elsewhere.
BRDF_V3 __m256i bit(__m256 mask, std::uint32_t flag) {
  return _mm256_and_si256(_mm256_castps_si256(mask), _mm256_set1_epi32(static_cast<int>(flag)));
}

// Per-pixel values of the inversion, in registers.
struct PixelConstants {
  const long long* pairs;
  __m128i shift;
  __m256i rem_mask;
  __m256 frac_scale, lamb_scale, glint_threshold;
};

// One block of 8 bands: outputs into *e_out .. *d_out, the lanes' flag bits (PixelFlag, live
// lanes only) OR-ed into *flags. The float32 formulas and their order are invert_block's
// (kernel.cpp), a * b + c contracted into one FMA.
BRDF_V3 void invert_block8(const BandBlock& c, const PixelConstants& k, const float* ls_b,
                           const float* eps_b, __m256 l, __m256 live, __m256i* flags, __m256* e_out,
                           __m256* t_out, __m256* g_out, __m256* d_out) {
  const __m256 nan = _mm256_set1_ps(__builtin_nanf(""));
  const __m256 zero = _mm256_setzero_ps();
  const __m256 one = _mm256_set1_ps(1.0f);
  const __m256 e = _mm256_load_ps(eps_b);
  const __m256 ls = _mm256_load_ps(ls_b);
  const __m256 inv_e = _mm256_div_ps(one, e);
  const __m256 rho = _mm256_sub_ps(one, e);
  const __m256 lq =
      _mm256_mul_ps(_mm256_sub_ps(l, _mm256_load_ps(c.path)), _mm256_load_ps(c.inv_tau));
  // eq 3 inverted: L_e = L_p' - L_S - rho_H L_down
  const __m256 le = _mm256_fnmadd_ps(rho, _mm256_load_ps(c.down), _mm256_sub_ps(lq, ls));
  const __m256 lb = _mm256_mul_ps(le, inv_e);
  // Lambertian treatment with the same rho_H: L_S,lamb = E_sun cos(theta_i) rho_H / pi.
  const __m256 sun_l = _mm256_mul_ps(_mm256_mul_ps(_mm256_load_ps(c.sun), k.lamb_scale), rho);
  const __m256 lbl = _mm256_fmadd_ps(_mm256_sub_ps(ls, sun_l), inv_e, lb);
  // Glint fraction, 0 for a zero radiance (the quotient is selected away there).
  const __m256 quotient = _mm256_div_ps(_mm256_mul_ps(_mm256_load_ps(c.tau), ls), l);
  const __m256 g_frac = _mm256_and_ps(quotient, _mm256_cmp_ps(l, zero, _CMP_GT_OQ));
  // Ordered comparisons: false for NaN.
  const __m256 finite =
      _mm256_and_ps(_mm256_cmp_ps(l, zero, _CMP_GE_OQ),
                    _mm256_cmp_ps(l, _mm256_set1_ps(__builtin_inff()), _CMP_LT_OQ));
  const __m256 saturated =
      _mm256_and_ps(finite, _mm256_cmp_ps(l, _mm256_load_ps(c.sat), _CMP_GE_OQ));
  const __m256 valid = _mm256_andnot_ps(saturated, finite);
  const __m256 physical =
      _mm256_and_ps(_mm256_cmp_ps(le, zero, _CMP_GT_OQ), _mm256_cmp_ps(e, zero, _CMP_GT_OQ));
  const BtPosition8 pt = bt_position8(c, k.shift, k.rem_mask, k.frac_scale, lb);
  const BtPosition8 pl = bt_position8(c, k.shift, k.rem_mask, k.frac_scale, lbl);
  const BtPairs8 gt = gather_pairs8(k.pairs, pt);
  const __m256 t_raw = bt_interpolate8(gt, pt);
  const __m256 tl = bt_interpolate8(regather_pairs8(k.pairs, pl, pt, gt), pl);
  const __m256i t_inside = pt.inside, l_inside = pl.inside;
  const __m256 t = _mm256_blendv_ps(nan, t_raw, physical);
  const __m256 glint = _mm256_cmp_ps(g_frac, k.glint_threshold, _CMP_GT_OQ);
  // The lanes' flags as one word each (one accumulator, not one per flag).
  const __m256 live_valid = _mm256_and_ps(live, valid);
  const __m256i f0 = _mm256_or_si256(bit(_mm256_and_ps(live, saturated), kFlagSaturated),
                                     bit(_mm256_andnot_ps(finite, live), kFlagInvalidInput));
  const __m256i f1 = _mm256_or_si256(bit(_mm256_and_ps(live_valid, glint), kFlagGlint),
                                     bit(_mm256_andnot_ps(physical, live_valid), kFlagNonPhysical));
  const __m256i f2 = _mm256_or_si256(
      bit(_mm256_andnot_ps(_mm256_castsi256_ps(t_inside), _mm256_and_ps(live_valid, physical)),
          kFlagTemperatureRange),
      bit(_mm256_andnot_ps(_mm256_castsi256_ps(l_inside), live_valid), kFlagLambertianRange));
  *flags = _mm256_or_si256(*flags, _mm256_or_si256(f0, _mm256_or_si256(f1, f2)));
  *e_out = _mm256_blendv_ps(nan, le, valid);
  *t_out = _mm256_blendv_ps(nan, t, valid);
  *g_out = _mm256_blendv_ps(nan, g_frac, valid);
  *d_out = _mm256_blendv_ps(nan, _mm256_sub_ps(tl, t), valid);
}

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
  const BandBlock* const blocks = a.blocks;
  const float* const ls = a.ls;
  const float* const eps = a.eps;
  float* const oe = out.emission;
  float* const ot = out.temperature_K;
  float* const og = out.glint;
  float* const od = out.lambertian_delta_K;
  const PixelConstants k{reinterpret_cast<const long long*>(a.bt_pairs_K),
                         _mm_cvtsi32_si128(static_cast<int>(a.bt_shift)),
                         _mm256_set1_epi32(static_cast<int>((1u << a.bt_shift) - 1u)),
                         _mm256_set1_ps(a.bt_frac_scale),
                         _mm256_set1_ps(a.lamb_scale),
                         _mm256_set1_ps(a.glint_threshold)};
  __m256i flags = _mm256_setzero_si256();
  const __m256 all = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
  __m256 e, t, g, d;
  const std::uint32_t whole = bands / kBlock;
  for (std::uint32_t i = 0; i < whole; ++i) {
    const std::uint32_t b0 = i * kBlock;
    invert_block8(blocks[i], k, ls + b0, eps + b0, _mm256_loadu_ps(radiance + b0), all, &flags, &e,
                  &t, &g, &d);
    _mm256_storeu_ps(oe + b0, e);
    _mm256_storeu_ps(ot + b0, t);
    _mm256_storeu_ps(og + b0, g);
    _mm256_storeu_ps(od + b0, d);
  }
  if (whole * kBlock < bands) {
    // The last partial block: radiances padded with 0 (nothing read beyond the span), outputs
    // written under the mask of the live lanes.
    const std::uint32_t b0 = whole * kBlock;
    const int live_n = static_cast<int>(bands - b0);
    const __m256i live =
        _mm256_cmpgt_epi32(_mm256_set1_epi32(live_n), _mm256_setr_epi32(0, 1, 2, 3, 4, 5, 6, 7));
    invert_block8(blocks[whole], k, ls + b0, eps + b0, _mm256_maskload_ps(radiance + b0, live),
                  _mm256_castsi256_ps(live), &flags, &e, &t, &g, &d);
    _mm256_maskstore_ps(oe + b0, live, e);
    _mm256_maskstore_ps(ot + b0, live, t);
    _mm256_maskstore_ps(og + b0, live, g);
    _mm256_maskstore_ps(od + b0, live, d);
  }
  // OR of the 8 lanes' words.
  __m128i f = _mm_or_si128(_mm256_castsi256_si128(flags), _mm256_extracti128_si256(flags, 1));
  f = _mm_or_si128(f, _mm_shuffle_epi32(f, _MM_SHUFFLE(1, 0, 3, 2)));
  f = _mm_or_si128(f, _mm_shuffle_epi32(f, _MM_SHUFFLE(2, 3, 0, 1)));
  return static_cast<std::uint32_t>(_mm_cvtsi128_si32(f));
}

}  // namespace brdf::rt::detail

#endif  // BRDF_KERNEL_HAS_X86_V3
