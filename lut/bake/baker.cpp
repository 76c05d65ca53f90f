#include "lut/bake/baker.h"

#include <Eigen/Dense>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <ctime>
#include <filesystem>
#include <iomanip>
#include <map>
#include <ostream>
#include <random>
#include <sstream>

#include "lut/bake/atmosphere.h"
#include "lut/format/crc32.h"
#include "lut/format/lut_file.h"
#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/runtime/fixed_point.h"
#include "lut/runtime/interpolation.h"
#include "lut/runtime/kernel.h"

namespace brdf::bake {

std::string product_tool_version() { return "brdf " BRDF_VERSION; }  // lut/CMakeLists.txt

using phys::InputError;
using phys::kDegToRad;
using phys::kRadToDeg;
using rt::Axis;
using rt::AxisMapping;
using rt::ScaledColumns;

namespace {

constexpr double kShareBt = 0.10, kShareEps = 0.15, kShareInterp = 0.25, kShareRank = 0.15,
                 kShareDrop = 0.20;

std::string num(double v, int prec = 3) {
  std::ostringstream os;
  os.precision(prec);
  os << v;
  return os.str();
}

void logline(const BakeOptions& o, const std::string& s) {
  if (o.log) *o.log << s << std::endl;
}

// Per band sensitivities of the recovered temperature over the object range.
struct Sensitivity {
  std::vector<double> dLdT_min;  // min dL_band/dT (cold end)
  std::vector<double> L_min;     // L_band(T_lo)
  std::vector<double> S;         // max |L_band(T) - L_down| / dL/dT: dT per relative eps error
  std::vector<double> cap;       // L_S above which every sample saturates
};

Sensitivity sensitivities(const Reference& ref) {
  Sensitivity s;
  const double lo = ref.scene().object_T_lo_K, hi = ref.scene().object_T_hi_K;
  for (std::size_t b = 0; b < ref.bands(); ++b) {
    const BandConstants& c = ref.band(b);
    s.dLdT_min.push_back(
        std::min(ref.emission_radiance_dT(b, lo), ref.emission_radiance_dT(b, hi)));
    s.L_min.push_back(ref.emission_radiance(b, lo));
    double S = 0;
    for (const double T : {lo, hi})
      S = std::max(S,
                   std::abs(ref.emission_radiance(b, T) - c.down) / ref.emission_radiance_dT(b, T));
    s.S.push_back(S);
    s.cap.push_back((c.sat - c.path) / c.tau);
  }
  return s;
}

// ----------------------------------------------------------------------------------------------
// Brightness tables

// One brightness table at a segment shift: nodes over [L(T_lo), L(T_hi)] of the table range,
// each holding the temperature of its radiance (`temperature`, the inverse of `radiance`).
// *worst: the largest error of linear interpolation (quantized nodes) at a segment midpoint.
template <class Radiance, class Temperature>
rt::BrightnessTable brightness_table(const Reference& ref, const Scene& sc, std::uint32_t shift,
                                     const Radiance& radiance, const Temperature& temperature,
                                     double* worst) {
  rt::BrightnessTable bt;
  bt.segment_shift = shift;
  bt.t_lo_K = sc.table_T_lo_K;
  bt.t_hi_K = sc.table_T_hi_K;
  for (std::size_t b = 0; b < ref.bands(); ++b) {
    const float lo = static_cast<float>(radiance(b, sc.table_T_lo_K));
    const float hi = static_cast<float>(radiance(b, sc.table_T_hi_K));
    std::uint32_t first = 0, count = 0;
    rt::bt_node_range(lo, hi, shift, &first, &count);
    bt.first.push_back(first);
    bt.count.push_back(count);
    bt.offset.push_back(static_cast<std::uint32_t>(bt.values.size()));
    for (std::uint32_t j = 0; j < count; ++j) {
      const double L = std::bit_cast<float>((first + j) << shift);
      bt.values.push_back(rt::UQ16_16::from_double(temperature(b, L)).raw());
    }
    for (std::uint32_t j = 0; j + 1 < count; ++j) {
      const double L0 = std::bit_cast<float>((first + j) << shift);
      const double L1 = std::bit_cast<float>((first + j + 1) << shift);
      const double T0 = bt.values[bt.offset[b] + j] / 65536.0,
                   T1 = bt.values[bt.offset[b] + j + 1] / 65536.0;
      const double Lm = 0.5 * (L0 + L1);
      if (Lm < static_cast<double>(lo) || Lm > static_cast<double>(hi)) continue;
      *worst = std::max(*worst, std::abs(0.5 * (T0 + T1) - temperature(b, Lm)));
    }
  }
  return bt;
}

// The plain band Planck table and, with a spectral atmosphere file, the emission's
// atmosphere-weighted one (reference.h: E_b = B~_b / tau_b), at one segment shift: the
// coarsest whose interpolation error in either stays within the share.
std::string build_bt(const Reference& ref, const Scene& sc, const BakeOptions& o,
                     rt::BrightnessTable* out, rt::BrightnessTable* emission_out) {
  const double target = kShareBt * o.share_scale * sc.budget_bt_K;
  std::uint32_t shift = o.force_bt_shift ? o.force_bt_shift : 17;
  for (;;) {
    double worst = 0;
    rt::BrightnessTable bt = brightness_table(
        ref, sc, shift, [&](std::size_t b, double T) { return ref.band_radiance(b, T); },
        [&](std::size_t b, double L) { return ref.band_bt(b, L); }, &worst);
    rt::BrightnessTable ebt;
    if (ref.weighted_emission())
      ebt = brightness_table(
          ref, sc, shift, [&](std::size_t b, double T) { return ref.emission_radiance(b, T); },
          [&](std::size_t b, double L) { return ref.emission_bt(b, L); }, &worst);
    if (worst <= target || shift <= 12 || o.force_bt_shift) {
      *out = std::move(bt);
      *emission_out = std::move(ebt);
      return std::to_string(1u << (23 - shift)) +
             " segments per octave (worst interpolation error " + num(worst) + " K, share " +
             num(target) + " K), " + std::to_string(out->values.size()) + " nodes, " +
             std::to_string(out->values.size() * 4 / 1024) + " KiB" +
             (emission_out->values.empty()
                  ? std::string()
                  : "; the emission's atmosphere-weighted table B~_b / tau_b: " +
                        std::to_string(emission_out->values.size()) + " nodes");
    }
    --shift;
  }
}

// ----------------------------------------------------------------------------------------------
// Emissivity

struct EpsResult {
  rt::EmissivityKind kind;
  Axis axis;
  ScaledColumns eps;
  std::string why;
  std::vector<double> eps_min;  // per band, over theta_s
};

EpsResult build_eps(const Reference& ref, std::size_t m, const rt::CorrectionTable& t,
                    const Sensitivity& sens, double share, const BakeOptions& o) {
  const std::size_t nb = ref.bands();
  const Scene& sc = ref.scene();
  const double target = share * sc.budget_bt_K;
  Axis axis{t.theta_s_lo, t.theta_s_hi, 5};
  auto eps_at = [&](double ts, std::size_t b) {
    const double rho = ref.rho_h(m, b, ts);
    const double e = 1.0 - rho;
    if (!(e > 0) || !(e <= 1))
      throw InputError("material '" + sc.materials[m].name + "': rho_H = " + num(rho, 8) +
                       " at theta_s = " + num(ts * kRadToDeg) + " deg, " +
                       num(ref.band(b).band.center_um) +
                       " um gives a non-physical emissivity (the model's HDR leaves [0, 1) there)");
    return e;
  };
  EpsResult r;
  for (;;) {
    std::vector<double> v(std::size_t{axis.n} * nb);
    for (std::uint32_t j = 0; j < axis.n; ++j)
      for (std::size_t b = 0; b < nb; ++b) v[j * nb + b] = eps_at(axis.node(j), b);
    r.eps_min.assign(nb, 1.0);
    double const_err = 0;
    std::vector<double> mid(nb);
    for (std::size_t b = 0; b < nb; ++b) {
      double lo = 1, hi = 0;
      for (std::uint32_t j = 0; j < axis.n; ++j) {
        lo = std::min(lo, v[j * nb + b]);
        hi = std::max(hi, v[j * nb + b]);
      }
      r.eps_min[b] = lo;
      mid[b] = 0.5 * (lo + hi);
      const_err = std::max(const_err, 0.5 * (hi - lo) / mid[b] * sens.S[b]);
    }
    if (axis.n == 5 && const_err <= 0.5 * target) {
      r.kind = rt::EmissivityKind::kConstant;
      r.eps = ScaledColumns::encode(1, static_cast<std::uint32_t>(nb), mid);
      r.why = "constant over theta_s (variation worth " + num(const_err) +
              " K <= " + num(0.5 * target) + " K)";
      return r;
    }
    // Check at the midpoints (the nodes of the refined axis).
    Axis fine = axis;
    fine.n = 2 * axis.n - 1;
    double worst = 0;
    for (std::uint32_t j = 0; j + 1 < axis.n; ++j) {
      const double ts = fine.node(2 * j + 1);
      const rt::Stencil s = rt::axis_stencil(axis, ts);
      for (std::size_t b = 0; b < nb; ++b) {
        double e = 0;
        for (std::uint32_t k = 0; k < s.count; ++k) e += s.w[k] * v[(s.first + k) * nb + b];
        const double ex = eps_at(ts, b);
        r.eps_min[b] = std::min(r.eps_min[b], ex);
        worst = std::max(worst, std::abs(e - ex) / ex * sens.S[b]);
      }
    }
    if (worst <= target || axis.n >= 65) {
      r.kind = rt::EmissivityKind::kTable;
      r.axis = axis;
      ScaledColumns::EncodeReport rep;
      r.eps = ScaledColumns::encode(axis.n, static_cast<std::uint32_t>(nb), v, &rep);
      r.why = "table over theta_s, " + std::to_string(axis.n) + " nodes (interpolation worth " +
              num(worst) + " K, share " + num(target) + " K; constant would cost " +
              num(const_err) + " K)";
      return r;
    }
    logline(o, "  emissivity: " + std::to_string(axis.n) + " theta_s nodes give " + num(worst) +
                   " K, refining");
    axis = fine;
  }
}

// ----------------------------------------------------------------------------------------------
// Solar term

struct Point {
  double ti, p, q;  // theta_i and the half-vector slopes
};

class SolarEvaluator {
 public:
  SolarEvaluator(const Reference& ref, std::size_t m) : ref_(ref), m_(m) {}
  // L_S per band at table coordinates (cached).
  const std::vector<double>& at(const Point& p) {
    const auto key = std::make_tuple(std::llround(p.ti * 1e12), std::llround(p.p * 1e12),
                                     std::llround(p.q * 1e12));
    auto it = cache_.find(key);
    if (it != cache_.end()) return it->second;
    phys::Vec3 wi, ws;
    table_directions(p.ti, p.p, p.q, &wi, &ws);
    const phys::ScatterGeometry g = phys::make_scatter_geometry(wi, ws);
    std::vector<double> v(ref_.bands());
    for (std::size_t b = 0; b < v.size(); ++b) v[b] = ref_.solar(m_, b, g);
    ++evaluations_;
    return cache_.emplace(key, std::move(v)).first->second;
  }
  long evaluations() const { return evaluations_; }
  void clear() { cache_.clear(); }

