#include "lut/physics/reflectance.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <sstream>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"

namespace brdf::phys {

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();

// 21-point Kronrod rule and its embedded 10-point Gauss rule on [-1, 1] (QUADPACK qk21;
// Piessens et al. 1983). kXgk[1], kXgk[3], ... are the Gauss nodes; kXgk[10] = 0.
constexpr std::array<double, 11> kXgk = {
    0.995657163025808080735527280689003, 0.973906528517171720077964012084452,
    0.930157491355708226001207180059508, 0.865063366688984510732096688423493,
    0.780817726586416897063717578345042, 0.679409568299024406234327365114874,
    0.562757134668604683339000099272694, 0.433395394129247190799265943165784,
    0.294392862701460198131126603103866, 0.148874338981631210884826001129720,
    0.000000000000000000000000000000000};
constexpr std::array<double, 11> kWgk = {
    0.011694638867371874278064396062192, 0.032558162307964727478818972459390,
    0.054755896574351996031381300244580, 0.075039674810919952767043140916190,
    0.093125454583697605535065465083366, 0.109387158802297641899210590325805,
    0.123491976262065851077958109831074, 0.134709217311473325928054001771707,
    0.142775938577060080797094273138717, 0.147739104901338491374841515972068,
    0.149445554002916905664936468389821};
constexpr std::array<double, 5> kWg = {
    0.066671344308688137593568809893332, 0.149451349150580593145776339657697,
    0.219086362515982043995534934228163, 0.269266719309996355091226921569469,
    0.295524224714752870173892994651338};

// An integrand value together with the error already in it (an inner integral's estimate).
struct Sample {
  double value = 0.0;
  double error = 0.0;
};

struct Segment {
  double a = 0.0, b = 0.0, value = 0.0, error = 0.0;
};

// Shared evaluation budget of one reflectance integral (counts BRDF evaluations).
struct Budget {
  long used = 0;
  long max = 0;
  bool exhausted() const { return used >= max; }
};

// One 21-point Gauss-Kronrod panel with the QUADPACK error heuristic; the integrand's own
// errors (nested integrals) are integrated with the Kronrod weights and added.
template <class F>
Segment gk21_panel(F& f, double a, double b) {
  const double c = 0.5 * (a + b), h = 0.5 * (b - a);
  std::array<double, 21> fv{};
  double inner_err = 0.0;
  double resk = 0.0, resg = 0.0, resabs = 0.0;
  const Sample s0 = f(c);
  fv[10] = s0.value;
  resk = kWgk[10] * s0.value;
  resabs = kWgk[10] * std::fabs(s0.value);
  inner_err = kWgk[10] * s0.error;
  for (int j = 0; j < 10; ++j) {
    const double dx = h * kXgk[j];
    const Sample lo = f(c - dx), hi = f(c + dx);
    fv[j] = lo.value;
    fv[20 - j] = hi.value;
    resk += kWgk[j] * (lo.value + hi.value);
    resabs += kWgk[j] * (std::fabs(lo.value) + std::fabs(hi.value));
    inner_err += kWgk[j] * (lo.error + hi.error);
    if (j % 2 == 1) resg += kWg[j / 2] * (lo.value + hi.value);
  }
  const double reskh = 0.5 * resk;
  double resasc = 0.0;
  for (int j = 0; j < 21; ++j) resasc += kWgk[j < 11 ? j : 20 - j] * std::fabs(fv[j] - reskh);
  const double ah = std::fabs(h);
  resasc *= ah;
  resabs *= ah;
  double err = std::fabs((resk - resg) * h);
  if (resasc != 0.0 && err != 0.0)
    err = resasc * std::fmin(1.0, std::pow(200.0 * err / resasc, 1.5));
  if (resabs > std::numeric_limits<double>::min() / (50.0 * kEps))
    err = std::fmax(50.0 * kEps * resabs, err);
  return {a, b, resk * h, err + ah * inner_err};
}

struct Adaptive {
  double value = 0.0;
  double error = 0.0;
  bool converged = false;
};

// Globally adaptive Gauss-Kronrod (QAG): bisect the panel with the largest error until the
// summed error meets max(abs_tol, rel_tol |value|), the budget runs out, or panels reach the
// width where a bisection no longer changes the nodes.
template <class F>
Adaptive integrate_adaptive(F&& f, const std::vector<double>& breakpoints, double abs_tol,
                            double rel_tol, Budget& budget) {
  const auto by_error = [](const Segment& x, const Segment& y) { return x.error < y.error; };
  std::vector<Segment> heap;
  for (std::size_t k = 0; k + 1 < breakpoints.size(); ++k) {
    if (!(breakpoints[k + 1] > breakpoints[k])) continue;
    heap.push_back(gk21_panel(f, breakpoints[k], breakpoints[k + 1]));
  }
  std::make_heap(heap.begin(), heap.end(), by_error);
  Adaptive out;
  for (;;) {
    out.value = 0.0;
    out.error = 0.0;
    for (const auto& s : heap) {
      out.value += s.value;
      out.error += s.error;
    }
    const double target = std::fmax(abs_tol, rel_tol * std::fabs(out.value));
    if (out.error <= target) {
      out.converged = true;
      return out;
    }
    if (heap.empty() || budget.exhausted()) return out;
    std::pop_heap(heap.begin(), heap.end(), by_error);
    const Segment worst = heap.back();
    const double mid = 0.5 * (worst.a + worst.b);
    // Guard: a panel too narrow to bisect in double precision cannot be improved; its error
    // is then rounding, and the integral is returned as not converged.
    if (!(mid > worst.a && mid < worst.b) ||
        (worst.b - worst.a) <= 64.0 * kEps * std::fmax(std::fabs(worst.a), std::fabs(worst.b)))
      return out;
    heap.pop_back();
    heap.push_back(gk21_panel(f, worst.a, mid));
    std::push_heap(heap.begin(), heap.end(), by_error);
    heap.push_back(gk21_panel(f, mid, worst.b));
    std::push_heap(heap.begin(), heap.end(), by_error);
  }
}

void validate_direction(const char* what, double theta_rad, double phi_rad) {
  if (std::isnan(theta_rad) || std::isnan(phi_rad) || !std::isfinite(phi_rad) || theta_rad < 0.0 ||
      theta_rad > kPi / 2) {
    std::ostringstream os;
    os.precision(10);
    os << "reflectance: " << what << " = " << theta_rad * kRadToDeg << " deg (phi "
       << phi_rad * kRadToDeg << " deg) must be in [0, 90] deg";
    throw InputError(os.str());
  }
}

// Integral over the hemisphere of the "other" direction w_o of f(w_i, w_s) cos(theta_o) dw_o,
// the fixed direction w_f being w_i (DHR) or w_s (HDR).
ReflectanceResult hemisphere_integral(const BrdfFunction& f, double lobe_width_rad,
                                      double theta_f_rad, double phi_f_rad, bool fixed_is_incident,
                                      const ReflectanceOptions& options) {
  const double ct_f = std::cos(theta_f_rad), st_f = std::sin(theta_f_rad);
  // Exact horizon for theta = pi/2 given in radians (cos(pi/2) = 6e-17 otherwise).
  const Vec3 wf = theta_f_rad == kPi / 2
                      ? Vec3{std::cos(phi_f_rad), std::sin(phi_f_rad), 0.0}
                      : Vec3{st_f * std::cos(phi_f_rad), st_f * std::sin(phi_f_rad), ct_f};
  Budget budget{0, options.max_evaluations};
  const double rel_tol = std::fmax(options.rel_tol, 16.0 * kEps);
  const double abs_tol = std::fmax(options.abs_tol, 0.0);
  // The inner integrals carry a quarter of the relative budget (their errors are integrated
  // into the outer estimate); BRDFs are >= 0 so relative inner accuracy is relative overall.
  const double inner_rel = 0.25 * rel_tol;
  const double inner_abs = abs_tol / (8.0 * kPi);

  const auto brdf = [&](Vec3 wo) {
    ++budget.used;
    const ScatterGeometry g =
        fixed_is_incident ? make_scatter_geometry(wf, wo) : make_scatter_geometry(wo, wf);
    return f(g);
  };

  std::vector<double> outer_breaks;
  for (int q = -2; q <= 2; ++q) outer_breaks.push_back(q * 0.5 * kPi);
  Adaptive outer;

  if (lobe_width_rad > 0.0 && std::isfinite(lobe_width_rad)) {
    // Half-vector parameterization about the macro normal (theta_h = 0 is specular).
    outer = integrate_adaptive(
        [&](double psi) -> Sample {
          const double cpsi = std::cos(psi);
          // Upper limit of theta_h for which w_o is above the horizon (see reflectance.h).
          const double beta = std::atan2(st_f * cpsi, ct_f);
          const double theta_h_max = 0.25 * kPi + 0.5 * beta;
          if (!(theta_h_max > 0.0)) return {};
          std::vector<double> breaks{0.0};
          for (double t = 0.25 * lobe_width_rad; t < theta_h_max; t *= 2.0) breaks.push_back(t);
          breaks.push_back(theta_h_max);
          const double phi_h = phi_f_rad + psi;
          const double cph = std::cos(phi_h), sph = std::sin(phi_h);
          const Adaptive inner = integrate_adaptive(
              [&](double theta_h) -> Sample {
                const double sth = std::sin(theta_h), cth = std::cos(theta_h);
                const Vec3 h{sth * cph, sth * sph, cth};
                const double cos_d = dot(wf, h);  // cos(theta_d) = w_f . h
                Vec3 wo = (2.0 * cos_d) * h - wf;
                // Guard: rounding can put w_o a few ulp below the horizon at theta_h_max;
                // the model contract needs z >= 0, and the cos(theta_o) weight is 0 there.
                if (wo.z < 0.0) wo.z = 0.0;
                // eq 28 / 29 with dw_o = 4 cos(theta_d) dw_h, dw_h = sin(theta_h) dtheta_h dphi_h
                return {brdf(wo) * wo.z * 4.0 * cos_d * sth, 0.0};
              },
              breaks, inner_abs, inner_rel, budget);
          return {inner.value, inner.error};
        },
        outer_breaks, abs_tol, rel_tol, budget);
  } else {
    // No lobe: spherical coordinates of w_o, dw_o cos(theta_o) = cos sin dtheta dphi. A
    // constant BRDF gives the entire function sin(2 theta) / 2, integrated to rounding.
    const std::vector<double> theta_breaks{0.0, 0.25 * kPi, 0.5 * kPi};
    outer = integrate_adaptive(
        [&](double psi) -> Sample {
          const double phi = phi_f_rad + psi;
          const double cp = std::cos(phi), sp = std::sin(phi);
          const Adaptive inner = integrate_adaptive(
              [&](double theta) -> Sample {
                const double st = std::sin(theta), ct = std::cos(theta);
                const Vec3 wo{st * cp, st * sp, ct};
                // eq 28 / 29 in spherical coordinates
                return {brdf(wo) * ct * st, 0.0};
              },
              theta_breaks, inner_abs, inner_rel, budget);
          return {inner.value, inner.error};
        },
        outer_breaks, abs_tol, rel_tol, budget);
  }

  ReflectanceResult r;
  r.value = outer.value;
  r.incoherent = outer.value;
  r.error_estimate = outer.error;
  r.evaluations = budget.used;
  r.converged = outer.converged && outer.error <= std::fmax(abs_tol, rel_tol * std::fabs(r.value));
  return r;
}

// Adds the closed-form coherent share to an integral of the incoherent BRDF; convergence is
// judged against the total (the integral's error is the only error).
ReflectanceResult with_coherent_part(ReflectanceResult r, double coherent,
                                     const ReflectanceOptions& options) {
  r.coherent = coherent;
  r.value = coherent + r.incoherent;
  const double rel_tol = std::fmax(options.rel_tol, 16.0 * kEps);
  r.converged =
      r.converged || r.error_estimate <= std::fmax(options.abs_tol, rel_tol * std::fabs(r.value));
  return r;
}

}  // namespace

