#include "lut/bake/check.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>

#include "lut/bake/atmosphere.h"
#include "lut/physics/constants.h"
#include "lut/runtime/kernel.h"

namespace brdf::bake {

using phys::kDegToRad;
using phys::kRadToDeg;

double ErrorStats::rms_bt_K() const {
  return n_samples ? std::sqrt(sum_sq_bt_K / static_cast<double>(n_samples)) : 0.0;
}

double TruthStats::rms_K() const {
  return errors_K.empty() ? 0.0 : std::sqrt(sum_sq_K / static_cast<double>(errors_K.size()));
}
double TruthStats::reference_rms_K() const {
  return errors_K.empty() ? 0.0
                          : std::sqrt(reference_sum_sq_K / static_cast<double>(errors_K.size()));
}
double TruthStats::percentile_K(double p) const {
  if (errors_K.empty()) return 0.0;
  std::vector<float> e = errors_K;
  const std::size_t k = std::min(
      e.size() - 1, static_cast<std::size_t>(std::ceil(p / 100.0 * static_cast<double>(e.size()))) -
                        (p > 0 ? 1 : 0));
  std::nth_element(e.begin(), e.begin() + static_cast<std::ptrdiff_t>(k), e.end());
  return e[k];
}
void TruthStats::merge(const TruthStats& o) {
  if (o.worst_K > worst_K) {
    worst_K = o.worst_K;
    worst_T_K = o.worst_T_K;
    worst_band = o.worst_band;
    worst_material = o.worst_material;
  }
  sum_sq_K += o.sum_sq_K;
  reference_worst_K = std::max(reference_worst_K, o.reference_worst_K);
  reference_sum_sq_K += o.reference_sum_sq_K;
  n_reference_undefined += o.n_reference_undefined;
  errors_K.insert(errors_K.end(), o.errors_K.begin(), o.errors_K.end());
}

void ErrorStats::merge(const ErrorStats& o) {
  truth.merge(o.truth);
  if (o.worst_bt_K > worst_bt_K) worst = o.worst;
  worst_bt_K = std::max(worst_bt_K, o.worst_bt_K);
  sum_sq_bt_K += o.sum_sq_bt_K;
  worst_rel_radiance = std::max(worst_rel_radiance, o.worst_rel_radiance);
  worst_glint = std::max(worst_glint, o.worst_glint);
  worst_lambertian_K = std::max(worst_lambertian_K, o.worst_lambertian_K);
  n_samples += o.n_samples;
  n_saturated += o.n_saturated;
  n_refused += o.n_refused;
  n_outside_flags += o.n_outside_flags;
}

ErrorStats measure_material(const Reference& ref, const rt::CorrectionTable& table, std::size_t m,
                            const CheckOptions& opt) {
  ErrorStats st;
  const rt::Corrector corrector(table, opt.path);
  const std::size_t nb = ref.bands();
  std::mt19937_64 rng(opt.seed * 1000003u + m);
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double ti_lo = table.theta_i_lo, ti_hi = table.theta_i_hi;
  const double ts_lo = table.theta_s_lo, ts_hi = table.theta_s_hi;
  const double T_lo = ref.scene().object_T_lo_K, T_hi = ref.scene().object_T_hi_K;

  // View zeniths: the ends, specular ones (theta_s = theta_i inside both ranges), random.
  std::vector<double> theta_s = {ts_lo, ts_hi};
  const double spec_lo = std::max(ti_lo, ts_lo), spec_hi = std::min(ti_hi, ts_hi);
  if (spec_lo <= spec_hi) {
    theta_s.push_back(spec_lo);
    theta_s.push_back(spec_hi);
    theta_s.push_back(0.5 * (spec_lo + spec_hi));
  }
  while (static_cast<int>(theta_s.size()) < std::max(opt.theta_s_samples, 2))
    theta_s.push_back(ts_lo + (ts_hi - ts_lo) * u01(rng));

  std::vector<float> lp(nb), e(nb), t(nb), gl(nb), d(nb);
  for (const double ts : theta_s) {
    std::vector<double> rho(nb);
    for (std::size_t b = 0; b < nb; ++b) rho[b] = ref.rho_h(m, b, ts);
    struct G {
      double ti, dphi;
    };
    std::vector<G> geoms;
    if (ts >= ti_lo && ts <= ti_hi) geoms.push_back({ts, phys::kPi});  // exact specular
    // The flanks of a specular lobe: in-plane incidences a little off theta_s, and small
    // out-of-plane azimuth offsets, wherever they stay inside the domain.
    for (const double off_deg : {0.3, 0.7, 1.5, 2.5, 4.0, 6.0}) {
      for (const double sign : {-1.0, 1.0}) {
        const double ti = ts + sign * off_deg * kDegToRad;
        if (ti >= ti_lo && ti <= ti_hi) geoms.push_back({ti, phys::kPi});
      }
      if (ts >= ti_lo && ts <= ti_hi && ts > 0)
        geoms.push_back({ts, phys::kPi - off_deg * kDegToRad / std::max(std::sin(ts), 0.05)});
    }
    for (const double ti : {ti_lo, ti_hi})
      for (const double dp : {0.0, 0.5 * phys::kPi, phys::kPi}) geoms.push_back({ti, dp});
    while (static_cast<int>(geoms.size()) < std::max(opt.geometries_per_theta_s, 1))
      geoms.push_back({ti_lo + (ti_hi - ti_lo) * u01(rng), u01(rng) < 0.3
                                                               ? phys::kPi * (1 - 0.05 * u01(rng))
                                                               : phys::kTwoPi * u01(rng)});
    for (const G& g : geoms) {
      const phys::Vec3 wi{std::sin(g.ti), 0.0, std::cos(g.ti)};
      const phys::Vec3 ws{std::sin(ts) * std::cos(g.dphi), std::sin(ts) * std::sin(g.dphi),
                          std::cos(ts)};
      const phys::ScatterGeometry sg = phys::make_scatter_geometry(wi, ws);
      const double wia[3] = {wi.x, wi.y, wi.z}, wsa[3] = {ws.x, ws.y, ws.z};
      const rt::PixelGeometry pg = rt::prepare_geometry(wia, wsa);
      std::vector<double> ls(nb), cos_f(nb, 0.0);
      for (std::size_t b = 0; b < nb; ++b) ls[b] = ref.solar(m, b, sg);
      if (opt.truth != nullptr && sg.cos_theta_i > 0)
        for (std::size_t b = 0; b < nb; ++b)
          cos_f[b] =
              sg.cos_theta_i * ref.scene().materials[m].model->eval(sg, ref.band(b).band.center_um);
      std::vector<double> temps = {T_lo, T_hi};
      while (static_cast<int>(temps.size()) < std::max(opt.temperatures, 1))
        temps.push_back(T_lo + (T_hi - T_lo) * u01(rng));
      for (const double T : temps) {
        for (std::size_t b = 0; b < nb; ++b)
          lp[b] = static_cast<float>(opt.truth ? opt.truth->radiance(b, cos_f[b], rho[b], T)
                                               : ref.forward(b, ls[b], rho[b], T));
        const std::uint32_t flags =
            corrector.correct_pixel(lp, pg, static_cast<std::uint32_t>(m), {e, t, gl, d});
        if (flags & rt::kFlagOutsideDomain) ++st.n_outside_flags;
        for (std::size_t b = 0; b < nb; ++b) {
          // Saturated, recorded or predicted: the sun's mirror image (coherent part) saturates
          // the band in the reference as in the kernel (lut/runtime/coherent_glint.h).
          if (lp[b] >= static_cast<float>(ref.band(b).sat) || ref.coherent_saturates(m, b, sg)) {
            ++st.n_saturated;
            continue;
          }
          const Reference::Inverse r = ref.invert(b, lp[b], ls[b], rho[b], sg.cos_theta_i);
          if (!std::isfinite(t[b]) || !std::isfinite(e[b])) {
            ++st.n_refused;
            continue;
          }
          if (opt.truth != nullptr) {
            // The table and the band model against the sample's true temperature.
            const double et = std::abs(static_cast<double>(t[b]) - T);
            const double er = std::abs(r.temperature_K - T);
            TruthStats& ts = st.truth;
            ts.errors_K.push_back(static_cast<float>(et));
            ts.sum_sq_K += et * et;
            if (std::isfinite(er)) {
              ts.reference_sum_sq_K += er * er;
              ts.reference_worst_K = std::max(ts.reference_worst_K, er);
            } else {
              ++ts.n_reference_undefined;  // the band model finds no emission (L_e <= 0)
            }
            if (et > ts.worst_K) {
              ts.worst_K = et;
              ts.worst_T_K = T;
              ts.worst_band = b;
              ts.worst_material = m;
            }
          }
          const double err = std::abs(static_cast<double>(t[b]) - r.temperature_K);
          ++st.n_samples;
          st.sum_sq_bt_K += err * err;
          if (err > st.worst_bt_K) {
            st.worst_bt_K = err;
            st.worst = {m,
                        b,
                        g.ti * kRadToDeg,
                        ts * kRadToDeg,
                        g.dphi * kRadToDeg,
                        T,
                        r.temperature_K,
                        static_cast<double>(t[b])};
          }
          st.worst_rel_radiance =
              std::max(st.worst_rel_radiance,
                       std::abs(static_cast<double>(e[b]) - r.emission) / std::abs(r.emission));
          st.worst_glint = std::max(st.worst_glint, std::abs(static_cast<double>(gl[b]) - r.glint));
          if (std::isfinite(d[b]) && std::isfinite(r.lambertian_delta_K))
            st.worst_lambertian_K = std::max(
                st.worst_lambertian_K, std::abs(static_cast<double>(d[b]) - r.lambertian_delta_K));
        }
      }
    }
  }
  return st;
}

ErrorStats measure_table(const Reference& ref, const rt::CorrectionTable& table,
                         const CheckOptions& opt, std::vector<ErrorStats>* per_material) {
  ErrorStats all;
  for (std::size_t m = 0; m < table.materials.size(); ++m) {
    const ErrorStats e = measure_material(ref, table, m, opt);
    if (per_material) per_material->push_back(e);
    all.merge(e);
  }
  return all;
}

std::string describe(const ErrorStats& e) {
  std::ostringstream os;
  os.precision(3);
  os << "worst " << e.worst_bt_K << " K, rms " << e.rms_bt_K() << " K, worst relative radiance "
     << e.worst_rel_radiance << ", worst glint fraction " << e.worst_glint
     << ", worst Lambertian difference " << e.worst_lambertian_K << " K over " << e.n_samples
     << " band samples";
  if (e.n_saturated) os << " (" << e.n_saturated << " saturated, flagged)";
  if (e.worst_bt_K > 0)
    os << "; worst at band " << e.worst.band << ", theta_i " << e.worst.theta_i_deg
       << " deg, theta_s " << e.worst.theta_s_deg << " deg, dphi " << e.worst.dphi_deg << " deg, "
       << e.worst.T_K << " K (reference " << e.worst.reference << " K, runtime " << e.worst.runtime
       << " K)";
  if (e.n_refused) os << "; " << e.n_refused << " REFUSED";
  if (e.n_outside_flags) os << "; " << e.n_outside_flags << " in-domain pixels flagged outside";
  return os.str();
}

std::string describe(const TruthStats& t) {
  std::ostringstream os;
  os.precision(3);
  os << "table vs full-resolution truth: worst " << t.worst_K << " K, rms " << t.rms_K()
     << " K, 95th percentile " << t.percentile_K(95) << " K over " << t.errors_K.size()
     << " band samples";
  if (t.worst_K > 0)
    os << " (worst at material " << t.worst_material << ", band " << t.worst_band << ", "
       << t.worst_T_K << " K)";
  os << "; band model alone (double precision): worst " << t.reference_worst_K << " K, rms "
     << t.reference_rms_K() << " K";
  if (t.n_reference_undefined)
    os << " (" << t.n_reference_undefined << " samples where it finds no emission)";
  return os.str();
}

}  // namespace brdf::bake
