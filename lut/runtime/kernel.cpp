#include "lut/runtime/kernel.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <stdexcept>

#include "lut/runtime/coherent_glint.h"
#include "lut/runtime/fast_math.h"
#include "lut/runtime/kernel_paths.h"
#define BRDF_LANE_TARGET  // the portable path: the baseline of the target
#include "lut/runtime/inversion.h"

// Instruction sets. The per-band work (the inversion, the solar term, the emissivity) exists in
// three versions (kernel_paths.h): plain loops over blocks of bands that the compiler vectorizes
// for whatever the target offers (SSE2 on any x86-64, NEON on the aarch64 board), AVX2 + FMA
// intrinsics (kernel_x86_v3.cpp), and the same operations on AVX-512 vectors
// (kernel_x86_v4.cpp, bit-identical to the AVX2 ones); the inversion of all three is the one of
// inversion.h, instantiated with each version's lane traits; a Corrector runs the best one the CPU has
// (best_kernel_path(), decided once from CPUID). They differ only in rounding (FMA contracts
// a*b+c into one rounding): all are inside the budget the baker measures (with the path of the
// machine it runs on, which `brdf bake`, `lut-check` and `bench` print), and on one machine
// every caller (the firmware, the host replay, the Python module) runs the same one.

namespace brdf::rt {

namespace detail {
namespace {

// The lanes of the portable inversion (inversion.h): one band, a float, its masks bools; the
// block loops of invert_block run them kBlock at a time, a branch-free loop of constant trip
// count written for the vectorizer (measured: GCC 12 at -O2 leaves this loop scalar on x86-64,
// before this rewrite as after it; objdump of invert_bands_portable).
// Multiply and add stay separate operations (the build does not contract a * b + c: ISO C++
// mode, -ffp-contract=off). The brightness lookup reads the node pair (T_j, T_j+1) as two
// adjacent nodes of the band table (bt_nodes_K, padded with one node at its end, so that the
// last node of the last band has a successor to read; at a band's last node the second value
// is the next band's first node or the pad, used with fraction 0). Every lane reads its pair
// (no masked gather), so regather_pairs reads all of them.
#define BRDF_PORTABLE [[gnu::always_inline]] static
struct PortableLanes {
  using F = float;
  using M = bool;
  using I = std::uint32_t;
  struct Bands {
    float path, inv_tau, tau, down, sun, sat;
    std::uint32_t first_pos, last_pos, last, offset;
  };
  struct Pixel {
    const float* nodes_K;
    std::uint32_t shift, rem_mask;
    float frac_scale, lamb_scale, glint_threshold;
  };
  struct Pairs {
    float t0, t1;
  };
  BRDF_PORTABLE Pixel pixel(const InversionArgs& a) {
    return {a.bt_nodes_K,    a.bt_shift,   (1u << a.bt_shift) - 1u,
            a.bt_frac_scale, a.lamb_scale, a.glint_threshold};
  }
  BRDF_PORTABLE Bands brightness_band(std::uint32_t first, std::uint32_t last, std::uint32_t offset,
                                      std::uint32_t shift) {
    return {0, 0, 0, 0, 0, 0, first << shift, last << shift, last, offset};
  }
  BRDF_PORTABLE Bands band(const InversionArgs& a, std::uint32_t b) {
    Bands c = brightness_band(a.bt_first[b], a.bt_last[b], a.bt_offset[b], a.bt_shift);
    c.path = a.path[b];
    c.inv_tau = a.inv_tau[b];
    c.tau = a.tau[b];
    c.down = a.down[b];
    c.sun = a.sun[b];
    c.sat = a.sat[b];
    return c;
  }
  BRDF_PORTABLE F set1(float x) { return x; }
  BRDF_PORTABLE F sub(F a, F b) { return a - b; }
  BRDF_PORTABLE F mul(F a, F b) { return a * b; }
  BRDF_PORTABLE F div(F a, F b) { return a / b; }
  BRDF_PORTABLE F fmadd(F a, F b, F c) { return a * b + c; }   // two roundings
  BRDF_PORTABLE F fnmadd(F a, F b, F c) { return c - a * b; }  // two roundings
  BRDF_PORTABLE M gt(F a, F b) { return a > b; }
  BRDF_PORTABLE M ge(F a, F b) { return a >= b; }
  BRDF_PORTABLE M lt(F a, F b) { return a < b; }
  // Bitwise & (not &&): both sides are evaluated, so the lane stays free of branches (a
  // comparison that may raise an FP flag is not speculated past a branch).
  BRDF_PORTABLE M and_(M a, M b) { return a & b; }
  BRDF_PORTABLE M andnot(M a, M b) { return !a & b; }
  BRDF_PORTABLE F select(M m, F a, F b) { return m ? a : b; }
  BRDF_PORTABLE F zero_unless(M m, F a) { return m ? a : 0.0f; }
  BRDF_PORTABLE I bits(F x) { return std::bit_cast<std::uint32_t>(x); }
  BRDF_PORTABLE I sub_i(I a, I b) { return a - b; }
  BRDF_PORTABLE I add_i(I a, I b) { return a + b; }
  BRDF_PORTABLE I and_i(I a, I b) { return a & b; }
  BRDF_PORTABLE I min_u(I a, I b) { return a < b ? a : b; }
  BRDF_PORTABLE M le_u(I a, I b) { return a <= b; }
  BRDF_PORTABLE I srl(I a, std::uint32_t shift) { return a >> shift; }
  BRDF_PORTABLE F to_float(I a) { return static_cast<float>(a); }
  BRDF_PORTABLE I pair_order(I idx) { return idx; }
  BRDF_PORTABLE Pairs gather_pairs(const Pixel& k, const BtPosition<PortableLanes>& p) {
    return {k.nodes_K[p.order], k.nodes_K[p.order + 1]};
  }
  BRDF_PORTABLE Pairs regather_pairs(const Pixel& k, const BtPosition<PortableLanes>& p,
                                     const BtPosition<PortableLanes>&, Pairs) {
    return gather_pairs(k, p);
  }
  BRDF_PORTABLE void pair_nodes(const Pairs& p, F* t0, F* t1) {
    *t0 = p.t0;
    *t1 = p.t1;
  }
  BRDF_PORTABLE I flag_bits(M m, std::uint32_t bit) { return m ? bit : 0u; }
  BRDF_PORTABLE I or_i(I a, I b) { return a | b; }
};

}  // namespace
}  // namespace detail

namespace {

constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr double kInvPi = 0.31830988618379067154;
constexpr double kDegToRad = 3.14159265358979323846 / 180.0;

void fill_nan(const PixelOutputs& out, std::uint32_t n) {
  for (std::uint32_t b = 0; b < n; ++b) {
    out.emission[b] = kNaN;
    out.temperature_K[b] = kNaN;
    out.glint[b] = kNaN;
    out.lambertian_delta_K[b] = kNaN;
  }
}

bool spans_ok(const PixelOutputs& out, std::uint32_t n) {
  return out.emission.size() >= n && out.temperature_K.size() >= n && out.glint.size() >= n &&
         out.lambertian_delta_K.size() >= n;
}

}  // namespace

namespace {

// |v| for a direction vector: sqrt of the sum of squares (<= 1.5 ulp) where that cannot
// overflow or underflow, std::hypot (scaled, slower) otherwise.
inline double norm3(const double v[3]) {
  const double s = v[0] * v[0] + v[1] * v[1] + v[2] * v[2];
  if (s >= 1e-280 && s <= 1e280) return std::sqrt(s);  // false for NaN: hypot propagates it
  return std::hypot(v[0], v[1], v[2]);
}
// out = v / n for n > 0 (a norm of v): times 1/n where that reciprocal is finite, divided
// otherwise (a subnormal n).
inline void scale_to_unit(const double* v, double n, double* out, int count = 3) {
  const double inv = 1.0 / n;
  if (inv <= 1e300) {
    for (int c = 0; c < count; ++c) out[c] = v[c] * inv;
  } else {
    for (int c = 0; c < count; ++c) out[c] = v[c] / n;
  }
}
inline double norm2(double x, double y) {
  const double s = x * x + y * y;
  if (s >= 1e-280 && s <= 1e280) return std::sqrt(s);
  return std::hypot(x, y);  // 0, NaN, and the extremes
}

}  // namespace

PixelGeometry prepare_geometry(const double wi_in[3], const double ws_in[3]) {
  PixelGeometry g;
  const double ni = norm3(wi_in);
  const double ns = norm3(ws_in);
  // Guard: a zero or non-finite direction has no geometry; treat as "below the horizon" so the
  // pixel is flagged instead of producing numbers.
  if (!(ni > 0) || !(ns > 0) || !std::isfinite(ni) || !std::isfinite(ns)) {
    g.sun_below_horizon = true;
    g.view_below_horizon = true;
    return g;
  }
  // Normalized by one reciprocal each (a multiplication per component, within an ulp of the
  // quotient; divisions where the reciprocal of a tiny norm would overflow), the zenith angles
  // by polar_angle_rad (fast_math.h: atan2 within 2 ulp, no libm call): this function runs once
  // per pixel and was a sixth of the kernel's time.
  double wi[3], ws[3];
  scale_to_unit(wi_in, ni, wi);
  scale_to_unit(ws_in, ns, ws);
  const double si = norm2(wi[0], wi[1]);
  g.cos_theta_i = wi[2];
  g.sin_theta_i = si;
  g.theta_i_rad = polar_angle_rad(si, wi[2]);
  g.cos_theta_s = ws[2];
  g.theta_s_rad = polar_angle_rad(norm2(ws[0], ws[1]), ws[2]);
  g.sun_below_horizon = !(wi[2] > 0);
  g.view_below_horizon = !(ws[2] > 0);
  // Rotate the view's surface projection into the frame where the sun's azimuth is 0.
  double ex = 1.0, ey = 0.0;
  if (si > 0) {
    double e[2];
    scale_to_unit(wi, si, e, 2);  // (w_i,x, w_i,y) / sin(theta_i)
    ex = e[0];
    ey = e[1];
  }
  g.vx = ws[0] * ex + ws[1] * ey;
  g.vy = std::abs(ws[1] * ex - ws[0] * ey);
  return g;
}

PixelGeometry geometry_from_angles_deg(double theta_i_deg, double theta_s_deg, double dphi_deg) {
  const double ti = theta_i_deg * kDegToRad, ts = theta_s_deg * kDegToRad,
               dp = dphi_deg * kDegToRad;
  const double wi[3] = {std::sin(ti), 0.0, std::cos(ti)};
  const double ws[3] = {std::sin(ts) * std::cos(dp), std::sin(ts) * std::sin(dp), std::cos(ts)};
  return prepare_geometry(wi, ws);
}

bool kernel_path_available(KernelPath p) {
  switch (p) {
    case KernelPath::kPortable: return true;
#if defined(BRDF_KERNEL_HAS_X86_V3)
    case KernelPath::kX86V3: {
      static const bool v3 = detail::cpu_runs_x86_v3();
      return v3;
    }
    case KernelPath::kX86V4: {
      static const bool v4 = detail::cpu_runs_x86_v4();
      return v4;
    }
#endif
    default: return false;
  }
}

KernelPath best_kernel_path() {
  if (kernel_path_available(KernelPath::kX86V4)) return KernelPath::kX86V4;
  if (kernel_path_available(KernelPath::kX86V3)) return KernelPath::kX86V3;
  return KernelPath::kPortable;
}

const char* kernel_path_name(KernelPath p) {
  switch (p) {
    case KernelPath::kX86V3: return "x86-64-v3";
    case KernelPath::kX86V4: return "x86-64-v4";
    default: return "portable";
  }
}

// The floor test's constants (kernel_paths.h: solar_below_floor) of an expanded log2 table:
// the floor pattern is y_b = log2(floor) in every band (where L_S = 0); floor_c are its
// least-squares coefficients on the columns V_k (orthonormal from the factorization, up to
// their quantization, which floor_slack absorbs: it is measured with these very coefficients).
// A zero floor (log2 = -inf) or any non-finite value leaves floor_slack = +inf: no pixel passes.
void Corrector::set_floor_pattern(double floor_radiance, std::uint32_t nb, std::uint32_t np,
                                  Expanded* x) {
  const std::uint32_t rank = x->rank;
  const double log2_floor = std::log2(floor_radiance);
  x->floor_c.assign(rank, 0.0);
  x->weight_max.assign(rank, 0.0);
  for (std::uint32_t k = 0; k < rank; ++k) {
    const double* v = x->weight.data() + std::size_t{k} * np;
    double vy = 0, vv = 0;
    for (std::uint32_t b = 0; b < nb; ++b) {
      vy += v[b] * (log2_floor - x->offset[b]);
      vv += v[b] * v[b];
      x->weight_max[k] = std::max(x->weight_max[k], std::abs(v[b]));
    }
    x->floor_c[k] = vv > 0 ? vy / vv : 0.0;
  }
  double slack = -HUGE_VAL;
  for (std::uint32_t b = 0; b < nb; ++b) {
    double y = x->offset[b];
    for (std::uint32_t k = 0; k < rank; ++k)
      y += x->floor_c[k] * x->weight[std::size_t{k} * np + b];
    slack = std::max(slack, y - log2_floor);
  }
  x->floor_slack = std::isfinite(slack) ? slack : HUGE_VAL;
}

// Nodes in kelvin: float(raw) is the UQ16.16 value rounded once to float32, and the scaling by
// 2^-16 is exact, so every lookup gives the same bits as scaling after interpolating. One node
// more at the end (the last node again): the portable lookup reads the node after the one it
// interpolates from, also at the last node of the last band (fraction 0 there).
Corrector::BrightnessNodes Corrector::expand_brightness(const BrightnessTable& bt, std::uint32_t nb,
                                                        std::uint32_t np) {
  BrightnessNodes e;
  e.shift = bt.segment_shift;
  e.frac_scale = std::ldexp(1.0f, -static_cast<int>(bt.segment_shift));
  e.nodes_K.resize(bt.values.size() + 1, 0.0f);
  for (std::size_t i = 0; i < bt.values.size(); ++i)
    e.nodes_K[i] = static_cast<float>(bt.values[i]) * (1.0f / 65536.0f);
  if (!bt.values.empty()) e.nodes_K.back() = e.nodes_K[bt.values.size() - 1];
  e.first.assign(np, nb > 0 ? bt.first[0] : 0);
  e.last.assign(np, nb > 0 ? bt.count[0] - 1 : 0);
  e.offset.assign(np, nb > 0 ? bt.offset[0] : 0);
  for (std::uint32_t b = 0; b < nb; ++b) {
    e.first[b] = bt.first[b];
    e.last[b] = bt.count[b] - 1;
    e.offset[b] = bt.offset[b];
  }
  return e;
}

Corrector::Corrector(const CorrectionTable& table, KernelPath path)
    : table_(table),
      bands_(table.bands()),
      padded_((table.bands() + kBlock - 1) / kBlock * kBlock),
      path_kind_(path) {
  static_assert(kBlock == detail::kBlock, "the kernel and its paths pad bands alike");
  if (path != KernelPath::kPortable && path != KernelPath::kX86V3 && path != KernelPath::kX86V4)
    throw std::invalid_argument("Corrector: unknown kernel path");
  if (!kernel_path_available(path))
    throw std::invalid_argument(
        std::string("Corrector: this CPU (or this build) does not run the ") +
        kernel_path_name(path) + " kernel");
  const ScaledColumns& a = table.atmosphere;
  const std::uint32_t nb = bands_, np = padded_;
  // Padding lanes: a harmless band (tau 1, no path, no sun, never saturated); never output.
  inv_tau_.assign(np, 1.0f);
  tau_.assign(np, 1.0f);
  path_.assign(np, 0.0f);
  down_.assign(np, 0.0f);
  sun_.assign(np, 0.0f);
  sat_.assign(np, std::numeric_limits<float>::infinity());
  for (std::uint32_t b = 0; b < nb; ++b) {
    const double tau = a.value(b, kColTransmission);
    tau_[b] = static_cast<float>(tau);
    inv_tau_[b] = static_cast<float>(1.0 / tau);
    path_[b] = static_cast<float>(a.value(b, kColPathRadiance));
    down_[b] = static_cast<float>(a.value(b, kColDownwelling));
    sun_[b] = static_cast<float>(a.value(b, kColSolarIrradiance));
    sat_[b] = static_cast<float>(a.value(b, kColSaturation));
  }
  for (const MaterialTable& mt : table.materials) {
    Expanded x;
    if (mt.solar == SolarKind::kTable) {
      const std::uint32_t rank = mt.basis.cols, rp = (rank + 3) / 4 * 4;
      x.rank = rank;
      x.rank_padded = rp;
      x.theta_i = AxisFrame(mt.axis_theta_i);
      x.p = AxisFrame(mt.axis_p);
      x.q = AxisFrame(mt.axis_q);
      x.basis_scale.assign(rp, 0.0);
      for (std::uint32_t k = 0; k < rank; ++k) x.basis_scale[k] = mt.basis.scale(k);
      const std::size_t nodes = mt.basis.rows;
      x.basis.assign(nodes * rp, 0);
      for (std::size_t i = 0; i < nodes; ++i)
        for (std::uint32_t k = 0; k < rank; ++k) x.basis[i * rp + k] = mt.basis.raw[i * rank + k];
      x.weight.assign(std::size_t{rank} * np, 0.0);
      x.offset.assign(np, 0.0);
      for (std::uint32_t b = 0; b < nb; ++b) {
        x.offset[b] = mt.offset.value(0, b);
        for (std::uint32_t k = 0; k < rank; ++k)
          x.weight[std::size_t{k} * np + b] = mt.weights.value(k, b);
      }
      set_floor_pattern(mt.floor_radiance, nb, np, &x);
      // Bound of |y_b| over every interpolated geometry: the tricubic weights' absolute sum is at
      // most 1.63^3 < 8 (the Lebesgue constant of 4 equispaced nodes, end cells), so
      // |c_k| <= 8 max_node |basis_k|. Within 1000 for every band: exp2_approx's clamp cannot act.
      std::vector<double> cmax(rank, 0.0);
      for (std::size_t i = 0; i < mt.basis.raw.size(); ++i)
        cmax[i % rank] = std::max(cmax[i % rank], std::abs(static_cast<double>(mt.basis.raw[i])) *
                                                      x.basis_scale[i % rank]);
      for (std::uint32_t b = 0; b < nb; ++b) {
        double y = std::abs(x.offset[b]);
        for (std::uint32_t k = 0; k < rank; ++k)
          y += 8.0 * cmax[k] * std::abs(x.weight[std::size_t{k} * np + b]);
        if (!(y <= 1000.0)) x.needs_exp2_clamp = true;
      }
    }
    if (mt.solar == SolarKind::kLambertian) {
      x.lambertian.assign(np, 0.0f);
      for (std::uint32_t b = 0; b < nb; ++b)
        x.lambertian[b] = static_cast<float>(mt.lambertian.value(0, b));
    }
    if (mt.emissivity == EmissivityKind::kTable) {
      x.eps.assign(std::size_t{mt.eps.rows} * np, 1.0f);
      for (std::uint32_t r = 0; r < mt.eps.rows; ++r)
        for (std::uint32_t b = 0; b < nb; ++b)
          x.eps[std::size_t{r} * np + b] = static_cast<float>(mt.eps.value(r, b));
      x.theta_s = AxisFrame(mt.axis_theta_s);
    } else {
      x.eps_constant.assign(np, 1.0f);
      for (std::uint32_t b = 0; b < nb; ++b)
        x.eps_constant[b] = static_cast<float>(mt.eps.value(0, b));
    }
    if (mt.has_coherent()) {
      x.coherent.assign(std::size_t{mt.axis_coherent.n} * np, 0.0f);
      for (std::uint32_t r = 0; r < mt.axis_coherent.n; ++r)
        for (std::uint32_t b = 0; b < nb; ++b)
          x.coherent[std::size_t{r} * np + b] = static_cast<float>(mt.coherent.value(r, b));
      x.coherent_theta_i = AxisFrame(mt.axis_coherent);
    }
    mat_.push_back(std::move(x));
  }
  // Coherent glint (padding lanes: no sun, never saturated).
  sun_at_sensor_.assign(np, 0.0f);
  coherent_saturation_.assign(np, std::numeric_limits<float>::infinity());
  const bool any_coherent = std::any_of(table.materials.begin(), table.materials.end(),
                                        [](const MaterialTable& m) { return m.has_coherent(); });
  if (any_coherent) {
    for (std::uint32_t b = 0; b < nb; ++b) {
      sun_at_sensor_[b] = static_cast<float>(table.coherent.sun_at_sensor.value(0, b));
      coherent_saturation_[b] = sat_[b] - path_[b];
    }
    pixel_radius_rad_ = 0.5 * table.coherent.ifov_rad;
    image_radius_rad_ = table.coherent.image_radius_rad();
  }
  // The emission inversion and the Lambertian delta invert the emission's band radiance: the
  // atmosphere-weighted table when the file has one (correction_table.h), else the band Planck.
  const BrightnessTable& bt = table.has_emission_bt() ? table.emission_bt : table.bt;
  bt_ = expand_brightness(bt, nb, np);
  if (table.has_emission_bt()) plain_ = expand_brightness(table.bt, nb, np);
  if (path_kind_ != KernelPath::kPortable) {
    // Per band, the pair (T_j, T_j+1) at every node j, (T_last, T_last) at its last node.
    bt_pairs_K_.assign(2 * bt.values.size(), 0.0f);
    for (std::uint32_t b = 0; b < nb; ++b)
      for (std::uint32_t j = 0; j < bt.count[b]; ++j) {
        const std::size_t i = std::size_t{bt.offset[b]} + j;
        bt_pairs_K_[2 * i] = bt_.nodes_K[i];
        bt_pairs_K_[2 * i + 1] = bt_.nodes_K[j + 1 < bt.count[b] ? i + 1 : i];
      }
  }
  if (path_kind_ == KernelPath::kX86V3) {
    // The band constants by block of 8 (padding lanes: the padded arrays' benign values).
    blocks_.resize(np / kBlock);
    for (std::uint32_t i = 0; i < np / kBlock; ++i) {
      detail::BandBlock& c = blocks_[i];
      for (std::uint32_t j = 0; j < kBlock; ++j) {
        const std::uint32_t b = i * kBlock + j;
        c.path[j] = path_[b];
        c.inv_tau[j] = inv_tau_[b];
        c.tau[j] = tau_[b];
        c.down[j] = down_[b];
        c.sun[j] = sun_[b];
        c.sat[j] = sat_[b];
        c.first_pos[j] = bt_.first[b] << bt_.shift;
        c.last_pos[j] = bt_.last[b] << bt_.shift;
        c.last[j] = bt_.last[b];
        c.offset[j] = bt_.offset[b];
      }
    }
  }
}

namespace {

// c_k(theta_i, p, q), k < RP (RP = the padded rank), tricubic over 4 x 4 x 4 nodes of the
// padded basis. The 4 q-nodes of a (theta_i, p) pair are 4 consecutive rows of it.
// L_S = 2^y - floor for one block, converted to float, then clamped at 0 (convert, then select:
// a conversion on one branch only would not be if-converted). Its own function with restrict
// pointers: in the middle of the solar block the compiler cannot see that the narrowing store
// does not alias the accumulators, and leaves the loop scalar.
[[gnu::always_inline]] inline void solar_from_log2(const double* __restrict y, double floor,
                                                   float* __restrict ls) {
  for (std::uint32_t j = 0; j < 8; ++j) {
    const float v = static_cast<float>(exp2_clamped(y[j]) - floor);
    ls[j] = v > 0.0f ? v : 0.0f;
  }
}

// One block of w0 r0 + w1 r1 + w2 r2 + w3 r3 (float32). Restrict pointers, for the
// same reason as solar_from_log2.
[[gnu::always_inline]] inline void lagrange4(const float* __restrict r0, const float* __restrict r1,
                                             const float* __restrict r2, const float* __restrict r3,
                                             float w0, float w1, float w2, float w3,
                                             float* __restrict out) {
  for (std::uint32_t j = 0; j < 8; ++j)
    out[j] = ((w0 * r0[j] + w1 * r1[j]) + w2 * r2[j]) + w3 * r3[j];
}

template <std::uint32_t RP>
inline void interpolate_coefficients(const std::int32_t* basis, const Stencil& s0,
                                     const Stencil& s1, const Stencil& s2, std::uint32_t n1,
                                     std::uint32_t n2, double* c_out) {
  // Per (theta_i, p) node pair: its q-rows summed with the q weights, then times the pair's
  // weight w_a w_b into one accumulator per parity of the pair: no partial sums through memory
  // (a store-forwarding stall when the compiler stores them at one vector width and reloads them
  // at another), and a dependent chain half as long as with a single running sum.
  double c[2][RP] = {};
  std::uint32_t turn = 0;
  for (std::uint32_t a = 0; a < s0.count; ++a) {
    for (std::uint32_t bb = 0; bb < s1.count; ++bb, turn ^= 1u) {
      const std::int32_t* rows =
          basis + ((std::size_t{s0.first + a} * n1 + (s1.first + bb)) * n2 + s2.first) * RP;
      const double wab = s0.w[a] * s1.w[bb];
      double t[RP] = {};
      for (std::uint32_t d = 0; d < s2.count; ++d) {
        const double w = s2.w[d];
        for (std::uint32_t k = 0; k < RP; ++k)
          t[k] += w * static_cast<double>(rows[std::size_t{d} * RP + k]);
      }
      for (std::uint32_t k = 0; k < RP; ++k) c[turn][k] += wab * t[k];
    }
  }
  for (std::uint32_t k = 0; k < RP; ++k) c_out[k] = c[0][k] + c[1][k];
}

}  // namespace

float Corrector::brightness_temperature(std::uint32_t band, float radiance, bool* outside) const {
  bool out = true;
  float t = kNaN;
  if (band < bands_) {
    const BrightnessNodes& plain = plain_bt();
    const detail::PortableLanes::Pixel k{
        plain.nodes_K.data(), plain.shift, (1u << plain.shift) - 1u, plain.frac_scale, 0.0f, 0.0f};
    const detail::PortableLanes::Bands c = detail::PortableLanes::brightness_band(
        plain.first[band], plain.last[band], plain.offset[band], plain.shift);
    const detail::BtPosition<detail::PortableLanes> p =
        detail::bt_position<detail::PortableLanes>(c, k, radiance);
    t = detail::bt_interpolate<detail::PortableLanes>(detail::PortableLanes::gather_pairs(k, p), p);
    out = !p.inside;
  }
  if (outside != nullptr) *outside = out;
  return t;
}

namespace detail {

void solar_table_portable(const SolarArgs& x, const Stencil& s0, const Stencil& s1,
                          const Stencil& s2, float* ls) {
  alignas(32) std::array<double, kMaxRank> c{};
  switch (x.rank_padded) {  // the rank fixed at compile time: the sums stay in registers
    case 4: interpolate_coefficients<4>(x.basis, s0, s1, s2, x.n1, x.n2, c.data()); break;
    case 8: interpolate_coefficients<8>(x.basis, s0, s1, s2, x.n1, x.n2, c.data()); break;
    case 12: interpolate_coefficients<12>(x.basis, s0, s1, s2, x.n1, x.n2, c.data()); break;
    default: interpolate_coefficients<16>(x.basis, s0, s1, s2, x.n1, x.n2, c.data()); break;
  }
  const std::uint32_t rank = x.rank, np = x.padded_bands;
  for (std::uint32_t k = 0; k < rank; ++k) c[k] *= x.basis_scale[k];
  if (solar_below_floor(x, c.data())) {
    std::fill(ls, ls + x.padded_bands, 0.0f);
    return;
  }
  // Per band: y_b = offset_b + sum_k c_k V_k(b) (double: y reaches ~20 and L_S must be right to
  // ~1e-7 relative, beyond float32), then L_S = 2^y - floor, clamped at 0, to float.
  const double floor = x.floor;
  const double* w = x.weight;
  const double* off = x.offset;
  for (std::uint32_t b0 = 0; b0 < np; b0 += kBlock) {
    double acc[kBlock];
    for (std::uint32_t j = 0; j < kBlock; ++j) acc[j] = off[b0 + j];
    for (std::uint32_t k = 0; k < rank; ++k) {
      const double ck = c[k];
      const double* wk = w + std::size_t{k} * np + b0;
      for (std::uint32_t j = 0; j < kBlock; ++j) acc[j] += ck * wk[j];
    }
    // exp2_approx's guard |y| <= 1000 only where the constructor could not prove it
    // (fast_math.h: with the clamp in the same loop the loop would not vectorize).
    if (x.needs_exp2_clamp)
      for (std::uint32_t j = 0; j < kBlock; ++j) acc[j] = exp2_clamp(acc[j]);
    solar_from_log2(acc, floor, ls + b0);
  }
}

void emissivity_table_portable(const Lagrange4Rows& s, std::uint32_t np, float* eps) {
  for (std::uint32_t b0 = 0; b0 < np; b0 += kBlock)
    lagrange4(s.row[0] + b0, s.row[1] + b0, s.row[2] + b0, s.row[3] + b0, s.w[0], s.w[1], s.w[2],
              s.w[3], eps + b0);
}

}  // namespace detail

// L_S for all padded bands into ls[padded_].
void Corrector::solar_block(const PixelGeometry& g, std::uint32_t material, float* ls) const {
  const MaterialTable& mt = table_.materials[material];
  const Expanded& x = mat_[material];
  const std::uint32_t np = padded_;
  if (g.sun_below_horizon || mt.solar == SolarKind::kNone) {
    for (std::uint32_t b = 0; b < np; ++b) ls[b] = 0.0f;
    return;
  }
  if (mt.solar == SolarKind::kLambertian) {
    const float c = static_cast<float>(g.cos_theta_i);
    for (std::uint32_t b0 = 0; b0 < np; b0 += kBlock)
      for (std::uint32_t j = 0; j < kBlock; ++j) ls[b0 + j] = x.lambertian[b0 + j] * c;
    return;
  }
  const Stencil s0 = axis_stencil(x.theta_i, g.theta_i_rad);
  const Stencil s1 = axis_stencil(x.p, g.p());
  const Stencil s2 = axis_stencil(x.q, g.q());
  const detail::SolarArgs args{x.basis.data(),       x.rank,
                               x.rank_padded,        mt.axis_p.n,
                               mt.axis_q.n,          np,
                               x.basis_scale.data(), x.weight.data(),
                               x.offset.data(),      mt.floor_radiance,
                               x.needs_exp2_clamp,   x.floor_c.data(),
                               x.weight_max.data(),  x.floor_slack};
#if defined(BRDF_KERNEL_HAS_X86_V3)
  if (path_kind_ == KernelPath::kX86V4) return detail::solar_table_x86_v4(args, s0, s1, s2, ls);
  if (path_kind_ == KernelPath::kX86V3) return detail::solar_table_x86_v3(args, s0, s1, s2, ls);
#endif
  detail::solar_table_portable(args, s0, s1, s2, ls);
}

// eps_b = 1 - rho_H,b(theta_s) for all padded bands into eps[padded_] (cubic Lagrange in
// float32 over the expanded nodes).
void Corrector::emissivity_block(const PixelGeometry& g, std::uint32_t material, float* eps) const {
  const MaterialTable& mt = table_.materials[material];
  const Expanded& x = mat_[material];
  const std::uint32_t np = padded_;
  if (mt.emissivity == EmissivityKind::kConstant) {
    std::memcpy(eps, x.eps_constant.data(), std::size_t{np} * sizeof(float));
    return;
  }
  const detail::Lagrange4Rows s =
      detail::lagrange4_rows(x.eps.data(), np, axis_stencil(x.theta_s, g.theta_s_rad));
#if defined(BRDF_KERNEL_HAS_X86_V3)
  if (path_kind_ != KernelPath::kPortable) return detail::emissivity_table_x86_v3(s, np, eps);
#endif
  detail::emissivity_table_portable(s, np, eps);
}

void Corrector::solar_radiance(const PixelGeometry& g, std::uint32_t material,
                               std::span<float> out) const {
  if (material >= table_.materials.size())
    throw std::out_of_range("Corrector::solar_radiance: material");
  alignas(64) std::array<float, kMaxBands> ls;
  solar_block(g, material, ls.data());
  for (std::uint32_t b = 0; b < bands_ && b < out.size(); ++b) out[b] = ls[b];
}

void Corrector::emissivity(const PixelGeometry& g, std::uint32_t material,
                           std::span<float> out) const {
  if (material >= table_.materials.size())
    throw std::out_of_range("Corrector::emissivity: material");
  alignas(64) std::array<float, kMaxBands> eps;
  emissivity_block(g, material, eps.data());
  for (std::uint32_t b = 0; b < bands_ && b < out.size(); ++b) out[b] = eps[b];
}

namespace detail {

namespace {

// The inversion of one block of kBlock bands starting at b0: the formula of inversion.h on one
// band at a time, in a loop of constant trip count that the compiler vectorizes (if-converted:
// every lane is branch-free). Lanes j >= live are padding: computed, but add no flag.
// Radiances lp[0 .. kBlock); outputs to the first `live` values of oe, ot, og, od (through
// scratch, so that the block's stores cannot alias its inputs). Returns the live lanes' flags.
[[gnu::always_inline]] inline std::uint32_t invert_block(const InversionArgs& a,
                                                         const PortableLanes::Pixel& k,
                                                         std::uint32_t b0, std::uint32_t live,
                                                         const float* lp, float* oe, float* ot,
                                                         float* og, float* od) {
  alignas(32) float e_out[kBlock], t_out_k[kBlock], g_out[kBlock], d_out[kBlock];
  alignas(32) std::uint32_t lane_flags[kBlock];
  for (std::uint32_t j = 0; j < kBlock; ++j) {
    const std::uint32_t b = b0 + j;
    lane_flags[j] = 0;
    const LaneOutputs<PortableLanes> r = invert_lanes<PortableLanes>(
        PortableLanes::band(a, b), k, a.ls[b], a.eps[b], lp[j], j < live, &lane_flags[j]);
    e_out[j] = r.emission;
    t_out_k[j] = r.temperature_K;
    g_out[j] = r.glint;
    d_out[j] = r.lambertian_delta_K;
  }
  std::uint32_t flags = 0;
  for (std::uint32_t j = 0; j < kBlock; ++j) flags |= lane_flags[j];
  for (std::uint32_t j = 0; j < live; ++j) {
    oe[j] = e_out[j];
    ot[j] = t_out_k[j];
    og[j] = g_out[j];
    od[j] = d_out[j];
  }
  return flags;
}

}  // namespace

std::uint32_t invert_bands_portable(const InversionArgs& a, const float* rad, std::uint32_t nb,
                                    const InversionOutputs& out) {
  const PortableLanes::Pixel k = PortableLanes::pixel(a);
  std::uint32_t flags = 0;
  // Whole blocks read the radiances in place; the last partial block reads them padded with 0.
  const std::uint32_t whole = nb / kBlock * kBlock;
  for (std::uint32_t b0 = 0; b0 < whole; b0 += kBlock)
    flags |= invert_block(a, k, b0, kBlock, rad + b0, out.emission + b0, out.temperature_K + b0,
                          out.glint + b0, out.lambertian_delta_K + b0);
  if (whole < nb) {
    alignas(32) float lp[kBlock] = {};
    for (std::uint32_t j = 0; j < nb - whole; ++j) lp[j] = rad[whole + j];
    flags |=
        invert_block(a, k, whole, nb - whole, lp, out.emission + whole, out.temperature_K + whole,
                     out.glint + whole, out.lambertian_delta_K + whole);
  }
  return flags;
}

}  // namespace detail

// The predicted at-sensor coherent signal tau_b L_sun,b C_b(theta_i) x overlap / pixel solid
// angle (coherent_glint.h) against the band's saturation less its path radiance: a band where
// it is reached is saturated, whatever was recorded.
std::uint32_t Corrector::coherent_glint(const PixelGeometry& g, const Expanded& x,
                                        const float* radiance, float* radiance_out) const {
  const double angle = mirror_angle_rad(g.cos_theta_i, g.sin_theta_i, g.cos_theta_s, g.vx, g.vy);
  const double fraction = coherent_glint_fraction(angle, pixel_radius_rad_, image_radius_rad_);
  if (!(fraction > 0)) return 0;
  const std::uint32_t np = padded_, nb = bands_;
  alignas(64) std::array<float, kMaxBands> c;
  const detail::Lagrange4Rows s = detail::lagrange4_rows(
      x.coherent.data(), np, axis_stencil(x.coherent_theta_i, g.theta_i_rad));
  detail::emissivity_table_portable(s, np, c.data());  // the same 4-point Lagrange sum
  const float f = static_cast<float>(fraction);
  for (std::uint32_t b = 0; b < nb; ++b) {
    const float predicted = sun_at_sensor_[b] * c[b] * f;
    radiance_out[b] =
        predicted >= coherent_saturation_[b] ? std::numeric_limits<float>::max() : radiance[b];
  }
  return kFlagCoherentGlint;
}

std::uint32_t Corrector::correct_pixel(std::span<const float> rad, const PixelInputs& in,
                                       const PixelOutputs& out) const {
  const std::uint32_t nb = bands_;
  const PixelGeometry& g = in.geometry;
  const std::uint32_t material = in.material;
  if (rad.size() < nb || !spans_ok(out, nb)) return in.preset_flags | kFlagInvalidInput;
  if (material == kNoMaterial) {
    fill_nan(out, nb);
    return in.preset_flags | kFlagNoMaterial;
  }
  if (material >= table_.materials.size()) {
    fill_nan(out, nb);
    return in.preset_flags | kFlagInvalidInput;
  }
  if (g.view_below_horizon) {
    fill_nan(out, nb);
    return in.preset_flags | kFlagViewBelowHorizon;
  }
  std::uint32_t flags = in.preset_flags;
  if (in.sun_blocked) flags |= kFlagTerrainShadow;
  const double tol = kAxisTolerance;
  const double si = table_.theta_i_hi - table_.theta_i_lo,
               ss = table_.theta_s_hi - table_.theta_s_lo;
  // theta_i enters only the solar lookup: no domain test for it when that lookup is skipped.
  if (g.sun_below_horizon) {
    flags |= kFlagSunBelowHorizon;
  } else if (!in.sun_blocked && !(g.theta_i_rad >= table_.theta_i_lo - tol * si - 1e-12 &&
                                  g.theta_i_rad <= table_.theta_i_hi + tol * si + 1e-12)) {
    flags |= kFlagOutsideDomain;
  }
  if (!(g.theta_s_rad >= table_.theta_s_lo - tol * ss - 1e-12 &&
        g.theta_s_rad <= table_.theta_s_hi + tol * ss + 1e-12))
    flags |= kFlagOutsideDomain;

  // Scratch on the stack (no allocation), padded to whole blocks: the solar term and the
  // emissivity per band.
  alignas(64) std::array<float, kMaxBands> ls, eps;
  if (in.sun_blocked)
    std::fill(ls.begin(), ls.begin() + padded_, 0.0f);
  else
    solar_block(g, material, ls.data());
  emissivity_block(g, material, eps.data());

  // The Lambertian comparison's solar term follows the same sun: none when it is hidden.
  const float cos_i =
      g.sun_below_horizon || in.sun_blocked ? 0.0f : static_cast<float>(g.cos_theta_i);
  const detail::InversionArgs args{path_.data(),
                                   inv_tau_.data(),
                                   tau_.data(),
                                   down_.data(),
                                   sun_.data(),
                                   sat_.data(),
                                   ls.data(),
                                   eps.data(),
                                   bt_.first.data(),
                                   bt_.last.data(),
                                   bt_.offset.data(),
                                   bt_.nodes_K.data(),
                                   blocks_.data(),
                                   bt_pairs_K_.data(),
                                   bt_.shift,
                                   bt_.frac_scale,
                                   static_cast<float>(kInvPi) * cos_i,
                                   static_cast<float>(table_.glint_threshold)};
  const detail::InversionOutputs outs{out.emission.data(), out.temperature_K.data(),
                                      out.glint.data(), out.lambertian_delta_K.data()};
  // The sun's mirror image (materials with a coherent part only; none when the sun is hidden).
  const float* radiance = rad.data();
  alignas(64) std::array<float, kMaxBands> glint_radiance;
  const Expanded& xm = mat_[material];
  if (!xm.coherent.empty() && !in.sun_blocked && !g.sun_below_horizon) {
    const std::uint32_t cf = coherent_glint(g, xm, radiance, glint_radiance.data());
    if (cf != 0) {
      flags |= cf;
      radiance = glint_radiance.data();
    }
  }
#if defined(BRDF_KERNEL_HAS_X86_V3)
  if (path_kind_ == KernelPath::kX86V4)
    return flags | detail::invert_bands_x86_v4(args, radiance, nb, outs);
  if (path_kind_ == KernelPath::kX86V3)
    return flags | detail::invert_bands_x86_v3(args, radiance, nb, outs);
#endif
  flags |= detail::invert_bands_portable(args, radiance, nb, outs);
  return flags;
}

}  // namespace brdf::rt