ReflectanceResult dhr(const BrdfFunction& f, double lobe_width_rad, double theta_i_rad,
                      double phi_i_rad, const ReflectanceOptions& options) {
  validate_direction("theta_i", theta_i_rad, phi_i_rad);
  return hemisphere_integral(f, lobe_width_rad, theta_i_rad, phi_i_rad, true, options);
}

ReflectanceResult hdr(const BrdfFunction& f, double lobe_width_rad, double theta_s_rad,
                      double phi_s_rad, const ReflectanceOptions& options) {
  validate_direction("theta_s", theta_s_rad, phi_s_rad);
  return hemisphere_integral(f, lobe_width_rad, theta_s_rad, phi_s_rad, false, options);
}

ReflectanceResult dhr(const BrdfModel& model, double theta_i_rad, double phi_i_rad,
                      double wavelength_um, const ReflectanceOptions& options) {
  validate_direction("theta_i", theta_i_rad, phi_i_rad);
  const double width = model.lobe_width_rad(wavelength_um, theta_i_rad);
  ReflectanceResult r = dhr([&](const ScatterGeometry& g) { return model.eval(g, wavelength_um); },
                            width, theta_i_rad, phi_i_rad, options);
  return with_coherent_part(r, model.coherent_reflectance(theta_i_rad, wavelength_um), options);
}

ReflectanceResult hdr(const BrdfModel& model, double theta_s_rad, double phi_s_rad,
                      double wavelength_um, const ReflectanceOptions& options) {
  validate_direction("theta_s", theta_s_rad, phi_s_rad);
  // The lobe is centred where theta_i = theta_s (specular), so the width at theta_s is used.
  const double width = model.lobe_width_rad(wavelength_um, theta_s_rad);
  ReflectanceResult r = hdr([&](const ScatterGeometry& g) { return model.eval(g, wavelength_um); },
                            width, theta_s_rad, phi_s_rad, options);
  // The delta mirrors w_s to w_i = mirror(w_s): its HDR share is the same function at theta_s.
  return with_coherent_part(r, model.coherent_reflectance(theta_s_rad, wavelength_um), options);
}

}  // namespace brdf::phys
