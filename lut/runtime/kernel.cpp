#include "lut/runtime/kernel.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "lut/runtime/fast_math.h"

namespace brdf::rt {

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

PixelGeometry prepare_geometry(const double wi_in[3], const double ws_in[3]) {
  PixelGeometry g;
  const double ni = std::hypot(wi_in[0], wi_in[1], wi_in[2]);
  const double ns = std::hypot(ws_in[0], ws_in[1], ws_in[2]);
  // Guard: a zero or non-finite direction has no geometry; treat as "below the horizon" so the
  // pixel is flagged instead of producing numbers.
  if (!(ni > 0) || !(ns > 0) || !std::isfinite(ni) || !std::isfinite(ns)) {
    g.sun_below_horizon = true;
    g.view_below_horizon = true;
    return g;
  }
  const double wi[3] = {wi_in[0] / ni, wi_in[1] / ni, wi_in[2] / ni};
  const double ws[3] = {ws_in[0] / ns, ws_in[1] / ns, ws_in[2] / ns};
  const double si = std::hypot(wi[0], wi[1]);
  g.cos_theta_i = wi[2];
  g.sin_theta_i = si;
  g.theta_i_rad = std::atan2(si, wi[2]);
  g.cos_theta_s = ws[2];
  g.theta_s_rad = std::atan2(std::hypot(ws[0], ws[1]), ws[2]);
  g.sun_below_horizon = !(wi[2] > 0);
  g.view_below_horizon = !(ws[2] > 0);
  // Rotate the view's surface projection into the frame where the sun's azimuth is 0.
  double ex = 1.0, ey = 0.0;
  if (si > 0) {
    ex = wi[0] / si;
    ey = wi[1] / si;
  }
  g.vx = ws[0] * ex + ws[1] * ey;
  g.vy = std::abs(ws[1] * ex - ws[0] * ey);
  return g;
}

PixelGeometry geometry_from_angles_deg(double theta_i_deg, double theta_s_deg, double dphi_deg) {
  const double ti = theta_i_deg * kDegToRad, ts = theta_s_deg * kDegToRad, dp = dphi_deg * kDegToRad;
  const double wi[3] = {std::sin(ti), 0.0, std::cos(ti)};
  const double ws[3] = {std::sin(ts) * std::cos(dp), std::sin(ts) * std::sin(dp), std::cos(ts)};
  return prepare_geometry(wi, ws);
}

Corrector::Corrector(const CorrectionTable& table)
    : table_(table), bands_(table.bands()), padded_((table.bands() + kBlock - 1) / kBlock * kBlock) {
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
      const std::uint32_t rank = mt.basis.cols;
      for (std::uint32_t k = 0; k < rank; ++k) x.basis_scale.push_back(mt.basis.scale(k));
      x.weight.assign(std::size_t{rank} * np, 0.0);
      x.offset.assign(np, 0.0);
      for (std::uint32_t b = 0; b < nb; ++b) {
        x.offset[b] = mt.offset.value(0, b);
        for (std::uint32_t k = 0; k < rank; ++k) x.weight[std::size_t{k} * np + b] = mt.weights.value(k, b);
      }
      // Bound of |y_b| over every interpolated geometry: the tricubic weights' absolute sum is at
      // most 1.63^3 < 8 (the Lebesgue constant of 4 equispaced nodes, end cells), so
      // |c_k| <= 8 max_node |basis_k|. Within 1000 for every band: exp2_approx's clamp cannot act.
      std::vector<double> cmax(rank, 0.0);
      for (std::size_t i = 0; i < mt.basis.raw.size(); ++i)
        cmax[i % rank] = std::max(cmax[i % rank], std::abs(static_cast<double>(mt.basis.raw[i])) * x.basis_scale[i % rank]);
      for (std::uint32_t b = 0; b < nb; ++b) {
        double y = std::abs(x.offset[b]);
        for (std::uint32_t k = 0; k < rank; ++k) y += 8.0 * cmax[k] * std::abs(x.weight[std::size_t{k} * np + b]);
        if (!(y <= 1000.0)) x.needs_exp2_clamp = true;
      }
    }
    if (mt.solar == SolarKind::kLambertian) {
      x.lambertian.assign(np, 0.0f);
      for (std::uint32_t b = 0; b < nb; ++b) x.lambertian[b] = static_cast<float>(mt.lambertian.value(0, b));
    }
    x.eps.assign(std::size_t{mt.eps.rows} * np, 1.0);
    for (std::uint32_t r = 0; r < mt.eps.rows; ++r)
      for (std::uint32_t b = 0; b < nb; ++b) x.eps[std::size_t{r} * np + b] = mt.eps.value(r, b);
    mat_.push_back(std::move(x));
  }
  const BrightnessTable& bt = table.bt;
  bt_shift_ = bt.segment_shift;
  bt_frac_scale_ = std::ldexp(1.0, -static_cast<int>(bt.segment_shift));
  for (std::uint32_t b = 0; b < nb; ++b) bt_.push_back({bt.first[b], bt.count[b] - 1, bt.values.data() + bt.offset[b]});
}

