#include "lut/runtime/kernel.h"

#include <array>
#include <bit>
#include <cmath>
#include <limits>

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

Corrector::Corrector(const CorrectionTable& table) : table_(table), bands_(table.bands()) {
  const ScaledColumns& a = table.atmosphere;
  for (std::uint32_t b = 0; b < bands_; ++b) {
    const double tau = a.value(b, kColTransmission);
    tau_.push_back(static_cast<float>(tau));
    inv_tau_.push_back(static_cast<float>(1.0 / tau));
    path_.push_back(static_cast<float>(a.value(b, kColPathRadiance)));
    down_.push_back(static_cast<float>(a.value(b, kColDownwelling)));
    sun_.push_back(static_cast<float>(a.value(b, kColSolarIrradiance)));
    sat_.push_back(static_cast<float>(a.value(b, kColSaturation)));
  }
  for (const MaterialTable& mt : table.materials) {
    Expanded x;
    if (mt.solar == SolarKind::kTable) {
      for (std::uint32_t k = 0; k < mt.basis.cols; ++k) x.basis_scale.push_back(mt.basis.scale(k));
      for (std::uint32_t b = 0; b < bands_; ++b) {
        x.offset.push_back(mt.offset.value(0, b));
        x.weight_scale.push_back(mt.weights.scale(b));
      }
    }
    if (mt.solar == SolarKind::kLambertian)
      for (std::uint32_t b = 0; b < bands_; ++b) x.lambertian.push_back(static_cast<float>(mt.lambertian.value(0, b)));
    for (std::uint32_t b = 0; b < bands_; ++b) {
      x.eps_scale.push_back(static_cast<float>(mt.eps.scale(b)));
      x.eps_const.push_back(static_cast<float>(mt.eps.value(0, b)));
    }
    mat_.push_back(std::move(x));
  }
  const BrightnessTable& bt = table.bt;
  bt_shift_ = bt.segment_shift;
  bt_frac_scale_ = std::ldexp(1.0, -static_cast<int>(bt.segment_shift));
  for (std::uint32_t b = 0; b < bands_; ++b)
    bt_.push_back({bt.first[b], bt.first[b] + bt.count[b] - 1, bt.values.data() + bt.offset[b]});
}

// Linear interpolation in radiance within the segment of L's bit pattern (correction_table.h).
// Guard: non-positive, NaN, infinite or subnormal radiances and radiances beyond the table are
// "outside" (NaN); the last node itself is inside.
inline float Corrector::bt_lookup(const BtBand& t, float radiance, bool* outside) const {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(radiance);
  const std::uint32_t seg = bits >> bt_shift_;  // negative radiances have the sign bit: huge
  const std::uint32_t rem = bits & ((1u << bt_shift_) - 1u);
  if (seg >= t.first && seg < t.last_segment) {
    const std::uint32_t j = seg - t.first;
    const double t0 = static_cast<double>(t.values[j]);
    const double t1 = static_cast<double>(t.values[j + 1]);
    *outside = false;
    return static_cast<float>((t0 + static_cast<double>(rem) * bt_frac_scale_ * (t1 - t0)) * (1.0 / 65536.0));
  }
  if (seg == t.last_segment && rem == 0) {
    *outside = false;
    return static_cast<float>(static_cast<double>(t.values[t.last_segment - t.first]) * (1.0 / 65536.0));
  }
  *outside = true;
  return kNaN;
}

float Corrector::brightness_temperature(std::uint32_t band, float radiance, bool* outside) const {
  bool out = true;
  const float t = bt_lookup(bt_[band], radiance, &out);
  if (outside != nullptr) *outside = out;
  return t;
}

void Corrector::solar_radiance(const PixelGeometry& g, std::uint32_t material, std::span<float> out) const {
  const MaterialTable& mt = table_.materials.at(material);
  const Expanded& x = mat_[material];
  const std::uint32_t nb = bands_;
  if (g.sun_below_horizon || mt.solar == SolarKind::kNone) {
    for (std::uint32_t b = 0; b < nb; ++b) out[b] = 0.0f;
    return;
  }
  if (mt.solar == SolarKind::kLambertian) {
    const float c = static_cast<float>(g.cos_theta_i);
    for (std::uint32_t b = 0; b < nb; ++b) out[b] = x.lambertian[b] * c;
    return;
  }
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
  // Per band: a rank-term dot product in the log2 domain, then one 2^y.
  std::array<double, kMaxBands> acc;
  for (std::uint32_t b = 0; b < nb; ++b) acc[b] = 0.0;
  for (std::uint32_t k = 0; k < rank; ++k) {
    const std::int32_t* wk = mt.weights.raw.data() + std::size_t{k} * nb;
    const double ck = c[k];
    for (std::uint32_t b = 0; b < nb; ++b) acc[b] += ck * static_cast<double>(wk[b]);
  }
  const double floor = mt.floor_radiance;
  const double* off = x.offset.data();
  const double* ws = x.weight_scale.data();
  for (std::uint32_t b = 0; b < nb; ++b) {
    const double ls = exp2_approx(off[b] + acc[b] * ws[b]) - floor;
    out[b] = static_cast<float>(ls > 0 ? ls : 0.0);
  }
}

