#pragma once
// Directional-hemispherical (DHR, eq 28) and hemispherical-directional (HDR, eqs 1, 29)
// reflectance of any BRDF, accurate for specular lobes a fraction of a degree wide with peaks
// of 1e5..1e6 1/sr.
//
// Conventions: local surface frame, z = macro-surface normal; w_i points to the source, w_s to
// the observer; angles in radians; phi_i = 0 and the specular direction at phi_s = 180 deg for
// isotropic materials (any phi is accepted: anisotropic models integrate correctly too).
//
//   DHR(w_i) = int_{z > 0} f(w_i, w_s) cos(theta_s) dw_s          (eq 28)
//   HDR(w_s) = int_{z > 0} f(w_i, w_s) cos(theta_i) dw_i          (eqs 1, 29)
// Reciprocity is NOT assumed: HDR integrates over the incident direction with w_s fixed.
//
// Method.
//  * Models with a lobe (lobe_width_rad > 0) are integrated in half-vector space about the
//    macro normal, where the specular direction is theta_h = 0: for a fixed direction w_f the
//    other direction is w_o = 2 (w_f.h) h - w_f and dw_o = 4 cos(theta_d) dw_h. Only half
//    vectors whose w_o is above the horizon are taken; for each azimuth psi of h (relative to
//    w_f) that is exactly theta_h <= pi/4 + beta/2, beta = atan2(sin(theta_f) cos(psi),
//    cos(theta_f)), so the domain has no internal discontinuity. The inner theta_h integral
//    starts from breakpoints 0, w/4, w/2, w, 2w, 4w, ... (w = lobe_width_rad) and the outer
//    psi integral from quarter turns centred on w_f's azimuth; both are refined by globally
//    adaptive 21-point Gauss-Kronrod quadrature (QUADPACK QAG error heuristic). The inner
//    errors are integrated into the outer error estimate.
//  * Models without a lobe (lobe_width_rad == 0, e.g. Lambertian) are integrated in projected
//    solid angle, u = sin^2(theta), dw cos(theta) = du dphi / 2, where a constant BRDF is a
//    constant integrand: a Lambertian rho_d / pi comes back as rho_d to rounding.
// Accuracy (measured, tests/physics/test_reflectance.cpp), default rel_tol = 1e-9: against
// closed forms (Lambertian; normalized Beckmann with sigma at normal incidence for m = 0.005..2;
// m = 0.005 up to theta_i = 85 deg with peaks of 4e5 1/sr; normalized Phong lobes, n = 1e5)
// the error is below 2e-15, and the tests enforce 1e-10. Against an independent brute-force
// integral the agreement is 2e-11 for wide lobes and 1e-8 (the brute force's own accuracy)
// for m = 0.005 at 85 deg. error_estimate covered the true error in every test. Cost: 4k-20k
// BRDF evaluations per integral (a few ms).
#include <functional>

#include "lut/physics/geometry.h"
#include "lut/physics/model.h"

namespace brdf::phys {

struct ReflectanceOptions {
  double rel_tol = 1e-9;   // requested relative error of the reflectance
  double abs_tol = 1e-13;  // absolute floor (reflectance units, 1)
  // Refinement stops once this many BRDF evaluations are used (converged = false then). The
  // first pass over the initial panels always runs (about 20k evaluations for a 0.005 rad
  // lobe, 5k-10k for wide ones), and the last refinement step may overshoot the cap.
  long max_evaluations = 4'000'000;
};

struct ReflectanceResult {
  double value = 0.0;           // reflectance, 1: coherent + incoherent
  double coherent = 0.0;        // the model's specular delta, in closed form (0 for most models)
  double incoherent = 0.0;      // the integral of the BRDF (eq 28 or 29)
  double error_estimate = 0.0;  // estimated absolute error of value (that of the integral)
  long evaluations = 0;         // BRDF evaluations used
  bool converged = false;       // error_estimate <= max(abs_tol, rel_tol * |value|)
};

// A BRDF at one wavelength as a callable: f(geometry) in 1/sr.
using BrdfFunction = std::function<double(const ScatterGeometry&)>;

// eq 28. lobe_width_rad: the specular lobe's width in theta_h (0 = no lobe); within a factor
// of 3 is enough. theta_i in [0, pi/2]; otherwise (or NaN) InputError.
ReflectanceResult dhr(const BrdfFunction& f, double lobe_width_rad, double theta_i_rad,
                      double phi_i_rad, const ReflectanceOptions& options = {});
// eqs 1, 29 (over incident directions, w_s fixed).
ReflectanceResult hdr(const BrdfFunction& f, double lobe_width_rad, double theta_s_rad,
                      double phi_s_rad, const ReflectanceOptions& options = {});

// The same for a model at one wavelength (lobe width from model.lobe_width_rad), plus the
// model's coherent part (BrdfModel::coherent_reflectance: exp(-g_s) F for the MBK family, whose
// eval() is the incoherent part only): value = coherent + incoherent, the total reflectance.
ReflectanceResult dhr(const BrdfModel& model, double theta_i_rad, double phi_i_rad,
                      double wavelength_um, const ReflectanceOptions& options = {});
ReflectanceResult hdr(const BrdfModel& model, double theta_s_rad, double phi_s_rad,
                      double wavelength_um, const ReflectanceOptions& options = {});

}  // namespace brdf::phys
