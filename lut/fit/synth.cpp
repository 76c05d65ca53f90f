#include "lut/fit/synth.h"

#include <algorithm>
#include <cmath>

#include "lut/physics/constants.h"
#include "lut/physics/geometry.h"

namespace brdf::fit {

using phys::kDegToRad;

double RandomStream::uniform() {
  // The top 53 bits of one 64-bit draw, scaled to [0, 1).
  return static_cast<double>(engine_() >> 11) * 0x1.0p-53;
}

double RandomStream::normal() {
  // Box-Muller; 1 - u is in (0, 1], so the logarithm is finite.
  const double u1 = 1.0 - uniform();
  const double u2 = uniform();
  return std::sqrt(-2.0 * std::log(u1)) * std::cos(phys::kTwoPi * u2);
}

double casi_relative_uncertainty(double theta_i_deg, double signed_theta_s_deg,
                                 const CasiUncertaintyModel& u) {
  // Guard: eq 136 diverges at the specular direction (theta = 0); the offset is clamped to the
  // smallest step CASI measured (Table 4.1's first row).
  const double offset_deg = std::max(std::fabs(signed_theta_s_deg - theta_i_deg), u.min_offset_deg);
  const double theta = offset_deg * kDegToRad;
  const double R = u.distance_m, dy = u.aperture_offset_m;
  // eq 136, first term: (m/theta)^2 (acos(R cos(theta) / sqrt(dy^2 + R^2)) - theta)^2, with the
  // angle difference written as asin(cos(theta) dy^2 / ((sqrt(dy^2 + R^2 sin^2) + R sin) L)),
  // L = sqrt(dy^2 + R^2): the same value without the cancellation of acos(...) - theta.
  const double s = std::sin(theta), c = std::cos(theta);
  const double L = std::hypot(dy, R);
  const double shift = std::asin(c * dy * dy / ((std::hypot(dy, R * s) + R * s) * L));
  const double misalignment = (u.log_slope / theta) * shift;
  // eq 136, second term: 2 NL^2.
  const double nonlinearity_sq = 2.0 * u.nonlinearity * u.nonlinearity;
  // eq 136, third term: (2 dr/r)^2; the aperture in use depends on the offset from specular.
  const double dr_r =
      offset_deg <= u.near_specular_deg ? u.aperture_rel_error_near : u.aperture_rel_error_far;
  const double aperture = 2.0 * dr_r;
  // Solid angle pi r^2 / R^2: the distance uncertainty R = 50 +- 0.5 cm enters as 2 dR/R.
  const double distance = 2.0 * u.distance_error_m / R;
  // eq 136, fourth term: (dtheta_s sin(theta_s) / cos(theta_s))^2.
  const double ts = std::fabs(signed_theta_s_deg) * kDegToRad;
  const double pointing = u.theta_s_error_deg * kDegToRad * std::tan(ts);
  const double rel_sq = misalignment * misalignment + nonlinearity_sq + aperture * aperture +
                        distance * distance + pointing * pointing;
  // f = f_s + f_p (eq 135): independent errors of the two add in quadrature, x sqrt(2).
  return std::sqrt(rel_sq) * (u.s_plus_p ? std::sqrt(2.0) : 1.0);
}

std::vector<Measurement> scan_geometry(const ScanPlan& plan) {
  std::vector<Measurement> out;
  for (double w : plan.wavelengths_um) {
    for (double ti : plan.theta_i_deg) {
      std::vector<double> ts;
      const int n =
          static_cast<int>(std::floor(plan.theta_s_max_deg / plan.coarse_step_deg + 1e-9));
      for (int k = -n; k <= n; ++k) ts.push_back(k * plan.coarse_step_deg);
      for (double o : plan.near_specular_offsets_deg) {
        ts.push_back(ti + o);
        ts.push_back(ti - o);
      }
      std::sort(ts.begin(), ts.end());
      double last = -1e9;
      for (double t : ts) {
        if (t - last < 1e-9) continue;  // duplicates of the coarse grid
        last = t;
        if (std::fabs(t) > plan.theta_s_max_deg || std::fabs(t) >= 90.0) continue;
        // The receiver arm blocks the incident beam around backscatter (-theta_i).
        if (std::fabs(t + ti) < plan.occultation_half_width_deg) continue;
        Measurement m;
        m.wavelength_um = w;
        m.theta_i_deg = ti;
        m.phi_i_deg = 0.0;
        m.theta_s_deg = std::fabs(t);
        m.phi_s_deg = t >= 0.0 ? 180.0 : 0.0;
        m.brdf_per_sr = 0.0;
        out.push_back(m);
      }
    }
  }
  return out;
}

std::vector<Measurement> synthesize_scan(const phys::BrdfModel& model, const ScanPlan& plan) {
  std::vector<Measurement> rows = scan_geometry(plan);
  RandomStream rng(plan.seed);
  const double floor = plan.noise_floor_per_sr;
  for (auto& m : rows) {
    const double f = model.eval(
        phys::scatter_geometry_deg(m.theta_i_deg, m.phi_i_deg, m.theta_s_deg, m.phi_s_deg),
        m.wavelength_um);
    const double signed_ts = m.phi_s_deg == 180.0 ? m.theta_s_deg : -m.theta_s_deg;
    const double rel = casi_relative_uncertainty(m.theta_i_deg, signed_ts, plan.uncertainty);
    double y = f;
    if (plan.noise) {
      const double z1 = rng.normal(), z2 = rng.normal();
      y = std::max(f * (1.0 + rel * z1) + floor * z2, floor);
    }
    m.brdf_per_sr = y;
    m.sigma_per_sr = std::hypot(rel * y, floor);
    if (!(m.sigma_per_sr > 0.0)) m.sigma_per_sr = rel * std::max(y, 1e-300);
  }
  return rows;
}

}  // namespace brdf::fit