// Linear interpolation in radiance within the segment of L's bit pattern (correction_table.h).
// Guard: non-positive, NaN, infinite or subnormal radiances and radiances beyond the table are
// "outside" (NaN); the last node itself is inside. Negative radiances have the sign bit set,
// so their segment index is far above any table's (and 0 or subnormals far below, since
// first >= 1 for a table of normal radiances); unsigned wrap-around of seg - first puts every
// segment below the table above it too: one comparison decides.
inline float Corrector::bt_lookup(const BtBand& t, float radiance, bool* outside) const {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(radiance);
  const std::uint32_t j = (bits >> bt_shift_) - t.first;
  const std::uint32_t rem = bits & ((1u << bt_shift_) - 1u);
  const bool inside = j < t.last || (j == t.last && rem == 0);
  *outside = !inside;
  if (!inside) return kNaN;
  // The last node is the end of the segment before it (fraction 1: t0 + (t1 - t0) is exact).
  const bool at_last = j == t.last;
  const std::uint32_t j0 = at_last ? j - 1 : j;
  const double frac = at_last ? 1.0 : static_cast<double>(rem) * bt_frac_scale_;
  const double t0 = static_cast<double>(t.values[j0]);
  const double t1 = static_cast<double>(t.values[j0 + 1]);
  return static_cast<float>((t0 + frac * (t1 - t0)) * (1.0 / 65536.0));
}

float Corrector::brightness_temperature(std::uint32_t band, float radiance, bool* outside) const {
  bool out = true;
  const float t = band < bands_ ? bt_lookup(bt_[band], radiance, &out) : kNaN;
  if (outside != nullptr) *outside = out;
  return t;
}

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
  // Per pixel: the K coefficients c_k at (theta_i, p, q), tricubic over 4 x 4 x 4 nodes. The
  // 4 q-nodes of a (theta_i, p) pair are 4 consecutive rows of the basis.
  const Stencil s0 = axis_stencil(mt.axis_theta_i, g.theta_i_rad);
  const Stencil s1 = axis_stencil(mt.axis_p, g.p());
  const Stencil s2 = axis_stencil(mt.axis_q, g.q());
  const std::uint32_t rank = mt.basis.cols;
  const std::uint32_t n1 = mt.axis_p.n, n2 = mt.axis_q.n;
  std::array<double, kMaxRank> c{};
  for (std::uint32_t a = 0; a < s0.count; ++a) {
    for (std::uint32_t bb = 0; bb < s1.count; ++bb) {
      const double wab = s0.w[a] * s1.w[bb];
      const std::size_t row0 = (std::size_t{s0.first + a} * n1 + (s1.first + bb)) * n2 + s2.first;
      for (std::uint32_t d = 0; d < s2.count; ++d) {
        const double w = wab * s2.w[d];
        const std::int32_t* row = mt.basis.raw.data() + (row0 + d) * rank;
        for (std::uint32_t k = 0; k < rank; ++k) c[k] += w * static_cast<double>(row[k]);
      }
    }
  }
  for (std::uint32_t k = 0; k < rank; ++k) c[k] *= x.basis_scale[k];
  // Per band: y_b = offset_b + sum_k c_k V_k(b) (double: y reaches ~20 and L_S must be right to
  // ~1e-7 relative, beyond float32), then L_S = 2^y - floor, clamped at 0, to float.
  const double floor = mt.floor_radiance;
  const double* w = x.weight.data();
  const double* off = x.offset.data();
  for (std::uint32_t b0 = 0; b0 < np; b0 += kBlock) {
    double acc[kBlock];
    for (std::uint32_t j = 0; j < kBlock; ++j) acc[j] = 0.0;
    for (std::uint32_t k = 0; k < rank; ++k) {
      const double ck = c[k];
      const double* wk = w + std::size_t{k} * np + b0;
      for (std::uint32_t j = 0; j < kBlock; ++j) acc[j] += ck * wk[j];
    }
    for (std::uint32_t j = 0; j < kBlock; ++j) acc[j] += off[b0 + j];
    // exp2_approx's guard |y| <= 1000 only where the constructor could not prove it
    // (fast_math.h: with the clamp in the same loop the loop would not vectorize).
    if (x.needs_exp2_clamp)
      for (std::uint32_t j = 0; j < kBlock; ++j) acc[j] = exp2_clamp(acc[j]);
    for (std::uint32_t j = 0; j < kBlock; ++j) acc[j] = exp2_clamped(acc[j]) - floor;
    // Convert, then select (a conversion on one branch only would not be if-converted).
    for (std::uint32_t j = 0; j < kBlock; ++j) {
      const float v = static_cast<float>(acc[j]);
      ls[b0 + j] = v > 0.0f ? v : 0.0f;
    }
  }
}

