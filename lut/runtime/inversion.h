#pragma once
// Internal to the kernel: the per-band inversion of one pixel (eqs 2-3 inverted, validity, the
// two brightness-table lookups, the flags), written once over a lane type, in the manner of
// Eigen's packet math: each version of the kernel (kernel_paths.h) supplies a traits struct V
// of small always-inlined operations on its lanes, and instantiates the templates below with
// it. Three lane types exist:
//   * PortableLanes (kernel.cpp): one band, a float; kernel.cpp runs the formula in a loop over
//     blocks of kBlock bands written for the compiler's vectorizer (SSE2, NEON on the board);
//   * X86V3Lanes (kernel_x86_v3.cpp): 8 bands in an __m256, masks as all-ones lanes;
//   * X86V4Lanes (kernel_x86_v4.cpp): 16 bands in an __m512, masks in __mmask16 registers.
// Every formula below is evaluated by each lane type in the same order with the same IEEE
// float32 operations. V::fmadd (a * b + c) and V::fnmadd (c - a * b) are one FMA on the x86
// lane types and a separate multiply and add in the portable one, which is the only difference
// between the paths' results (rounding); X86V4Lanes performs X86V3Lanes's operations on wider
// vectors, so those two give the same bits (tests/lut/test_kernel.cpp checks both).
//
// What V provides (F: float lanes, M: a mask of lanes, I: uint32 lanes):
//   set1(x); add, sub, mul, div, fmadd, fnmadd; gt, ge, lt (ordered: false for NaN) -> M;
//   and_(a, b), andnot(a, b) = !a & b on M; select(m, a, b) = m ? a : b;
//   zero_unless(m, a) = m ? a : 0;
//   bits(F) -> I (the bit patterns); sub_i, add_i, and_i, min_u (unsigned); le_u -> M
//   (unsigned a <= b); srl(I, Pixel::shift); to_float(I) (for values below 2^24);
//   pair_order(I): the pair indices in the order gather_pairs reads them;
//   gather_pairs(Pixel, Position) -> Pairs, the node pair (T_j, T_j+1) of every lane;
//   regather_pairs(Pixel, Position p, Position known, Pairs known_pairs): p's pairs, reusing
//   known_pairs wherever p reads the same pair or lies outside its table (a masked gather where
//   the lane type has one, everything gathered where not);
//   pair_nodes(Pairs, &t0, &t1): T_j and T_j+1 in lane order;
//   flag_bits(m, bit) -> I (bit where m, 0 elsewhere), or_i.
// Bands (the band constants) and Pixel (the per-pixel constants) are V's structs with the
// members named in invert_lanes and bt_position; how they are loaded is V's business.
//
// Every function is always inlined and carries BRDF_LANE_TARGET, the instruction set of the
// translation unit that includes this header (defined there before the include: empty in
// kernel.cpp, the AVX2 or AVX-512 target attribute in the x86 files), and everything lives in
// an unnamed namespace, so that each translation unit has its own copy compiled for its own
// instruction set and nothing compiled for AVX2 can be linked into the portable path. Standard
// library only.
#include <cstdint>
#include <limits>

#include "lut/runtime/kernel.h"

#if !defined(BRDF_LANE_TARGET)
#error "define BRDF_LANE_TARGET (the target attribute of the including file, or nothing)"
#endif

#define BRDF_LANES [[gnu::always_inline]] BRDF_LANE_TARGET inline