 private:
  const Reference& ref_;
  std::size_t m_;
  std::map<std::tuple<long long, long long, long long>, std::vector<double>> cache_;
  long evaluations_ = 0;
};

struct SolarResult {
  rt::MaterialTable part;  // solar fields only
  std::string why;
  double max_effect_K = 0;
};

// Views inside the domain: theta_s in [theta_s_lo, theta_s_hi] and not clamped.
bool in_domain(const rt::CorrectionTable& t, const Point& p) {
  phys::Vec3 wi, ws;
  bool clamped = false;
  table_directions(p.ti, p.p, p.q, &wi, &ws, &clamped);
  const double ts = std::atan2(std::hypot(ws.x, ws.y), ws.z);
  return !clamped && ts <= t.theta_s_hi * (1 + 1e-12) && ts >= t.theta_s_lo * (1 - 1e-12);
}

Point point_of(double ti, double ts, double dphi) {
  const double hx = std::sin(ti) + std::sin(ts) * std::cos(dphi);
  const double hy = std::abs(std::sin(ts) * std::sin(dphi));
  const double hz = std::cos(ti) + std::cos(ts);
  return {ti, hx / hz, hy / hz};
}

// Radiance error of L_S worth the budget B in recovered temperature (and within the relative
// budget), per band: eps_min dL/dT at the cold end, or the relative budget of the emission.
std::vector<double> solar_tolerance(const Reference& ref, const Sensitivity& sens,
                                    const std::vector<double>& eps_min) {
  const Scene& sc = ref.scene();
  std::vector<double> tol_rad(ref.bands());
  for (std::size_t b = 0; b < tol_rad.size(); ++b)
    tol_rad[b] = eps_min[b] * std::min(sc.budget_bt_K * sens.dLdT_min[b],
                                       sc.budget_relative_radiance * sens.L_min[b]);
  return tol_rad;
}

// The log2 table's floor radiance: 1 % of the smallest band tolerance.
double solar_floor(const std::vector<double>& tol_rad) {
  double tol_min = 1e300;
  for (const double x : tol_rad) tol_min = std::min(tol_min, x);
  return 0.01 * tol_min;
}

// Survey of the domain: a grid of views and incidences, plus the exact specular direction.
std::vector<Point> survey_points(const rt::CorrectionTable& t) {
  std::vector<Point> survey;
  for (int i = 0; i < 5; ++i) {
    const double ti = t.theta_i_lo + (t.theta_i_hi - t.theta_i_lo) * i / 4.0;
    for (int j = 0; j <= 8; ++j) {
      const double ts = t.theta_s_lo + (t.theta_s_hi - t.theta_s_lo) * j / 8.0;
      for (int k = 0; k <= 12; ++k) survey.push_back(point_of(ti, ts, phys::kPi * k / 12.0));
    }
    if (ti <= t.theta_s_hi && ti >= t.theta_s_lo)
      survey.push_back({ti, 0.0, 0.0});  // exact specular
  }
  return survey;
}

// What the survey says of a material's solar term: its largest temperature effect (max over
// the survey and bands of L_S / tol_rad * B) and whether it is angle-independent (L_S /
// cos(theta_i) identical everywhere, 1e-12 relative: then f0 = that ratio per band).
struct SolarSurvey {
  double effect_K = 0;
  bool constant = false;
  std::vector<double> f0;
};

SolarSurvey survey_solar(SolarEvaluator& ev, const phys::BrdfModel& model, const Reference& ref,
                         const std::vector<Point>& survey, const std::vector<double>& tol_rad) {
  const std::size_t nb = ref.bands();
  const double B = ref.scene().budget_bt_K;
  SolarSurvey r;
  r.constant = model.lobe_width_rad(ref.band(0).band.center_um, 0.5) == 0.0;
  for (const Point& p : survey) {
    const auto& ls = ev.at(p);
    for (std::size_t b = 0; b < nb; ++b) r.effect_K = std::max(r.effect_K, ls[b] / tol_rad[b] * B);
    std::vector<double> f(nb);
    for (std::size_t b = 0; b < nb; ++b) f[b] = ls[b] / std::cos(p.ti);
    if (r.f0.empty()) r.f0 = f;
    for (std::size_t b = 0; b < nb && r.constant; ++b)
      if (std::abs(f[b] - r.f0[b]) > 1e-12 * std::abs(r.f0[b])) r.constant = false;
  }
  return r;
}

// The log2 error that moves L_S by share * tol_rad in band b; where L_S exceeds the saturation
// cap every sample is flagged, so the point itself needs no accuracy (interpolation check,
// capped = false) or the cap's accuracy (nodes, which neighbouring points interpolate from).
struct Log2Tolerance {
  const std::vector<double>& tol_rad;
  const std::vector<double>& cap;
  double floor;
  double operator()(double ls, std::size_t b, double share, bool capped) const {
    if (!capped && ls > cap[b]) return 1e300;
    return share * tol_rad[b] / (std::min(ls + floor, cap[b]) * std::log(2.0));
  }
};

// The nodes of a log2 table: y = log2(L_S + floor) and L_S, node-major, and how the grid ended.
struct Log2Grid {
  std::vector<double> Y, LS;
  std::string note;
};

// Grows the (theta_i, p, q) grid from the given axes, doubling the axis whose midpoint error is
// worst, until the tricubic interpolation error of y at cell midpoints (other axes at random
// nodes, half of them on the specular lobe) is within share_i, or the node limit is reached.
Log2Grid grow_log2_grid(SolarEvaluator& ev, const rt::CorrectionTable& t, std::size_t nb,
                        double floor, const Log2Tolerance& tol_y, double share_i, double B,
                        double w, const BakeOptions& o, std::mt19937_64& rng, Axis* ax0_,
                        Axis* ax1_, Axis* ax2_) {
  Axis &ax0 = *ax0_, &ax1 = *ax1_, &ax2 = *ax2_;
  std::uniform_real_distribution<double> u01(0, 1);
  Log2Grid out;
  std::vector<double>& Y = out.Y;    // node-major y values
  std::vector<double>& LS = out.LS;  // node-major L_S
  auto nodes_of = [&](const Axis& a0, const Axis& a1, const Axis& a2) {
    const std::size_t n = std::size_t{a0.n} * a1.n * a2.n;
    Y.assign(n * nb, 0);
    LS.assign(n * nb, 0);
    for (std::uint32_t i = 0; i < a0.n; ++i)
      for (std::uint32_t j = 0; j < a1.n; ++j)
        for (std::uint32_t k = 0; k < a2.n; ++k) {
          const std::size_t node = (std::size_t{i} * a1.n + j) * a2.n + k;
          const auto& ls = ev.at({a0.node(i), a1.node(j), a2.node(k)});
          for (std::size_t b = 0; b < nb; ++b) {
            LS[node * nb + b] = ls[b];
            Y[node * nb + b] = std::log2(ls[b] + floor);
          }
        }
  };
  auto interp = [&](const Axis& a0, const Axis& a1, const Axis& a2, const Point& p,
                    std::vector<double>& out) {
    const rt::Stencil s0 = rt::axis_stencil(a0, p.ti), s1 = rt::axis_stencil(a1, p.p),
                      s2 = rt::axis_stencil(a2, p.q);
    out.assign(nb, 0);
    for (std::uint32_t i = 0; i < s0.count; ++i)
      for (std::uint32_t j = 0; j < s1.count; ++j)
        for (std::uint32_t k = 0; k < s2.count; ++k) {
          const double wt = s0.w[i] * s1.w[j] * s2.w[k];
          const std::size_t node =
              (std::size_t{s0.first + i} * a1.n + s1.first + j) * a2.n + s2.first + k;
          for (std::size_t b = 0; b < nb; ++b) out[b] += wt * Y[node * nb + b];
        }
  };
  auto nearest = [](const Axis& a, double x) {
    std::uint32_t best = 0;
    for (std::uint32_t j = 1; j < a.n; ++j)
      if (std::abs(a.node(j) - x) < std::abs(a.node(best) - x)) best = j;
    return best;
  };
  for (int iter = 0;; ++iter) {
    nodes_of(ax0, ax1, ax2);
    double e[3] = {0, 0, 0};
    std::vector<double> yi;
    const Axis* axes[3] = {&ax0, &ax1, &ax2};
    for (int d = 0; d < 3; ++d) {
      const Axis& A = *axes[d];
      Axis fine = A;
      fine.n = 2 * A.n - 1;
      for (std::uint32_t cell = 0; cell + 1 < A.n; ++cell) {
        const double mid = fine.node(2 * cell + 1);
        // Other-axis nodes: near the specular direction (a = b = 0) and random ones.
        for (int rep = 0; rep < 12; ++rep) {
          // Other-axis nodes: half uniform at random, half on the specular lobe (a and b within
          // a few lobe widths of the specular direction), where the tolerance is tightest.
          const auto rnd = [&](const Axis& ax) {
            return static_cast<std::uint32_t>(u01(rng) * ax.n) % ax.n;
          };
          std::uint32_t idx[3] = {rnd(ax0), rnd(ax1), rnd(ax2)};
          if (rep % 2 == 0 && w > 0) {
            std::normal_distribution<double> gauss(0.0, 2.0 * std::tan(w));
            idx[1] = nearest(ax1, gauss(rng));
            idx[2] = nearest(ax2, std::abs(gauss(rng)));
          }
          Point p{ax0.node(idx[0]), ax1.node(idx[1]), ax2.node(idx[2])};
          if (d == 0) p.ti = mid;
          if (d == 1) p.p = mid;
          if (d == 2) p.q = mid;
          if (!in_domain(t, p)) continue;
          const auto& ex = ev.at(p);
          interp(ax0, ax1, ax2, p, yi);
          for (std::size_t b = 0; b < nb; ++b) {
            const double err =
                std::abs(yi[b] - std::log2(ex[b] + floor)) / tol_y(ex[b], b, share_i, false);
            e[d] = std::max(e[d], err);
          }
        }
      }
    }
    const double total = e[0] + e[1] + e[2];
    const std::uint64_t nodes = std::uint64_t{ax0.n} * ax1.n * ax2.n;
    logline(o, "  solar grid " + std::to_string(ax0.n) + " x " + std::to_string(ax1.n) + " x " +
                   std::to_string(ax2.n) + ": interpolation error / share = " + num(e[0]) + " + " +
                   num(e[1]) + " + " + num(e[2]));
    if (total <= 1.0) {
      out.note = "interpolation " + num(total * share_i * B) + " K of its " + num(share_i * B) +
                 " K share";
      break;
    }
    int worst_axis = static_cast<int>(std::max_element(e, e + 3) - e);
    Axis* target = worst_axis == 0 ? &ax0 : worst_axis == 1 ? &ax1 : &ax2;
    const std::uint64_t grown = nodes / target->n * (2 * target->n - 1);
    if (grown > o.max_table_nodes) {
      out.note = "grid growth stopped at the node limit " + std::to_string(o.max_table_nodes) +
                 " with interpolation at " + num(total) + " x its share";
      break;
    }
    target->n = 2 * target->n - 1;
  }

  return out;
}

// Spectral x angular factorization of y (log2 domain): y = offset_b + sum_k U_k(node) V_k(b),
// the offsets the band means over the nodes, the rank the smallest whose truncation error is
// within share_r at every node (at most max_rank).
struct LowRank {
  std::vector<double> basis, weights, offset;  // N x rank, rank x bands, bands
  std::uint32_t rank = 0;
  double rank_err = 0;  // truncation error / share
};

LowRank factorize_log2(const Log2Grid& grid, std::size_t N, std::size_t nb, std::uint32_t max_rank,
                       const Log2Tolerance& tol_y, double share_r) {
  const std::vector<double>&Y = grid.Y, &LS = grid.LS;
  LowRank out;
  Eigen::MatrixXd M(N, nb);
  std::vector<double>& offset = out.offset;
  offset.assign(nb, 0.0);
  for (std::size_t b = 0; b < nb; ++b) {
    for (std::size_t n = 0; n < N; ++n) offset[b] += Y[n * nb + b];
    offset[b] /= static_cast<double>(N);
    for (std::size_t n = 0; n < N; ++n)
      M(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(b)) = Y[n * nb + b] - offset[b];
  }
  Eigen::BDCSVD<Eigen::MatrixXd> svd(M, Eigen::ComputeThinU | Eigen::ComputeThinV);
  const auto& U = svd.matrixU();
  const auto& V = svd.matrixV();
  const auto& S = svd.singularValues();
  Eigen::MatrixXd R = M;
  std::uint32_t& rank = out.rank;
  double& rank_err = out.rank_err;
  for (std::uint32_t k = 1; k <= max_rank; ++k) {
    R -= S(k - 1) * U.col(k - 1) * V.col(k - 1).transpose();
    rank_err = 0;
    for (std::size_t n = 0; n < N; ++n)
      for (std::size_t b = 0; b < nb; ++b)
        rank_err = std::max(
            rank_err, std::abs(R(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(b))) /
                          tol_y(LS[n * nb + b], b, share_r, true));
    rank = k;
    if (rank_err <= 1.0) break;
  }
  std::vector<double>&basis = out.basis, &weights = out.weights;
  basis.assign(N * rank, 0.0);
  weights.assign(std::size_t{rank} * nb, 0.0);
  for (std::size_t n = 0; n < N; ++n)
    for (std::uint32_t k = 0; k < rank; ++k)
      basis[n * rank + k] = U(static_cast<Eigen::Index>(n), k) * S(k);
  for (std::uint32_t k = 0; k < rank; ++k)
    for (std::size_t b = 0; b < nb; ++b) weights[k * nb + b] = V(static_cast<Eigen::Index>(b), k);
  return out;
}

SolarResult build_solar(const Reference& ref, std::size_t m, const rt::CorrectionTable& t,
                        const Sensitivity& sens, const std::vector<double>& eps_min, double scale,
                        const BakeOptions& o) {
  const Scene& sc = ref.scene();
  const std::size_t nb = ref.bands();
  const phys::BrdfModel& model = *sc.materials[m].model;
  SolarEvaluator ev(ref, m);
  const double B = sc.budget_bt_K;
  const std::vector<double> tol_rad = solar_tolerance(ref, sens, eps_min);
  SolarResult r;
  const SolarSurvey sv = survey_solar(ev, model, ref, survey_points(t), tol_rad);
  const double effect = sv.effect_K;
  const bool constant = sv.constant;
  const std::vector<double>& f0 = sv.f0;
  r.max_effect_K = effect;
  if (!o.force_table && effect <= kShareDrop * scale * B) {
    r.part.solar = rt::SolarKind::kNone;
    r.why = "dropped: the whole solar term is worth at most " + num(effect) +
            " K over the domain (<= " + num(kShareDrop * scale * B) + " K)";
    return r;
  }
  if (!o.force_table && constant) {
    r.part.solar = rt::SolarKind::kLambertian;
    r.part.lambertian = ScaledColumns::encode(1, static_cast<std::uint32_t>(nb), f0);
    r.why =
        "angle-independent BRDF: L_S = c_b cos(theta_i), no angular table (solar term worth up "
        "to " +
        num(effect) + " K)";
    return r;
  }

  // Log2-domain table.
  const double floor = solar_floor(tol_rad);
  const double share_i = kShareInterp * scale, share_r = kShareRank * scale;
  const Log2Tolerance tol_y{tol_rad, sens.cap, floor};
  double w = 0;
  for (std::size_t b = 0; b < nb; ++b)
    w = std::max(
        w, model.lobe_width_rad(ref.band(b).band.center_um, 0.5 * (t.theta_i_lo + t.theta_i_hi)));
  const rt::SlopeBox box = rt::slope_box(t.theta_i_lo, t.theta_i_hi, t.theta_s_hi);
  Axis ax0{t.theta_i_lo, t.theta_i_hi, (t.theta_i_hi - t.theta_i_lo) > 1.0 * kDegToRad ? 4u : 2u};
  Axis ax1{box.p_lo, box.p_hi, 17};
  Axis ax2{0.0, box.q_hi, 9};
  const double c = std::max(2.0 * std::sin(w), 1e-4);
  if (o.asinh_axes && w > 0 && c < (ax1.hi - ax1.lo) / 8) {
    ax1.mapping = ax2.mapping = AxisMapping::kAsinh;
    ax1.scale = ax2.scale = c;
  }
  std::mt19937_64 rng(12345 + m);
  const Log2Grid grid =
      grow_log2_grid(ev, t, nb, floor, tol_y, share_i, B, w, o, rng, &ax0, &ax1, &ax2);
  const std::size_t N = std::size_t{ax0.n} * ax1.n * ax2.n;
  const std::uint32_t max_rank =
      std::min<std::uint32_t>({o.max_rank, rt::kMaxRank, static_cast<std::uint32_t>(nb)});
  const LowRank lr = factorize_log2(grid, N, nb, max_rank, tol_y, share_r);
  const std::uint32_t rank = lr.rank;
  const double rank_err = lr.rank_err;
  const std::string& grid_note = grid.note;
  const std::vector<double>&basis = lr.basis, &weights = lr.weights, &offset = lr.offset;
  r.part.solar = rt::SolarKind::kTable;
  r.part.axis_theta_i = ax0;
  r.part.axis_p = ax1;
  r.part.axis_q = ax2;
  r.part.basis = ScaledColumns::encode(static_cast<std::uint32_t>(N), rank, basis);
  r.part.weights = ScaledColumns::encode(rank, static_cast<std::uint32_t>(nb), weights);
  r.part.offset = ScaledColumns::encode(1, static_cast<std::uint32_t>(nb), offset);
  r.part.floor_radiance = floor;
  r.why = "log2 table " + std::to_string(ax0.n) + " x " + std::to_string(ax1.n) + " x " +
          std::to_string(ax2.n) + " (theta_i x p x q" +
          std::string(ax1.mapping == AxisMapping::kAsinh ? ", asinh c = " + num(c) : "") +
          "), rank " + std::to_string(rank) + " of " + std::to_string(nb) + " bands (truncation " +
          num(rank_err * share_r * B) + " K of its " + num(share_r * B) + " K share), " +
          grid_note + "; solar term worth up to " + num(effect) + " K; " +
          std::to_string(ev.evaluations()) + " BRDF evaluations";
  return r;
}

// The coherent part of material m (issue 22 decision 4, lut/runtime/coherent_glint.h): C_b at
// kCoherentNodes nodes over the table's theta_i range, 4-point Lagrange between them in the
// kernel. Not a table lobe: the kernel's cone test and this coefficient are the whole of it.
// Nodes every ~1 deg of a typical range: C = exp(-g_0 cos^2 theta_i) F varies on the scale of
// 1 / sqrt(g_0) rad, and a mask needs the prediction to a few percent where it is near
// saturation (measured on the nickel example: docs/physics.md).
constexpr std::uint32_t kCoherentNodes = 33;

void build_coherent(const Reference& ref, std::size_t m, const rt::CorrectionTable& t,
                    rt::MaterialTable* mt) {
  if (!ref.has_coherent(m)) return;
  const std::size_t nb = ref.bands();
  // A single sun angle still needs an axis of two distinct ends.
  mt->axis_coherent = {t.theta_i_lo, std::max(t.theta_i_hi, t.theta_i_lo + 1e-3), kCoherentNodes};
  std::vector<double> c;
  for (std::uint32_t j = 0; j < kCoherentNodes; ++j)
    for (std::size_t b = 0; b < nb; ++b)
      c.push_back(std::clamp(ref.coherent(m, b, mt->axis_coherent.node(j)), 0.0, 1.0));
  mt->coherent = ScaledColumns::encode(kCoherentNodes, static_cast<std::uint32_t>(nb), c);
}

// The per-band atmosphere table (correction_table.h columns) of the reference chain.
ScaledColumns atmosphere_columns(const Reference& ref) {
  std::vector<double> atm;
  for (std::size_t b = 0; b < ref.bands(); ++b) {
    const BandConstants& c = ref.band(b);
    atm.insert(atm.end(), {c.tau, c.path, c.down, c.sun, c.sat});
  }
  return ScaledColumns::encode(static_cast<std::uint32_t>(ref.bands()), rt::kAtmosphereColumns,
                               atm);
}

// The coherent glint's sensor and sun (used only when a material has a coherent part): the
// pixel's IFOV, the sun's radius, the normal's margin and tau L_sun,b (the atmosphere's part, so a
// re-bake recomputes it).
rt::CoherentGlint coherent_glint(const Reference& ref, const Scene& sc) {
  for (std::size_t m = 0; m < sc.materials.size(); ++m)
    if (ref.has_coherent(m) && !(sc.ifov_rad() > 0))
      throw InputError(sc.source + ": material '" + sc.materials[m].name +
                       "' has a coherent part (it mirrors the sun's disc): the test needs the "
                       "pixel's IFOV, give [sensor] ifov_mrad or [view] fov_deg");
  rt::CoherentGlint g;
  g.ifov_rad = sc.ifov_rad();
  g.sun_radius_rad = ref.sun_radius_rad();
  g.normal_margin_rad = sc.normal_margin_deg * kDegToRad;
  std::vector<double> sun_at_sensor;
  for (std::size_t b = 0; b < ref.bands(); ++b) sun_at_sensor.push_back(ref.sun_at_sensor(b));
  g.sun_at_sensor =
      ScaledColumns::encode(1, static_cast<std::uint32_t>(ref.bands()), sun_at_sensor);
  return g;
}

std::uint64_t scaled_bytes(const ScaledColumns& s) {
  return 4ull * (s.raw.size() + s.frac_bits.size());
}

}  // namespace

std::uint64_t table_bytes(const rt::CorrectionTable& t) {
  std::uint64_t n = scaled_bytes(t.atmosphere) +
                    4ull * (t.bt.values.size() + 3 * t.bt.first.size()) +
                    4ull * (t.emission_bt.values.size() + 3 * t.emission_bt.first.size());
  for (const auto& m : t.materials)
    n += scaled_bytes(m.lambertian) + scaled_bytes(m.basis) + scaled_bytes(m.weights) +
         scaled_bytes(m.offset) + scaled_bytes(m.eps);
  return n;
}

BakeResult bake(const Scene& sc, const BakeOptions& o) {
  const Reference ref(sc);
  return bake(sc, o, ref);
}

BakeResult bake(const Scene& sc, const BakeOptions& o, const Reference& ref) {
  const auto t0 = std::chrono::steady_clock::now();
  BakeResult res;
  res.domain = derive_domain(sc);
  rt::CorrectionTable& t = res.table;
  const std::size_t nb = ref.bands();
  for (const auto& b : sc.bands) {
    t.center_um.push_back(b.center_um);
    t.fwhm_um.push_back(b.fwhm_um);
  }
  t.theta_i_lo = res.domain.theta_i_lo_rad;
  t.theta_i_hi = res.domain.theta_i_hi_rad;
  t.theta_s_lo = res.domain.theta_s_lo_rad;
  t.theta_s_hi = res.domain.theta_s_hi_rad;
  t.glint_threshold = sc.glint_threshold;
  t.atmosphere = atmosphere_columns(ref);
  t.coherent = coherent_glint(ref, sc);
  logline(o, "bake: " + std::to_string(nb) + " bands, " + std::to_string(sc.materials.size()) +
                 " materials, theta_i " + num(t.theta_i_lo * kRadToDeg) + ".." +
                 num(t.theta_i_hi * kRadToDeg) + " deg, theta_s " + num(t.theta_s_lo * kRadToDeg) +
                 ".." + num(t.theta_s_hi * kRadToDeg) + " deg");
  res.bt_why = build_bt(ref, sc, o, &t.bt, &t.emission_bt);
  logline(o, "  brightness tables: " + res.bt_why);
  const Sensitivity sens = sensitivities(ref);

  for (std::size_t m = 0; m < sc.materials.size(); ++m) {
    MaterialDecision dec;
    dec.name = sc.materials[m].name;
    logline(o, "material '" + dec.name + "'");
    for (int round = 1;; ++round) {
      const double scale = o.share_scale / std::pow(2.0, round - 1);
      const EpsResult er = build_eps(ref, m, t, sens, kShareEps * scale, o);
      SolarResult sr = build_solar(ref, m, t, sens, er.eps_min, scale, o);
      rt::MaterialTable mt = std::move(sr.part);
      mt.name = dec.name;
      mt.emissivity = er.kind;
      mt.axis_theta_s = er.kind == rt::EmissivityKind::kTable ? er.axis : Axis{};
      mt.eps = er.eps;
      build_coherent(ref, m, t, &mt);
      if (t.materials.size() > m)
        t.materials[m] = mt;
      else
        t.materials.push_back(mt);
      rt::CorrectionTable partial = t;
      partial.materials.resize(m + 1);
      rt::validate_table(partial, "bake");
      CheckOptions co = o.check;
      co.seed = o.check.seed + 17;
      const ErrorStats es = measure_material(ref, partial, m, co);
      dec.solar = mt.solar == rt::SolarKind::kNone         ? "dropped"
                  : mt.solar == rt::SolarKind::kLambertian ? "lambertian"
                                                           : "table";
      dec.solar_why = sr.why;
      dec.emissivity = er.kind == rt::EmissivityKind::kConstant ? "constant" : "table";
      dec.emissivity_why = er.why;
      dec.n_theta_i = mt.solar == rt::SolarKind::kTable ? mt.axis_theta_i.n : 0;
      dec.n_p = mt.solar == rt::SolarKind::kTable ? mt.axis_p.n : 0;
      dec.n_q = mt.solar == rt::SolarKind::kTable ? mt.axis_q.n : 0;
      dec.rank = mt.solar == rt::SolarKind::kTable ? mt.basis.cols : 0;
      dec.n_theta_s = er.kind == rt::EmissivityKind::kTable ? er.axis.n : 1;
      dec.bytes = scaled_bytes(mt.lambertian) + scaled_bytes(mt.basis) + scaled_bytes(mt.weights) +
                  scaled_bytes(mt.offset) + scaled_bytes(mt.eps) + scaled_bytes(mt.coherent);
      dec.max_solar_effect_K = sr.max_effect_K;
      dec.error = es;
      dec.rounds = round;
      logline(o, "  solar: " + sr.why);
      logline(o, "  emissivity: " + er.why);
      logline(o, "  measured: " + describe(es));
      const bool ok = es.worst_bt_K <= sc.budget_bt_K &&
                      es.worst_rel_radiance <= sc.budget_relative_radiance && es.n_refused == 0 &&
                      es.n_outside_flags == 0;
      if (ok || round >= 3) break;
      logline(o, "  over budget: rebuilding with every share halved");
    }
    res.materials.push_back(dec);
  }

  // The end-to-end measurement of the whole finished table on samples the search did not use
  // (seed check.seed; the per-material acceptance checks above used check.seed + 17): the
  // acceptance check chose the table, so its own samples would report a biased, optimistic
  // error. `brdf lut-check` repeats this with yet another seed.
  std::vector<ErrorStats> per;
  res.error = measure_table(ref, t, o.check, &per);
  for (std::size_t m = 0; m < per.size(); ++m) res.materials[m].error = per[m];
  res.meets_budget = res.error.worst_bt_K <= sc.budget_bt_K &&
                     res.error.worst_rel_radiance <= sc.budget_relative_radiance &&
                     res.error.n_refused == 0 && res.error.n_outside_flags == 0;
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();

  std::ostringstream rep;
  rep << "scene '" << sc.name << "': " << nb << " bands " << num(sc.bands.front().center_um, 4)
      << ".." << num(sc.bands.back().center_um, 4) << " um, " << sc.materials.size()
      << " materials\n";
  rep << "domain: sun zenith " << num(res.domain.sun_zenith_min_deg, 4) << ".."
      << num(res.domain.sun_zenith_max_deg, 4)
      << " deg, view zenith <= " << num(res.domain.view_zenith_max_deg, 4)
      << " deg, facet tilt <= " << num(sc.tilt_max_deg, 4) << " deg -> local theta_i "
      << num(t.theta_i_lo * kRadToDeg, 4) << ".." << num(t.theta_i_hi * kRadToDeg, 4)
      << " deg, theta_s " << num(t.theta_s_lo * kRadToDeg, 4) << ".."
      << num(t.theta_s_hi * kRadToDeg, 4) << " deg\n";
  for (const auto& n : res.domain.notes) rep << "  note: " << n << "\n";
  rep << "budget: " << sc.budget_bt_K << " K worst-case recovered temperature, "
      << sc.budget_relative_radiance << " relative emission radiance, over object temperatures "
      << sc.object_T_lo_K << ".." << sc.object_T_hi_K << " K\n";
  rep << "brightness tables (UQ16.16 K, " << sc.table_T_lo_K << ".." << sc.table_T_hi_K
      << " K): " << res.bt_why << "\n";
  for (std::size_t m = 0; m < res.materials.size(); ++m) {
    const MaterialDecision& d = res.materials[m];
    rep << "material '" << d.name << "' (" << static_cast<double>(d.bytes) / 1024.0 << " KiB";
    if (d.rounds > 1) rep << ", " << d.rounds << " rounds";
    rep << ")\n  solar term: " << d.solar_why << "\n  emissivity: " << d.emissivity_why
        << "\n  error: " << describe(d.error) << "\n";
    if (t.materials[m].has_coherent())
      rep << "  coherent part: C_b(theta_i) = exp(-g_s) F at " << kCoherentNodes
          << " nodes; the kernel masks the sun's mirror image (radius "
          << num(t.coherent.image_radius_rad() * kRadToDeg, 4) << " deg, IFOV "
          << num(t.coherent.ifov_rad * 1e3, 4) << " mrad)\n";
  }
  if (ref.weighted_emission()) {
    // The band model's remaining share with a spectral atmosphere (atmosphere.h).
    const double ts = 0.5 * (t.theta_s_lo + t.theta_s_hi);
    rep << "in-band variation of eps and f (the band model takes them at the band centre; "
           "estimated from each model at centre +- FWHM, theta_s "
        << num(ts * kRadToDeg) << " deg, glint for f), not corrected:\n";
    for (std::size_t m = 0; m < sc.materials.size(); ++m) {
      const InBandVariation v = in_band_variation(ref, m, ts);
      rep << "  material '" << sc.materials[m].name << "': emissivity " << num(v.emissivity_K)
          << " K (band " << v.emissivity_band << "), BRDF " << num(v.brdf_K) << " K (band "
          << v.brdf_band << ")\n";
    }
  }
  rep << "total table size " << static_cast<double>(table_bytes(t)) / 1024.0 << " KiB; bake "
      << num(res.seconds) << " s\n";
  rep << "achieved: " << describe(res.error) << " (kernel path "
      << rt::kernel_path_name(rt::best_kernel_path()) << ")\n";
  rep << (res.meets_budget ? "budget met" : "BUDGET NOT MET") << "\n";
  res.report = rep.str();
  return res;
}

// ----------------------------------------------------------------------------------------------
// Atmosphere-only re-bake

namespace {

std::string deg_range(double lo_rad, double hi_rad) {
  return num(lo_rad * kRadToDeg, 6) + ".." + num(hi_rad * kRadToDeg, 6) + " deg";
}

// The PROV value of `key` ("" when absent).
std::string prov_value(const lut::LutFile& f, const std::string& key) {
  if (!f.has("PROV")) return "";
  std::istringstream in(f.text("PROV"));
  std::string line;
  while (std::getline(in, line))
    if (line.rfind(key + " = ", 0) == 0) return line.substr(key.size() + 3);
  return "";
}

// One line naming the first difference between the reused table and the scene, or "".
std::string reuse_mismatch(const Scene& sc, const GeometryDomain& d, const rt::CorrectionTable& old,
                           const lut::LutFile& f) {
  const std::size_t nb = sc.bands.size();
  if (old.bands() != nb)
    return "has " + std::to_string(old.bands()) + " bands, the scene " + std::to_string(nb);
  for (std::size_t b = 0; b < nb; ++b)
    if (old.center_um[b] != sc.bands[b].center_um || old.fwhm_um[b] != sc.bands[b].fwhm_um)
      return "band " + std::to_string(b) + " is " + num(old.center_um[b], 8) + " um, FWHM " +
             num(old.fwhm_um[b], 8) + " um; the scene's " + num(sc.bands[b].center_um, 8) +
             " um, FWHM " + num(sc.bands[b].fwhm_um, 8) + " um";
  if (old.materials.size() != sc.materials.size())
    return "has " + std::to_string(old.materials.size()) + " materials, the scene " +
           std::to_string(sc.materials.size());
  for (std::size_t m = 0; m < sc.materials.size(); ++m) {
    if (old.materials[m].name != sc.materials[m].name)
      return "material " + std::to_string(m) + " is '" + old.materials[m].name +
             "', the scene's '" + sc.materials[m].name + "'";
    const std::string tag = "MODEL." + std::to_string(m);
    if (!f.has(tag) || f.text(tag) != sc.materials[m].model_text)
      return "material '" + sc.materials[m].name + "': its model file differs from the one baked";
  }
  const auto same = [](double a, double b) { return std::abs(a - b) <= 1e-12; };
  if (!same(old.theta_i_lo, d.theta_i_lo_rad) || !same(old.theta_i_hi, d.theta_i_hi_rad))
    return "theta_i domain " + deg_range(old.theta_i_lo, old.theta_i_hi) + ", the scene's " +
           deg_range(d.theta_i_lo_rad, d.theta_i_hi_rad);
  if (!same(old.theta_s_lo, d.theta_s_lo_rad) || !same(old.theta_s_hi, d.theta_s_hi_rad))
    return "theta_s domain " + deg_range(old.theta_s_lo, old.theta_s_hi) + ", the scene's " +
           deg_range(d.theta_s_lo_rad, d.theta_s_hi_rad);
  if (old.glint_threshold != sc.glint_threshold)
    return "glint threshold " + num(old.glint_threshold) + ", the scene's " +
           num(sc.glint_threshold);
  if (old.bt.t_lo_K != sc.table_T_lo_K || old.bt.t_hi_K != sc.table_T_hi_K)
    return "table temperatures " + num(old.bt.t_lo_K) + ".." + num(old.bt.t_hi_K) +
           " K, the scene's " + num(sc.table_T_lo_K) + ".." + num(sc.table_T_hi_K) + " K";
  std::ostringstream budget;
  budget << sc.budget_bt_K;
  if (prov_value(f, "budget_bt_K") != budget.str())
    return "budget " + prov_value(f, "budget_bt_K") + " K, the scene's " + budget.str() + " K";
  return "";
}

}  // namespace

BakeResult rebake_atmosphere(const Scene& sc, const lut::LutFile& old_file, const BakeOptions& o,
                             bool run_check) {
  const auto t0 = std::chrono::steady_clock::now();
  const rt::CorrectionTable old = rt::load_table(old_file);
  BakeResult res;
  res.domain = derive_domain(sc);
  if (const std::string why = reuse_mismatch(sc, res.domain, old, old_file); !why.empty())
    throw InputError(old_file.source() + ": cannot reuse for " + sc.source + ": " + why);
  const Reference ref(sc);
  const std::size_t nb = ref.bands();
  const auto nb32 = static_cast<std::uint32_t>(nb);
  rt::CorrectionTable& t = res.table;
  t = old;
  t.atmosphere = atmosphere_columns(ref);
  t.coherent = coherent_glint(ref, sc);  // tau L_sun changes with the atmosphere
  res.bt_why = build_bt(ref, sc, o, &t.bt, &t.emission_bt);
  const Sensitivity sens = sensitivities(ref);
  const double B = sc.budget_bt_K;
  for (std::size_t m = 0; m < sc.materials.size(); ++m) {
    rt::MaterialTable& mt = t.materials[m];
    MaterialDecision dec;
    dec.name = mt.name;
    // eps_min over the stored emissivity rows (the full bake also takes its midpoints).
    std::vector<double> eps_min(nb, 1.0);
    for (std::uint32_t r = 0; r < mt.eps.rows; ++r)
      for (std::uint32_t b = 0; b < nb32; ++b)
        eps_min[b] = std::min(eps_min[b], mt.eps.value(r, b));
    const std::vector<double> tol_rad = solar_tolerance(ref, sens, eps_min);
    SolarEvaluator ev(ref, m);
    const SolarSurvey survey =
        survey_solar(ev, *sc.materials[m].model, ref, survey_points(t), tol_rad);
    const bool drop = !o.force_table && survey.effect_K <= kShareDrop * o.share_scale * B;
    if (drop != (mt.solar == rt::SolarKind::kNone))
      throw InputError(old_file.source() + ": cannot reuse for " + sc.source + ": material '" +
                       mt.name + "': its solar term, now worth " + num(survey.effect_K) +
                       " K, crosses the drop threshold " + num(kShareDrop * o.share_scale * B) +
                       " K: bake the scene in full");
    // The per-band irradiance ratio E'_b / E_b: the solar term scales with it.
    std::vector<double> ratio(nb, 1.0);
    double r_lo = 1e300, r_hi = 0;
    for (std::uint32_t b = 0; b < nb32; ++b) {
      const double e_old = old.atmosphere.value(b, rt::kColSolarIrradiance);
      const double e_new = t.atmosphere.value(b, rt::kColSolarIrradiance);
      if (mt.solar != rt::SolarKind::kNone && !(e_old > 0) && e_new > 0)
        throw InputError(old_file.source() + ": cannot reuse for " + sc.source + ": band " +
                         std::to_string(b) + " had no solar irradiance: bake the scene in full");
      ratio[b] = e_old > 0 ? e_new / e_old : 1.0;
      r_lo = std::min(r_lo, ratio[b]);
      r_hi = std::max(r_hi, ratio[b]);
    }
    dec.max_solar_effect_K = survey.effect_K;
    if (mt.solar == rt::SolarKind::kNone) {
      dec.solar = "dropped";
      dec.solar_why = "dropped: the whole solar term is worth at most " + num(survey.effect_K) +
                      " K over the domain (re-checked)";
    } else if (mt.solar == rt::SolarKind::kLambertian) {
      std::vector<double> c(nb);
      for (std::uint32_t b = 0; b < nb32; ++b) c[b] = mt.lambertian.value(0, b) * ratio[b];
      mt.lambertian = ScaledColumns::encode(1, static_cast<std::uint32_t>(nb), c);
      dec.solar = "lambertian";
      dec.solar_why = "angle-independent BRDF: c_b scaled by E'_b / E_b (" + num(r_lo, 6) + ".." +
                      num(r_hi, 6) + ")";
    } else {
      // log2(E' cos f + F') = log2(E cos f + F) + log2(E'/E) up to the floor: the offset takes
      // log2(E'_b / E_b), the floor is re-derived (F' = 0.01 min tol_rad, as a full bake) and
      // L_S then carries the bias F E'_b / E_b - F' in band b.
      const double floor_old = mt.floor_radiance;
      const double floor_new = solar_floor(tol_rad);
      std::vector<double> offset(nb);
      double bias_K = 0;
      for (std::uint32_t b = 0; b < nb32; ++b) {
        offset[b] = mt.offset.value(0, b) + std::log2(ratio[b]);
        bias_K = std::max(bias_K, std::abs(floor_old * ratio[b] - floor_new) / tol_rad[b] * B);
      }
      mt.offset = ScaledColumns::encode(1, static_cast<std::uint32_t>(nb), offset);
      mt.floor_radiance = floor_new;
      dec.solar = "table";
      dec.solar_why = "log2 table reused (" + std::to_string(mt.axis_theta_i.n) + " x " +
                      std::to_string(mt.axis_p.n) + " x " + std::to_string(mt.axis_q.n) +
                      ", rank " + std::to_string(mt.basis.cols) +
                      "): offsets + log2(E'_b / E_b) (ratio " + num(r_lo, 6) + ".." + num(r_hi, 6) +
                      "), floor " + num(floor_old) + " -> " + num(floor_new) +
                      " W m^-2 sr^-1 um^-1 (bias at most " + num(bias_K) + " K)";
      dec.n_theta_i = mt.axis_theta_i.n;
      dec.n_p = mt.axis_p.n;
      dec.n_q = mt.axis_q.n;
      dec.rank = mt.basis.cols;
    }
    dec.emissivity = mt.emissivity == rt::EmissivityKind::kConstant ? "constant" : "table";
    dec.emissivity_why = "reused (independent of the atmosphere)";
    dec.n_theta_s = mt.emissivity == rt::EmissivityKind::kTable ? mt.axis_theta_s.n : 1;
    dec.bytes = scaled_bytes(mt.lambertian) + scaled_bytes(mt.basis) + scaled_bytes(mt.weights) +
                scaled_bytes(mt.offset) + scaled_bytes(mt.eps);
    res.materials.push_back(dec);
  }
  rt::validate_table(t, "re-bake");
  std::ostringstream rep;
  rep << "scene '" << sc.name << "': atmosphere re-baked from " << old_file.source() << " (" << nb
      << " bands, " << sc.materials.size() << " materials; no BRDF table recomputed)\n";
  rep << "brightness tables: " << res.bt_why << "\n";
  for (const auto& d : res.materials)
    rep << "material '" << d.name << "'\n  solar term: " << d.solar_why
        << "\n  emissivity: " << d.emissivity_why << "\n";
  if (run_check) {
    std::vector<ErrorStats> per;
    res.error = measure_table(ref, t, o.check, &per);
    for (std::size_t m = 0; m < per.size(); ++m) {
      res.materials[m].error = per[m];
      rep << "material '" << res.materials[m].name << "' error: " << describe(per[m]) << "\n";
    }
    res.meets_budget = res.error.worst_bt_K <= sc.budget_bt_K &&
                       res.error.worst_rel_radiance <= sc.budget_relative_radiance &&
                       res.error.n_refused == 0 && res.error.n_outside_flags == 0;
    rep << "achieved: " << describe(res.error) << "\n"
        << (res.meets_budget ? "budget met" : "BUDGET NOT MET") << "\n";
  } else {
    res.measured = false;
    rep << "end-to-end check not run (--quick): brdf lut-check measures the table\n";
  }
  res.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  rep << "re-bake " << num(res.seconds) << " s\n";
  res.report = rep.str();
  return res;
}

void write_lut(const BakeResult& r, const Scene& sc, const std::string& path,
               const std::string& tool_version) {
  lut::FileWriter w = rt::table_writer(r.table);
  std::ostringstream prov;
  const std::time_t now = std::time(nullptr);
  char when[32];
  std::strftime(when, sizeof when, "%Y-%m-%dT%H:%M:%SZ", std::gmtime(&now));
  auto crc_text = [](const std::string& s) {
    std::ostringstream os;
    os << std::hex << std::setw(8) << std::setfill('0')
       << lut::crc32(std::span(reinterpret_cast<const std::uint8_t*>(s.data()), s.size()));
    return os.str();
  };
  prov << "format = " << lut::kFormatVersionMajor << "." << lut::kFormatVersionMinor << "\n";
  prov << "tool = " << tool_version << "\n";
  prov << "created_utc = " << when << "\n";
  prov << "scene_name = " << sc.name << "\n";
  prov << "scene_file = " << std::filesystem::absolute(sc.source).string() << "\n";
  prov << "scene_crc32 = " << crc_text(sc.text) << "\n";
  for (std::size_t m = 0; m < sc.materials.size(); ++m) {
    prov << "material." << m << ".name = " << sc.materials[m].name << "\n";
    prov << "material." << m
         << ".model_file = " << std::filesystem::absolute(sc.materials[m].model_path).string()
         << "\n";
    prov << "material." << m << ".model = " << sc.materials[m].model->info().name << "\n";
    prov << "material." << m << ".model_crc32 = " << crc_text(sc.materials[m].model_text) << "\n";
  }
  if (sc.atmosphere) {
    prov << "atmosphere_file = " << std::filesystem::absolute(sc.atmosphere_file).string() << "\n";
    prov << "atmosphere_crc32 = " << crc_text(sc.atmosphere_text) << "\n";
  }
  if (sc.site) {
    prov << "site_file = " << std::filesystem::absolute(sc.site_file).string() << "\n";
    for (const auto& name : sc.site->absent) prov << "site_absent_material = " << name << "\n";
  }
  prov << "budget_bt_K = " << sc.budget_bt_K << "\n";
  prov << "budget_relative_radiance = " << sc.budget_relative_radiance << "\n";
  prov << "achieved_worst_bt_K = " << r.error.worst_bt_K << "\n";
  prov << "achieved_rms_bt_K = " << r.error.rms_bt_K() << "\n";
  prov << "achieved_worst_rel_radiance = " << r.error.worst_rel_radiance << "\n";
  prov << "achieved_n_samples = " << r.error.n_samples << "\n";
  prov << "achieved_kernel_path = " << rt::kernel_path_name(rt::best_kernel_path()) << "\n";
  prov << "meets_budget = "
       << (!r.measured      ? "not measured"
           : r.meets_budget ? "true"
                            : "false")
       << "\n";
  w.add_text("PROV", prov.str());
  w.add_text("SCENE", sc.text);
  for (std::size_t m = 0; m < sc.materials.size(); ++m)
    w.add_text("MODEL." + std::to_string(m), sc.materials[m].model_text);
  w.add_text("REPORT", r.report);
  w.write(path);
}

}  // namespace brdf::bake