// eps_b = 1 - rho_H,b(theta_s) for all padded bands into eps[padded_] (cubic Lagrange in
// double over the expanded nodes, then float).
void Corrector::emissivity_block(const PixelGeometry& g, std::uint32_t material, float* eps) const {
  const MaterialTable& mt = table_.materials[material];
  const Expanded& x = mat_[material];
  const std::uint32_t np = padded_;
  if (mt.emissivity == EmissivityKind::kConstant) {
    for (std::uint32_t b0 = 0; b0 < np; b0 += kBlock)
      for (std::uint32_t j = 0; j < kBlock; ++j) eps[b0 + j] = static_cast<float>(x.eps[b0 + j]);
    return;
  }
  const Stencil s = axis_stencil(mt.axis_theta_s, g.theta_s_rad);
  // Unused stencil slots have weight 0 and repeat the first row (always readable).
  const double* const base = x.eps.data();
  const std::uint32_t f = s.first;
  const double* const r0 = base + std::size_t{f} * np;
  const double* const r1 = base + std::size_t{f + 1} * np;
  const double* const r2 = base + std::size_t{s.count > 2 ? f + 2 : f} * np;
  const double* const r3 = base + std::size_t{s.count > 3 ? f + 3 : f} * np;
  const double w0 = s.w[0], w1 = s.w[1], w2 = s.count > 2 ? s.w[2] : 0.0, w3 = s.count > 3 ? s.w[3] : 0.0;
  for (std::uint32_t b0 = 0; b0 < np; b0 += kBlock) {
    double e[kBlock];
    for (std::uint32_t j = 0; j < kBlock; ++j) {
      const std::uint32_t b = b0 + j;
      e[j] = ((w0 * r0[b] + w1 * r1[b]) + w2 * r2[b]) + w3 * r3[b];
    }
    for (std::uint32_t j = 0; j < kBlock; ++j) eps[b0 + j] = static_cast<float>(e[j]);
  }
}

void Corrector::solar_radiance(const PixelGeometry& g, std::uint32_t material, std::span<float> out) const {
  if (material >= table_.materials.size()) throw std::out_of_range("Corrector::solar_radiance: material");
  alignas(64) std::array<float, kMaxBands> ls;
  solar_block(g, material, ls.data());
  for (std::uint32_t b = 0; b < bands_ && b < out.size(); ++b) out[b] = ls[b];
}

void Corrector::emissivity(const PixelGeometry& g, std::uint32_t material, std::span<float> out) const {
  if (material >= table_.materials.size()) throw std::out_of_range("Corrector::emissivity: material");
  alignas(64) std::array<float, kMaxBands> eps;
  emissivity_block(g, material, eps.data());
  for (std::uint32_t b = 0; b < bands_ && b < out.size(); ++b) out[b] = eps[b];
}