namespace brdf::rt::detail {
namespace {

// A radiance's place in its band's brightness table.
template <class V>
struct BtPosition {
  typename V::M inside;  // lanes inside the table
  typename V::I order;   // index of the segment's node pair, in V::pair_order
  typename V::F frac;    // position within the segment, [0, 1)
};

// The brightness lookup of correction_table.h in two steps, position and interpolation, with
// the node-pair gather between them (so that the Lambertian lookup can reuse the pairs of the
// emission lookup). Position, with the band constants first_pos = bits of the band's first node
// (first << shift), last_pos = last << shift, last = count - 1, offset of the band's nodes:
// pos = bits(L) - first_pos is the position in the band's table in units of 2^-shift
// segments, so that one unsigned comparison, pos <= last_pos, is the whole guard: below the
// table pos wraps around above it, and non-positive, NaN, infinite and subnormal radiances land
// outside too (negative ones have the sign bit set; 0 and subnormals lie below the first node,
// first >= 1 for a table of normal radiances); the last node itself is inside. The pair of node
// j0 = min(j, last) is read for every lane, outside ones included, so the reads stay inside the
// band's nodes; at the last node the fraction is 0 and its pair's second value is not used.
template <class V>
BRDF_LANES BtPosition<V> bt_position(const typename V::Bands& c, const typename V::Pixel& k,
                                     typename V::F radiance) {
  const typename V::I pos = V::sub_i(V::bits(radiance), c.first_pos);
  const typename V::M inside = V::le_u(pos, c.last_pos);
  const typename V::I j0 = V::min_u(V::srl(pos, k.shift), c.last);
  const typename V::F frac = V::mul(V::to_float(V::and_i(pos, k.rem_mask)), k.frac_scale);
  return {inside, V::pair_order(V::add_i(c.offset, j0)), frac};
}

// T0 + frac (T1 - T0), NaN outside the table. Arithmetic in float32: the nodes are the UQ16.16
// values rounded to float, times 2^-16 (exact) (<= 2^-17 K off below 256 K, <= 2^-16 K above),
// T1 - T0 is exact (Sterbenz), and the result is T0 at frac = 0 exactly: node values come back
// as the float of the stored value; in between, <= 3e-5 K from the exact interpolant.
template <class V>
BRDF_LANES typename V::F bt_interpolate(const typename V::Pairs& pairs, const BtPosition<V>& p) {
  typename V::F t0, t1;
  V::pair_nodes(pairs, &t0, &t1);
  const typename V::F t = V::fmadd(p.frac, V::sub(t1, t0), t0);
  return V::select(p.inside, t, V::set1(std::numeric_limits<float>::quiet_NaN()));
}

// The four products of a lane (kernel.h: PixelOutputs).
template <class V>
struct LaneOutputs {
  typename V::F emission, temperature_K, glint, lambertian_delta_K;
};

// The inversion of one vector of bands, branch-free over its lanes. `l`: the radiances L_p;
// `ls`, `e`: the pixel's L_S and eps_b; `live`: the lanes that are bands of the pixel (the
// others compute on padding and add no flag). A saturated or invalid band contributes no
// glint (its fraction is not known) and gets NaN outputs. The lanes' flag bits (PixelFlag) are
// OR-ed into *flags, one word per lane until the end of the pixel.
template <class V>
BRDF_LANES LaneOutputs<V> invert_lanes(const typename V::Bands& c, const typename V::Pixel& k,
                                       typename V::F ls, typename V::F e, typename V::F l,
                                       typename V::M live, typename V::I* flags) {
  using F = typename V::F;
  using M = typename V::M;
  using I = typename V::I;
  const F nan = V::set1(std::numeric_limits<float>::quiet_NaN());
  const F zero = V::set1(0.0f);
  const F one = V::set1(1.0f);
  const F inv_e = V::div(one, e);
  const F rho = V::sub(one, e);
  const F lq = V::mul(V::sub(l, c.path), c.inv_tau);  // L_p' = (L_p - L_path) / tau
  // eq 3 inverted: L_e = L_p' - L_S - rho_H L_down
  const F le = V::fnmadd(rho, c.down, V::sub(lq, ls));
  const F lb = V::mul(le, inv_e);
  // Lambertian treatment with the same rho_H: L_S,lamb = E_sun cos(theta_i) rho_H / pi.
  const F sun_l = V::mul(V::mul(c.sun, k.lamb_scale), rho);
  const F lbl = V::fmadd(V::sub(ls, sun_l), inv_e, lb);
  // Guard: the glint fraction of a zero radiance is 0, not 0/0 (the quotient is computed for
  // every lane and selected away: a division on one branch only is not if-converted).
  const F quotient = V::div(V::mul(c.tau, ls), l);
  const F g_frac = V::zero_unless(V::gt(l, zero), quotient);
  // Ordered comparisons: false for NaN (and l >= 0 false for negative radiances).
  const M finite =
      V::and_(V::ge(l, zero), V::lt(l, V::set1(std::numeric_limits<float>::infinity())));
  const M saturated = V::and_(finite, V::ge(l, c.sat));
  const M valid = V::andnot(saturated, finite);
  const M physical = V::and_(V::gt(le, zero), V::gt(e, zero));
  const BtPosition<V> pt = bt_position<V>(c, k, lb);
  const BtPosition<V> pl = bt_position<V>(c, k, lbl);
  const typename V::Pairs gt = V::gather_pairs(k, pt);
  const F t_raw = bt_interpolate<V>(gt, pt);
  const F tl = bt_interpolate<V>(V::regather_pairs(k, pl, pt, gt), pl);
  const F t = V::select(physical, t_raw, nan);
  const M glint = V::gt(g_frac, k.glint_threshold);
  const M live_valid = V::and_(live, valid);
  const I f0 = V::or_i(V::flag_bits(V::and_(live, saturated), kFlagSaturated),
                       V::flag_bits(V::andnot(finite, live), kFlagInvalidInput));
  const I f1 = V::or_i(V::flag_bits(V::and_(live_valid, glint), kFlagGlint),
                       V::flag_bits(V::andnot(physical, live_valid), kFlagNonPhysical));
  const I f2 = V::or_i(
      V::flag_bits(V::andnot(pt.inside, V::and_(live_valid, physical)), kFlagTemperatureRange),
      V::flag_bits(V::andnot(pl.inside, live_valid), kFlagLambertianRange));
  *flags = V::or_i(*flags, V::or_i(f0, V::or_i(f1, f2)));
  return {V::select(valid, le, nan), V::select(valid, t, nan), V::select(valid, g_frac, nan),
          V::select(valid, V::sub(tl, t), nan)};
}

// All bands of one pixel for a vector lane type (V::kLanes bands a vector): whole vectors read
// and write in place, the last partial one under the mask of its live lanes (nothing read or
// written beyond the spans; V::load_padded reads the padded per-band arrays). Returns the
// pixel's flags.
template <class V>
BRDF_LANES std::uint32_t invert_bands_lanes(const InversionArgs& args, const float* radiance,
                                            std::uint32_t bands, const InversionOutputs& outs) {
  // Local copies: the vector stores may alias anything (the intrinsics' unaligned types), and
  // the pointers would be reloaded from the caller's structs after every store.
  const InversionArgs a = args;
  const InversionOutputs out = outs;
  const typename V::Pixel k = V::pixel(a);
  typename V::I flags = V::zero_i();
  std::uint32_t b0 = 0;
  for (; b0 + V::kLanes <= bands; b0 += V::kLanes) {
    const typename V::M all = V::all_lanes();
    const LaneOutputs<V> r =
        invert_lanes<V>(V::load_bands(a, b0, all), k, V::load_padded(a.ls + b0, all),
                        V::load_padded(a.eps + b0, all), V::loadu(radiance + b0), all, &flags);
    V::storeu(out.emission + b0, r.emission);
    V::storeu(out.temperature_K + b0, r.temperature_K);
    V::storeu(out.glint + b0, r.glint);
    V::storeu(out.lambertian_delta_K + b0, r.lambertian_delta_K);
  }
  if (b0 < bands) {
    const typename V::M live = V::first_lanes(bands - b0);
    const LaneOutputs<V> r = invert_lanes<V>(
        V::load_bands(a, b0, live), k, V::load_padded(a.ls + b0, live),
        V::load_padded(a.eps + b0, live), V::maskload(radiance + b0, live), live, &flags);
    V::maskstore(out.emission + b0, live, r.emission);
    V::maskstore(out.temperature_K + b0, live, r.temperature_K);
    V::maskstore(out.glint + b0, live, r.glint);
    V::maskstore(out.lambertian_delta_K + b0, live, r.lambertian_delta_K);
  }
  return V::reduce_or(flags);
}

}  // namespace
}  // namespace brdf::rt::detail
