#pragma once
// Parts of the common microfacet BRDF form, eq 38 / Table 3.1 of the seed:
//
//     f_r = rho_s * P * sigma * D * F * G  +  rho_v * V  +  rho_d / pi
//
// Each part is a small pure function; the named models (lut/physics/microfacet_models.cpp)
// are compositions of them. Fresnel F lives in lut/physics/fresnel.h.
//
// Conventions (see geometry.h): local surface frame, z = macro-surface normal; w_i points to
// the source, w_s to the observer; phi_i = 0 for isotropic materials and in-plane forward
// scatter is phi_s = 180 deg. theta_h, theta_d are the half/difference angles (eqs 33-35)
// taken from ScatterGeometry, which computes them robustly from vectors. Anisotropic
// distributions use phi_h, the azimuth of the half vector in the surface frame (x axis =
// the material's first principal direction). Angles are radians. Index n + i*kappa, kappa >= 0.
//
// Units: distributions D are densities of facet normals per steradian (1/sr); the normalized
// ones obey eq 41,  int_0^2pi int_0^pi/2 D cos(theta_h) sin(theta_h) dtheta_h dphi_h = 1.
// sigma, G, P are dimensionless except where stated; V is 1/sr.
//
// Evaluation takes cosines and sines of theta_h rather than tan(theta_h): tan is infinite at
// theta_h = 90 deg while every distribution has a finite limit there.
#include <vector>

#include "lut/physics/fresnel.h"
#include "lut/physics/geometry.h"

namespace brdf::phys {

// Horizon guard of every surface term. sigma (eq 37) diverges as cos(theta_i) or
// cos(theta_s) -> 0; the seed (section 3.4) takes "no surface reflection at theta = 90 deg".
// A direction whose cosine is below this value is on the horizon for the surface terms, which
// then return 0. The value keeps every surface term finite in double precision
// (sigma <= 2.5e59; with the parameter ranges of the models every D stays below ~1e63) and
// changes nothing for directions more than 1e-30 rad (6e-29 deg) away from the horizon.
inline constexpr double kHorizonCosine = 1e-30;

// ---------------------------------------------------------------------------------------
// Distributions D (1/sr)
// ---------------------------------------------------------------------------------------

// eq 42, cosine lobe: (k+2)/(2 pi) cos^k(theta_h). Normalized (eq 41) for k >= 0.
double cosine_lobe_D(double cos_theta_h, double sin_theta_h, double k);

// eq 43, Beckmann: exp(-tan^2(theta_h)/m^2) / (pi m^2 cos^4(theta_h)). Normalized. m > 0 is
// the rms facet slope. Evaluated in log form: no overflow or 0/0 near theta_h = 90 deg
// (limit 0), and exp underflows cleanly to 0 far from a narrow peak.
double beckmann_D(double cos_theta_h, double sin_theta_h, double m);

// eq 44, Priest's Gaussian: eq 43 with m = sigma_g sqrt(2). Normalized.
double gaussian_D(double cos_theta_h, double sin_theta_h, double sigma_g);

// eq 45, Wellems' Hyper-Cauchy with width s > 0 and shape q > 1 (q = 3/2 is Cauchy).
// Normalized for every q > 1; as q -> 1 the factor (q - 1) -> 0 and the mass moves to
// theta_h -> 90 deg. For q < 2, D grows like cos(theta_h)^(2q - 4) towards theta_h = 90 deg
// (an integrable singularity: D cos(theta_h) sin(theta_h) is integrable for q > 1).
// Guards: cos(theta_h) is clamped at kHyperCauchyMinCos (below it the value would overflow;
// this changes D only within 1e-150 rad of 90 deg), and cos(theta_h) = 0, reachable only
// with both directions on the horizon where every surface term is 0, returns 0.
inline constexpr double kHyperCauchyMinCos = 1e-150;
double hyper_cauchy_D(double cos_theta_h, double sin_theta_h, double s, double q);

// eq 46, the modified Cauchy distribution of the modified Beard-Maxwell model,
// B / (cos(theta_h) (s^2 + tan^2(theta_h))), written B cos / (s^2 cos^2 + sin^2).
// NOT normalized (the subscript u of the seed): B sets the amplitude (1/sr), s the width.
double modified_cauchy_D(double cos_theta_h, double sin_theta_h, double B, double s);

// eq 47, the bistatic-scan distribution of the original Beard-Maxwell model:
// D_s(theta_h) = 4 rho_fs(theta_h, 0) cos^2(theta_h) / F(0), from a tabulated in-plane
// bistatic scan rho_fs (1/sr) measured at theta_d = 0 for theta_h from 0 to 90 deg, and the
// Fresnel reflectance at normal incidence F(0). Linear interpolation in theta_h between nodes.
class BistaticDistribution {
 public:
  // theta_h_rad strictly increasing, first node 0 and last node pi/2 (within 1e-9 rad);
  // rho_fs_per_sr finite and >= 0, same length (>= 2); 0 < F0 <= 1. InputError otherwise.
  BistaticDistribution(std::vector<double> theta_h_rad, std::vector<double> rho_fs_per_sr,
                       double F0);
  // theta_h outside [0, pi/2] (rounding) is clamped to the table.
  double D(double theta_h_rad) const;