std::uint32_t Corrector::correct_pixel(std::span<const float> rad, const PixelGeometry& g,
                                       std::uint32_t material, const PixelOutputs& out) const {
  const std::uint32_t nb = bands_, np = padded_;
  if (rad.size() < nb || !spans_ok(out, nb)) return kFlagInvalidInput;
  if (material >= table_.materials.size()) {
    fill_nan(out, nb);
    return kFlagInvalidInput;
  }
  if (g.view_below_horizon) {
    fill_nan(out, nb);
    return kFlagViewBelowHorizon;
  }
  std::uint32_t flags = 0;
  const double tol = kAxisTolerance;
  const double si = table_.theta_i_hi - table_.theta_i_lo, ss = table_.theta_s_hi - table_.theta_s_lo;
  if (g.sun_below_horizon) {
    flags |= kFlagSunBelowHorizon;
  } else if (!(g.theta_i_rad >= table_.theta_i_lo - tol * si - 1e-12 &&
               g.theta_i_rad <= table_.theta_i_hi + tol * si + 1e-12)) {
    flags |= kFlagOutsideDomain;
  }
  if (!(g.theta_s_rad >= table_.theta_s_lo - tol * ss - 1e-12 &&
        g.theta_s_rad <= table_.theta_s_hi + tol * ss + 1e-12))
    flags |= kFlagOutsideDomain;

  // Scratch on the stack (no allocation), padded to whole blocks: the solar term and the
  // emissivity per band, the radiance padded with 0, then the inversion.
  alignas(64) std::array<float, kMaxBands> ls, eps, lp, em, lb, lbl, gl;
  solar_block(g, material, ls.data());
  emissivity_block(g, material, eps.data());
  for (std::uint32_t b = 0; b < nb; ++b) lp[b] = rad[b];
  for (std::uint32_t b = nb; b < np; ++b) lp[b] = 0.0f;

  const float cos_i = g.sun_below_horizon ? 0.0f : static_cast<float>(g.cos_theta_i);
  const float lamb_scale = static_cast<float>(kInvPi) * cos_i;
  const float glint_threshold = static_cast<float>(table_.glint_threshold);
  // Pass 1: the arithmetic of the inversion (float32), branch-free over whole blocks.
  for (std::uint32_t b0 = 0; b0 < np; b0 += kBlock) {
    for (std::uint32_t j = 0; j < kBlock; ++j) {
      const std::uint32_t b = b0 + j;
      const float e = eps[b];
      const float inv_e = 1.0f / e;
      const float rho = 1.0f - e;
      const float lq = (lp[b] - path_[b]) * inv_tau_[b];
      // eq 3 inverted: L_e = L_p' - L_S - rho_H L_down
      const float le = lq - ls[b] - rho * down_[b];
      em[b] = le;
      lb[b] = le * inv_e;
      // Lambertian treatment with the same rho_H: L_S,lamb = E_sun cos(theta_i) rho_H / pi.
      lbl[b] = lb[b] + (ls[b] - sun_[b] * lamb_scale * rho) * inv_e;
      gl[b] = tau_[b] * ls[b] / lp[b];  // L_p = 0: fixed in pass 2 (no conditional division)
    }
  }
  // Pass 2: validity and the brightness-table lookups (scalar: gathers). A saturated or
  // invalid band contributes no glint (its fraction is not known).
  float* const oe = out.emission.data();
  float* const ot = out.temperature_K.data();
  float* const og = out.glint.data();
  float* const od = out.lambertian_delta_K.data();
  constexpr float kInf = std::numeric_limits<float>::infinity();
  for (std::uint32_t b = 0; b < nb; ++b) {
    const float l = lp[b];
    if (!(l >= 0.0f) || !(l < kInf) || l >= sat_[b]) {
      flags |= (l >= sat_[b] && l < kInf) ? kFlagSaturated : kFlagInvalidInput;
      oe[b] = ot[b] = og[b] = od[b] = kNaN;
      continue;
    }
    // Guard: the glint fraction of a zero radiance is 0, not 0/0.
    const float g_frac = l > 0.0f ? gl[b] : 0.0f;
    if (g_frac > glint_threshold) flags |= kFlagGlint;
    bool t_out = true, l_out = true;
    float t = kNaN;
    if (!(em[b] > 0.0f) || !(eps[b] > 0.0f)) {
      flags |= kFlagNonPhysical;
    } else {
      t = bt_lookup(bt_[b], lb[b], &t_out);
      if (t_out) flags |= kFlagTemperatureRange;
    }
    const float t_lamb = bt_lookup(bt_[b], lbl[b], &l_out);
    if (l_out) flags |= kFlagLambertianRange;
    oe[b] = em[b];
    ot[b] = t;
    og[b] = g_frac;
    od[b] = t_lamb - t;
  }
  return flags;
}

}  // namespace brdf::rt