void Corrector::emissivity(const PixelGeometry& g, std::uint32_t material, std::span<float> out) const {
  const MaterialTable& mt = table_.materials.at(material);
  const Expanded& x = mat_[material];
  const std::uint32_t nb = bands_;
  if (mt.emissivity == EmissivityKind::kConstant) {
    for (std::uint32_t b = 0; b < nb; ++b) out[b] = x.eps_const[b];
    return;
  }
  const Stencil s = axis_stencil(mt.axis_theta_s, g.theta_s_rad);
  std::array<float, 4> w{};
  for (std::uint32_t j = 0; j < s.count; ++j) w[j] = static_cast<float>(s.w[j]);
  const std::int32_t* r0 = mt.eps.raw.data() + std::size_t{s.first} * nb;
  for (std::uint32_t b = 0; b < nb; ++b) out[b] = 0.0f;
  for (std::uint32_t j = 0; j < s.count; ++j) {
    const std::int32_t* r = r0 + std::size_t{j} * nb;
    const float wj = w[j];
    for (std::uint32_t b = 0; b < nb; ++b) out[b] += wj * static_cast<float>(r[b]);
  }
  for (std::uint32_t b = 0; b < nb; ++b) out[b] *= x.eps_scale[b];
}

std::uint32_t Corrector::correct_pixel(std::span<const float> rad, const PixelGeometry& g,
                                       std::uint32_t material, const PixelOutputs& out) const {
  const std::uint32_t nb = bands_;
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

  // Scratch (no allocation): solar term and emissivity per band, then the inversion.
  std::array<float, kMaxBands> ls, eps, lb, lb_lamb;
  solar_radiance(g, material, std::span<float>(ls.data(), nb));
  emissivity(g, material, std::span<float>(eps.data(), nb));

  const float cos_i = g.sun_below_horizon ? 0.0f : static_cast<float>(g.cos_theta_i);
  const float lamb_scale = static_cast<float>(kInvPi) * cos_i;
  const float glint_threshold = static_cast<float>(table_.glint_threshold);
  float* const em = out.emission.data();
  float* const gl = out.glint.data();
  // Pass 1: the arithmetic of the inversion, branch-free (vectorizes).
  std::uint32_t any_glint = 0;
  for (std::uint32_t b = 0; b < nb; ++b) {
    const float lp = rad[b];
    const float e = eps[b];
    const float inv_e = 1.0f / e;
    const float rho = 1.0f - e;
    const float lq = (lp - path_[b]) * inv_tau_[b];
    // eq 3 inverted: L_e = L_p' - L_S - rho_H L_down
    const float le = lq - ls[b] - rho * down_[b];
    em[b] = le;
    lb[b] = le * inv_e;
    // Lambertian treatment with the same rho_H: L_S,lamb = E_sun cos(theta_i) rho_H / pi.
    lb_lamb[b] = lb[b] + (ls[b] - sun_[b] * lamb_scale * rho) * inv_e;
    const float g_frac = lp > 0.0f ? tau_[b] * ls[b] / lp : 0.0f;
    gl[b] = g_frac;
    any_glint |= static_cast<std::uint32_t>(g_frac > glint_threshold);
  }
  if (any_glint) flags |= kFlagGlint;
  // Pass 2: table lookups and validity.
  float* const tk = out.temperature_K.data();
  float* const dk = out.lambertian_delta_K.data();
  for (std::uint32_t b = 0; b < nb; ++b) {
    const float lp = rad[b];
    if (!(lp >= 0.0f) || !(lp < std::numeric_limits<float>::infinity()) || lp >= sat_[b]) {
      flags |= (lp >= sat_[b] && lp < std::numeric_limits<float>::infinity()) ? kFlagSaturated : kFlagInvalidInput;
      em[b] = tk[b] = gl[b] = dk[b] = kNaN;
      continue;
    }
    bool t_out = true, l_out = true;
    float t = kNaN;
    if (!(em[b] > 0.0f) || !(eps[b] > 0.0f)) {
      flags |= kFlagNonPhysical;
    } else {
      t = bt_lookup(bt_[b], lb[b], &t_out);
      if (t_out) flags |= kFlagTemperatureRange;
    }
    tk[b] = t;
    const float t_lamb = bt_lookup(bt_[b], lb_lamb[b], &l_out);
    if (l_out) flags |= kFlagLambertianRange;
    dk[b] = t_lamb - t;
  }
  return flags;
}

}  // namespace brdf::rt