 private:
  std::vector<double> theta_h_rad_, rho_fs_per_sr_;
  double F0_;
};

// eq 48, Trowbridge-Reitz elliptical distribution 1 / (c^2 cos^2 + sin^2), 0 < c < 1.
// NOT normalized (dimensionless); the Sandford-Robertson model normalizes it with N_e (eq 63).
double trowbridge_reitz_D_unnormalized(double cos_theta_h, double sin_theta_h, double c);

// The squared Trowbridge-Reitz form 1 / (c^2 cos^2 + sin^2)^2 (dimensionless, NOT normalized).
// This is the form that N_e of eq 63 normalizes exactly (see sandford_robertson_Ne).
double trowbridge_reitz_squared_D_unnormalized(double cos_theta_h, double sin_theta_h, double c);

// The squared Trowbridge-Reitz form normalized by eq 41: c^2 / (pi (c^2 cos^2 + sin^2)^2)
// (hand integration: int 2 pi cos sin / (c^2 cos^2 + sin^2)^2 dtheta = pi / c^2).
double trowbridge_reitz_D(double cos_theta_h, double sin_theta_h, double c);

// eq 49, anisotropic Beckmann (Ward) with slopes m_x, m_y along phi_h = 0 and 90 deg.
// Normalized; reduces to eq 43 for m_x = m_y.
double beckmann_anisotropic_D(double cos_theta_h, double sin_theta_h, double phi_h_rad, double m_x,
                              double m_y);

// eq 50, anisotropic cosine lobe (Ashikhmin-Shirley, exponents shifted by 1 as the seed
// explains in eq 51). Normalized; reduces to eq 42 for k_x = k_y.
double cosine_lobe_anisotropic_D(double cos_theta_h, double sin_theta_h, double phi_h_rad,
                                 double k_x, double k_y);

// Torrance-Sparrow's distribution exp(-c^2 theta_h^2) (eqs 69-71), c in 1/rad. NOT
// normalized (dimensionless); for small theta_h it is the unnormalized Beckmann with c = 1/m.
double torrance_sparrow_D_unnormalized(double theta_h_rad, double c_per_rad);

// ---------------------------------------------------------------------------------------
// Cross-section conversion sigma and geometric attenuation G
// ---------------------------------------------------------------------------------------

// eq 37: sigma = 1 / (4 cos(theta_i) cos(theta_s)); 0 on the horizon (kHorizonCosine).
double cross_section_conversion(double cos_theta_i, double cos_theta_s);

// eq 56 (Blinn, Cook-Torrance):
// G_c = min[1, 2 cos(theta_h) cos(theta_s) / cos(theta_d), 2 cos(theta_h) cos(theta_i) / cos(theta_d)].
// G_c -> 1 at normal incidence and 0 as either direction reaches the horizon. The degenerate
// half vector (w_i = -w_s, both on the horizon) gives 0.
double cook_torrance_G(const ScatterGeometry& g);

// sigma * G_c (eqs 37 x 56) in closed form,
//   min[1/(4 cos_i cos_s), cos_h/(2 cos_d cos_i), cos_h/(2 cos_d cos_s)],
// which stays finite as one direction reaches the horizon (the divergence of sigma cancels
// against G_c), rather than evaluating inf * 0. 0 on the horizon (kHorizonCosine).
// The V-groove function of Torrance-Sparrow (eqs 52-55) is identically G_c (see
// torrance_sparrow_G), so this is also sigma * G_T.
double sigma_times_cook_torrance_G(const ScatterGeometry& g);

// Torrance-Sparrow V-groove geometric attenuation, eqs 52-55.
//
// Projected angles: the groove whose facet normal is h lies in the plane spanned by z and the
// horizontal direction u of h. psi_p is the incidence angle projected into that plane,
// measured from z and positive on the side away from u; theta_p = psi_p + 2 theta_h (eq 55)
// is then the projected scattering angle (positive towards u), because reflection about h
// commutes with projection onto a plane containing h.
//
// Eq 54 as printed, psi_p = atan(cos(pi - asin[sin_s sin(phi_s) sin_d / (sin 2 theta_d sin_h)])
// tan(theta_i)), recovers the relative azimuth of h through asin of sin(phi_h), which folds it
// into [-90, 90] deg, and its argument is 0/0 at exact specular (theta_h = 0) and at exact
// backscatter (theta_d = 0). It is evaluated here in the equivalent unfolded form
// tan(psi_p) = -cos(phi_h - phi_i) tan(theta_i), from the vectors:
//   psi_p = atan2(-(w_i . u), cos(theta_i)),
// finite at theta_i = 90 deg. At theta_h = 0 (u undefined) the limit u = -w_i,xy/|w_i,xy| is
// taken, giving psi_p = theta_p = theta_i (G_T = 1 there for any u).
struct TorranceSparrowAngles {
  double psi_p_rad = 0, theta_p_rad = 0;
};
TorranceSparrowAngles torrance_sparrow_projected_angles(const ScatterGeometry& g);

// eq 53 for the masking side of the groove:
//   A = (sin^2 theta_p - cos^2((theta_p - psi_p)/2)) /
//       (cos^2((theta_p - psi_p)/2) - cos(theta_p - psi_p) sin^2 theta_p).
// The seed prints sin^2 psi_p in the numerator; with it A(specular) = -1 and eq 52 gives
// 2 - sqrt(2) instead of the G_T = 1 the seed itself states for theta_h = 0. With sin^2
// theta_p the pair (52, 53) reduces exactly to the V-groove masking of the scattered ray,
// 2 cos(theta_h) cos(theta_p) / cos(theta_p - theta_h) (derivation in microfacet.cpp).
// The denominator equals cos^2 h cos^2 theta_p + sin^2 h sin^2 theta_p >= 0; it is 0 only
// for theta_h = 0 with theta_p = 90 deg (exact specular on the horizon), where the limit along
// the horizon, complete masking (A = 1), is returned.
double torrance_sparrow_A(double psi_p_rad, double theta_p_rad);

// eq 52, G = 1 - (1 - sqrt(1 - A^2)) / A, with the square printed as A in the seed (with
// sqrt(1 - A) no choice of A gives G = 1, the unmasked value). Evaluated without
// cancellation as 1 - A / (1 + sqrt((1 - A)(1 + A))), which has no 0/0 at A -> 0
// (G -> 1 - A/2). A <= 0: the scattered ray is not masked, G = 1. A >= 1: A = 1 exactly
// when theta_p = 90 deg (complete masking, G = 0); larger values arise only from rounding at
// the horizon or from directions below it, and are clamped to G = 0.
double torrance_sparrow_G_of_A(double A);

// G_T = min(masking, shadowing): masking from A(psi_p, theta_p); shadowing is the masking of
// the reversed path (w_s incident), A(-theta_p, -psi_p). Evaluated from the projected
// components of w_s (whose angle is eq 55's theta_p, tested) and of w_i (angle -psi_p), with
// 1 - A and 1 + A in closed form, so that it keeps full accuracy as theta_p -> 90 deg and is
// exactly symmetric in (w_i, w_s). Equal to 1 at exact specular, 0 on the horizon, and
// identically equal to eq 56 (tested).
double torrance_sparrow_G(const ScatterGeometry& g);

// eq 57 (modified Beard-Maxwell):
// G_bm = (1 + (theta_h/Omega) exp(-2 theta_d / tau)) / (1 + theta_h/Omega), Omega, tau > 0 in
// radians, written r + (1 - r) exp(-2 theta_d/tau) with r = Omega/(Omega + theta_h), which is
// finite for every Omega > 0 and equals 1 at theta_h = 0 or theta_d = 0.
double beard_maxwell_G(double theta_h_rad, double theta_d_rad, double omega_rad, double tau_rad);

// ---------------------------------------------------------------------------------------
// Directional volumetric terms V (1/sr)
// ---------------------------------------------------------------------------------------

// eq 58: V_bm = 2 / (cos(theta_i) + cos(theta_s)). Finite unless both directions are on the
// horizon, where the limit is infinite; it returns 0 there (kHorizonCosine, seed section 3.4).
double beard_maxwell_V(double cos_theta_i, double cos_theta_s);

// eq 59: V_s = F_s(theta_i) F_s(theta_s) / pi with the Sandford-Robertson F_s (eq 40).
double sandford_robertson_V(double cos_theta_i, double cos_theta_s, double b,
                            SandfordRobertsonNormalization norm);

// ---------------------------------------------------------------------------------------
// Pre-factors P
// ---------------------------------------------------------------------------------------

// eq 60 (Ashikhmin-Shirley): (k+1)/(4(k+2)) / (cos(theta_d) max[cos(theta_i), cos(theta_s)])
// (1/sr^0; the 1/cos factors diverge only with both directions on the horizon -> 0 there).
double ashikhmin_shirley_P(const ScatterGeometry& g, double k);

// eq 61 (Ward-Duer): cos^4(theta_h), cancelling the Beckmann normalization.
double ward_duer_P(double cos_theta_h);

// eq 63: N_e(theta_i) = 2c^2 / ((1-c^2) cos_i + (2c^2 + (1-c^2)^2 cos_i^2) /
//                                  sqrt((1-c^2)^2 cos_i^2 + 4c^2)),  0 < c < 1.
// 1/N_e = H(theta_i) = (1/4 pi) int_{w_s in upper hemisphere} D(theta_h) dw_s for the SQUARED
// Trowbridge-Reitz form D = 1/(c^2 cos^2 theta_h + sin^2 theta_h)^2 (checked numerically to
// 1e-10 in the tests; at theta_i = 0 by hand, N_e(0) = c^2 (1 + c^2)), not for eq 48.
double sandford_robertson_Ne(double cos_theta_i, double c);

// eq 62: P_s = N_e(theta_i) / (4 pi cos(theta_s)) [1 - rho_v F_s(theta_i) - epsilon0 F_s(theta_i)]
// (1/sr). 0 on the horizon of w_s (kHorizonCosine).
double sandford_robertson_P(double cos_theta_i, double cos_theta_s, double c, double b,
                            double rho_v, double epsilon0, SandfordRobertsonNormalization norm);

}  // namespace brdf::phys
