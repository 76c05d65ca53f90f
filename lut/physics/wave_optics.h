#pragma once
// Scalar wave optics (seed section 3.8 and chapter VI): the polarization factor Q
// (eqs 100-104), the Modified Beckmann-Kirchhoff (MBK) BRDF (eq 113) with its renormalization
// K (eq 114), its polished (eq 141) and very rough (eq 142) limits, their microfacet-coordinate
// rewrites (eqs 158-160), the S factor (eqs 149, 155), Beckmann's F_bk^2 (eqs 107, 154), the
// roughness g (eq 110), the sigma_g limits (eqs 147, 153) and the Q-based Cook-Torrance form
// (eq 156).
//
// Conventions (see geometry.h):
//  * Local frame, z = macro-surface normal; w_i towards the source, w_s towards the observer.
//    phi_i = 0 and in-plane forward scatter (specular) is phi_s = 180 deg. Eqs 98 and 100-103
//    are written with phi_s - pi; here cos(phi_s - pi) = -cos_dphi, sin(phi_s - pi) = -sin_dphi
//    with cos_dphi, sin_dphi from ScatterGeometry.
//  * Index n~ = n + i kappa, kappa >= 0. sqrt(n~^2 - sin^2 theta) is taken on the branch
//    Re >= 0, Im >= 0, the same as fresnel.h (the transmitted wave decays).
//  * Q is for unpolarized incidence and a polarization-insensitive detector:
//    Q = Q_s + Q_p, Q_s = Q_ss + Q_sp, Q_p = Q_ps + Q_pp (first letter: incident polarization).
//  * Direction cosines: the lobe of eq 113 lives in the plane of (w_s.x, w_s.y); eta_r (eq 99)
//    is the distance from the specular point (-sin theta_i, 0) = ScatterGeometry::eta_r. The
//    seed's centre (0, sin theta_i) of eq 98 is the same point in its rotated axes.
//  * Lengths (sigma_s, l_c, lambda) in micrometres; BRDF in 1/sr; angles in radians.
//
// BRDF from the angle spread function (DECISION): the seed defines the ASF f_a of eq 113 to
// equal the BRDF when F = 1; Q -> 2F at the specular direction, so the BRDF is f = f_a * Q / 2.
// The seed's printed eqs 141-142 (and 158-160) multiply the ASF by Q (or 2F/S) and so carry an
// extra factor 2 that would make a perfect conductor reflect twice the incident energy; every
// BRDF below is therefore HALF the printed formula. With this choice the total scatter of the
// renormalized series is F (1 - exp(-g0)) for a narrow lobe (tested to 1e-3), the specular beam
// taking F exp(-g0), as energy demands (broad rough lobes: see the energy caveat at K).
#include <complex>
#include <cstdint>
#include <memory>

#include "lut/physics/geometry.h"

namespace brdf::phys {

// ---------------------------------------------------------------------------------------------
// Polarization factor (eqs 100-104, Stover)

struct PolarizationFactor {
  double ss = 0, sp = 0, ps = 0, pp = 0;              // eqs 100-103
  double s() const { return ss + sp; }                // s-polarized incidence
  double p() const { return ps + pp; }                // p-polarized incidence
  double total() const { return ss + sp + ps + pp; }  // eq 104
};

// eqs 100-103. Q = 2F(theta_i) at exact specular; Q_sp = Q_ps = 0 in the plane of incidence;
// Q(w_i, w_s) = Q(w_s, w_i). Finite at cos theta = 0. For n~ = 1 exactly (no interface) every
// term is 0 (the denominators vanish at grazing, the numerator factor n~^2 - 1 everywhere).
PolarizationFactor polarization_factor_terms(const ScatterGeometry& g, std::complex<double> index);

// eq 104.
double polarization_factor(const ScatterGeometry& g, std::complex<double> index);

// ---------------------------------------------------------------------------------------------
// Angular factors relating Q to F (chapter VI)

// eq 149: S = 4 cos_i cos_s cos^4(theta_h) / (cos_i + cos_s)^2, S ~ 2F/Q (exact at specular).
// 0 <= S <= 1. Both directions on the horizon: S = 0 (h_z = 0 so cos theta_h = 0).
double s_factor(const ScatterGeometry& g);

// eq 155: the same S written in microfacet coordinates, cos_i cos_s cos^2(theta_h) /
// cos^2(theta_d) (identical to eq 149 through eq 35, cos_i + cos_s = 2 cos theta_d cos theta_h).
double s_factor_half_angles(const ScatterGeometry& g);

// eq 107 (Beckmann's geometric factor), azimuth as in this project: the bracket
// 1 + cos_i cos_s + sin_i sin_s cos(phi_s) is 1 + w_i.w_s (= 2 at backscatter, F_bk^2 = 1 at
// specular). Not reciprocal. cos_i = 0 (division by cos_i (cos_i + cos_s)): returns +inf
// unless the numerator is 0 too; this function is a diagnostic, never used in a model.
double beckmann_geometric_factor_sq(const ScatterGeometry& g);

// eq 154: F_bk^2 = cos^2(theta_d) / (cos^2(theta_i) cos^2(theta_h)), eq 107 in half angles.
double beckmann_geometric_factor_sq_half_angles(const ScatterGeometry& g);

// ---------------------------------------------------------------------------------------------
// Surface statistics (Gaussian heights, Gaussian autocovariance)

struct MbkSurface {
  double sigma_s_um = 0;  // rms height sigma_s
  double lc_um = 1;       // correlation length l_c
};

// eq 110: g = (2 pi sigma_s / lambda)^2 (cos_i + cos_s)^2.
double mbk_roughness_g(double sigma_s_um, double wavelength_um, double cos_theta_i,
                       double cos_theta_s);

// eq 110 at the specular direction (Table 6.2): g0 = (4 pi sigma_s cos_i / lambda)^2.
double mbk_specular_roughness_g(double sigma_s_um, double wavelength_um, double cos_theta_i);

// The exponent of eq 113 for the m = 1 term, nu_xy^2 l_c^2 / 4 with nu_xy = 2 pi eta_r / lambda
// (eq 99): a = (pi l_c eta_r / lambda)^2. Term m carries exp(-a / m).
double mbk_lobe_exponent(double lc_um, double wavelength_um, double eta_r);

// eq 147: sigma_g of the very rough limit, sigma_s sqrt(2) / l_c (independent of lambda).
double sigma_g_very_rough(double sigma_s_um, double lc_um);

// eq 153: sigma_g of the polished limit, lambda / (pi l_c sqrt(2)). It is the Gaussian width in
// eta_r = tan(theta_h) (cos_i + cos_s) (eq 152), i.e. a width in tan(theta_h) of
// lambda / (pi l_c sqrt(2) (cos_i + cos_s)); proportional to lambda.
double sigma_g_polished(double wavelength_um, double lc_um);

// ---------------------------------------------------------------------------------------------
// The MBK series (eq 113)

struct MbkSeriesSum {
  double log_value = 0;     // log of exp(-g) sum_{m>=1} g^m / (m! m) exp(-a/m); -inf when g = 0
  std::int64_t m_peak = 0;  // index of the largest term
  std::int64_t terms = 0;   // number of terms summed
};

// eq 113 series in log space: the largest term is located from the sign change of
// L(m+1) - L(m) (the log-terms are discretely concave in m, so the sequence is unimodal), then
// terms are added walking down to m = 1 and up until the geometric bound on the remaining tail
// falls below 1e-17 of the running sum. Each log-term uses Loader's saddle-point form of the
// Poisson weight exp(-g) g^m / m! (no cancellation between m log g, log m! and g), so the
// result has a relative error of a few 1e-15 (plus the conditioning of a/m) for any g >= 0
// and a >= 0: g from 1e-300 to beyond 1e6, on and far off the specular direction. There is no
// fixed cut-off: far in the wings the largest term sits at m well above g.
// g = 0 gives log_value = -inf (no diffuse scatter); NaN input gives NaN.
MbkSeriesSum mbk_series_log(double g, double lobe_exponent);

// exp(mbk_series_log(g, a).log_value) (underflows to 0 far in the wings; never overflows:
// the sum is <= 1 - exp(-g) <= 1).
double mbk_series(double g, double lobe_exponent);

// ---------------------------------------------------------------------------------------------
// Angle spread functions (1/sr in direction-cosine space; the BRDF for F = 1, without K)

// eq 113: f_a = (pi l_c^2 / lambda^2) exp(-g) sum_m g^m/(m! m) exp(-a/m), g of eq 110 at
// (theta_i, theta_s), a of mbk_lobe_exponent. No division by a cosine: finite everywhere,
// 0 when g = 0.
double mbk_asf(const MbkSurface& s, double wavelength_um, const ScatterGeometry& g);

// eq 141 / Q: the m = 1 term with exp(-g) ~ 1, g (pi l_c^2 / lambda^2) exp(-a).
double mbk_polished_asf(const MbkSurface& s, double wavelength_um, const ScatterGeometry& g);

// eq 142 / (K Q): l_c^2 / (4 pi sigma_s^2 (c_i + c_s)^2) exp(-(l_c / 2 sigma_s)^2 tan^2 theta_h)
// (eq 146: eta_r / (c_i + c_s) = tan theta_h). Equals (pi l_c^2/lambda^2) exp(-a/g) / g, the
// single dominant term of the series for g >> 1.
// Guard: c_i + c_s = 0 (both directions on the horizon) returns 0, "no surface reflection at
// 90 deg": the factor (c_i + c_s)^-2 diverges there. Requires sigma_s > 0.
double mbk_very_rough_asf(const MbkSurface& s, const ScatterGeometry& g);

// ---------------------------------------------------------------------------------------------
// Renormalization K (eq 114), computed numerically (DECISION)

enum class MbkForm {
  kSeries,     // eq 113
  kPolished,   // eq 141: the m = 1 term only
  kVeryRough,  // eq 142: (c_i + c_s) -> 2 c_i in the frozen lobe
};

// K(theta_i) of eq 114. L_s is the ASF made shift-invariant in direction cosines: g frozen at
// its specular value g0 = (4 pi sigma_s cos_i / lambda)^2 and the lobe centred on the specular
// point at distance sin(theta_i) from the origin. Every series term m is then an isotropic
// Gaussian of per-axis variance s_m^2 = m lambda^2 / (2 pi^2 l_c^2) and the whole-plane
// integral is analytic: 1 - exp(-g0) for the series, g0 for the polished form, 1 for the very
// rough form (whose single Gaussian has s^2 = 8 sigma_s^2 cos_i^2 / l_c^2). K divides that by
// the part inside the unit circle.
//
// Directions outside the unit circle (alpha^2 + beta^2 > 1) are evanescent: they carry no
// energy and no BRDF is ever evaluated there (eval() takes real directions). Their share of the
// lobe is what K redistributes, uniformly in proportion, over the propagating directions.
//
// Computation: the outside share of the mixture, P_out = sum_m w_m P_out(d, s_m) with
// normalized weights w_m = Poisson(m; g0)/(1 - exp(-g0)), is one integral over the polar angle
// psi around the lobe centre of the closed-form radial integral of each clipped Gaussian,
//   P_out = (1/pi) int_0^pi sum_m w_m exp(-R(psi)^2 / (2 s_m^2)) dpsi,
// R(psi) = distance from the centre to the unit circle along psi; adaptive Gauss-Kronrod
// (7-15, QUADPACK error estimate) to an absolute 1e-13, psi restricted to where some term
// exceeds exp(-40). K = 1 / (1 - P_out), accurate to ~1e-14 relative (tested to 1e-11 against
// Marcum's Q function). Cost: ~0.1 ms per call, ~1 ms for g0 ~ 1e3-1e4 (hundreds of terms).
// K >= 1; K = 1 to rounding for narrow lobes far from the rim; K grows towards grazing
// incidence (about 2 for a narrow lobe at theta_i = 90 deg). Limits: g0 -> 0 (theta_i = 90 deg
// or sigma_s = 0) uses the limit of the normalized weights (the m = 1 term alone); a zero-width
// lobe gives K = 1 inside the circle and K = 2 on the rim.
// Energy: K conserves the energy of the frozen lobe only. g of eq 110 varies across the real
// lobe, so the DHR of the renormalized MBK BRDF is not bounded by 1 in general (tested: 1.17
// for a rough metal at theta_i = 75 deg).
double mbk_renormalization_K(MbkForm form, const MbkSurface& s, double wavelength_um,
                             double theta_i_rad);

// ---------------------------------------------------------------------------------------------
// BRDFs (1/sr), all HALF the printed formulas (see the decision above). K is passed in
// (mbk_renormalization_K, or 1 for no renormalization).

// eq 113 x Q/2: f = K f_a Q / 2.
double mbk_brdf(const MbkSurface& s, double wavelength_um, std::complex<double> index, double K,
                const ScatterGeometry& g);

// eq 141 / 2: f_p = 2 pi^3 l_c^2 sigma_s^2 K Q (c_i + c_s)^2 / lambda^4 exp(-(pi l_c eta_r/lambda)^2)
// (the printed eq 141 has K ~ 1 and 4 pi^3). Error against the series (tested): in the lobe
// core (f_p >= 0.1 of its peak) |f_series / f_p - 1| <= 0.75 g(theta_i, theta_s) for g < 0.025,
// i.e. < 1% only for g < 0.0134: the seed's bound g < 0.025 ("< 1%") gives up to 1.9%, from the
// dropped exp(-g). Far in the wings the series' m >= 2 terms dominate at any g.
double mbk_polished_brdf(const MbkSurface& s, double wavelength_um, std::complex<double> index,
                         double K, const ScatterGeometry& g);

// eq 142 / 2: f_vr = K Q l_c^2 / (8 pi sigma_s^2 (c_i + c_s)^2) exp(-(l_c/2 sigma_s)^2 tan^2 th).
// Error against the series (tested): <= 0.42% where g(theta_i, theta_s) > 800 and f_vr >= 0.01
// of its peak (about 1/g at the peak); tens of percent far in the wings. Guards as
// mbk_very_rough_asf; a value that would overflow near exact grazing specular is clamped to
// the largest double.
double mbk_very_rough_brdf(const MbkSurface& s, std::complex<double> index, double K,
                           const ScatterGeometry& g);

// Microfacet-coordinate rewrites: Q/2 replaced by F(theta_d) G / S (eq 149 solved for Q), F the
// unpolarized Fresnel reflectance at theta_d (fresnel.h), G a geometric attenuation (1 = none).
// They equal the Q forms exactly at specular; elsewhere they differ by the factor
// (2F/Q)/S = 1 - R_d (eq 150).
// Guard: cos_i = 0 or cos_s = 0 returns 0 (the factor 1/(c_i c_s cos^4 theta_h) diverges; "no
// surface reflection at 90 deg"). Values that would overflow are clamped to the largest double.

// eq 160 / 2: f = pi F G (c_i+c_s)^2 K l_c^2 / (4 lambda^2 c_i c_s cos^4 th) exp(-g)
//   sum g^m/(m! m) exp(-pi^2 l_c^2 tan^2(th) (c_i+c_s)^2 / (m lambda^2)).
// ERRATUM: the printed exponent of eq 160, l_c^2 tan^2(th)(c_i+c_s)^2 / (4 m lambda^2), lacks the
// factor (2 pi)^2 of nu_xy = 2 pi eta_r / lambda (eq 99); with it eq 160 reduces to eq 159 at
// m = 1 and to eq 113 through eq 146. The consistent exponent is used.
double mbk_microfacet_brdf(const MbkSurface& s, double wavelength_um, std::complex<double> index,
                           double K, const ScatterGeometry& g, double geometric_attenuation = 1.0);

// eq 159 / 2: f_p = (2 pi)^3 F G (c_i + c_s)^4 sigma_s^2 l_c^2 / (8 c_i c_s cos^4 th lambda^4)
//   exp(-(pi l_c / lambda)^2 tan^2(th) (c_i + c_s)^2).  (K = 1 in the printed form; K is applied.)
double mbk_polished_microfacet_brdf(const MbkSurface& s, double wavelength_um,
                                    std::complex<double> index, double K, const ScatterGeometry& g,
                                    double geometric_attenuation = 1.0);

// eq 158 / 2: f_vr = K F G / (8 c_i c_s) (l_c^2 / (2 pi sigma_s^2 cos^4 th))
//   exp(-(l_c / 2 sigma_s)^2 tan^2 th).
double mbk_very_rough_microfacet_brdf(const MbkSurface& s, std::complex<double> index, double K,
                                      const ScatterGeometry& g, double geometric_attenuation = 1.0);

// eq 156 (as printed): f = rho_s Q D_b(th) cos^4(th) / (2 (c_i + c_s)^2), D_b of eq 43 with rms
// slope m, so D_b cos^4 = exp(-tan^2(th)/m^2) / (pi m^2). No cross-section factor: finite at
// grazing. Guard: c_i + c_s = 0 returns 0 (tan th = inf there, the lobe factor is 0; the
// factor (c_i + c_s)^-2 is the only divergence). Values that would overflow are clamped.
double cook_torrance_q_brdf(double rho_s, double m, std::complex<double> index,
                            const ScatterGeometry& g);

// Characteristic theta_h width (radians) of the specular lobe, for integrators. Series: the
// dominant term m ~ max(1, g0) has an eta_r-width sqrt(m) lambda / (pi l_c sqrt 2), divided by
// c_i + c_s = 2 cos_i at specular (-> sigma_s sqrt 2 / l_c for g0 >> 1, eq 147;
// lambda / (pi l_c sqrt 2 (2 cos_i)) for g0 << 1, eq 153). Polished: the g0 << 1 value; very
// rough: eq 147. Widths in tan(theta_h) are mapped through atan, so the result is at most
// pi/2 (reached at grazing incidence). Within a factor 3 of the measured half-width (tested).
double mbk_lobe_width_rad(MbkForm form, const MbkSurface& s, double wavelength_um,
                          double theta_i_rad);

// ---------------------------------------------------------------------------------------------
// The coherent part and the energy renormalization (DECISION; the default of the MBK family)
//
// The MBK family is coherent + incoherent:
//   f = exp(-g_s) F(theta_i) delta(w_s - mirror(w_i)) / cos(theta_s)  +  K ASF Q / 2,
// g_s = (4 pi sigma_s cos theta_i / lambda)^2 (eq 110 at specular). The first term is the m = 0
// term that the series of eqs 109/113 leaves out (the specular beam <rho><rho*> of eq 108); it
// is a delta, so it has no BRDF value: eval() returns the incoherent part only, and the
// reflectances (reflectance.h) add the coherent share exp(-g_s) F in closed form.
//
// K from energy ("energy", the default): K(theta_i, lambda) is the factor for which the
// material's lossless reference conductor reflects exactly 1 at that incidence,
//   exp(-g_s) + K int_{real hemisphere} ASF Q_ref/2 cos(theta_s) dw_s = 1,
// with the ASF at its actual g (eq 110, varying across the lobe), over real directions only
// (the evanescent share is redistributed, as eq 114 intends), and Q_ref the polarization
// factor of eqs 100-104 for the index n~_ref = i |n~| (eps_ref = -|n~|^2: no absorption, F = 1
// exactly at every angle and polarization; as |n~| -> inf, Q_ref tends to the perfect
// conductor's Q_pc pointwise).
// Why not |n~| -> inf itself (DECISION where the brief is ill-posed): Q_pc has the terms
// sin^2 p / cos^2 theta_s and ((cos p - s_i s_s) / (c_i c_s))^2, so ASF Q_pc/2 cos theta_s dw_s
// = ASF Q_pc/2 d alpha d beta diverges logarithmically at the horizon (the MBK ASF keeps
// (c_i + c_s)^2 where Rayleigh-Rice has 4 c_i c_s), and K would be 0. A finite index caps Q at
// ~|n~|^2 in a band cos theta_s < 1/|n~| (the integral grows like log |n~|), so a conductor of
// finite |n~| is the reference: the lossless one of the material's own |n~(lambda)|. A real
// material then reflects less than 1, by roughly its Fresnel factor; a near-lossless conductor
// reflects 1 (tested).
// Limits: sigma_s = 0 gives exp(-g_s) = 1 and an incoherent part that vanishes like sigma_s^2
// while K tends to a finite limit, taken analytically (ASF / (1 - exp(-g_s)) -> the m = 1 term
// with g / g_s = ((c_i + c_s) / (2 c_i))^2); theta_i = 90 deg gives g_s = 0 and K = 0 (the
// surface is a mirror at grazing incidence).

// exp(-g_s) F(theta): the share of the incident power in the specular beam (decision 1; the
// same at theta_s for the HDR, the delta being symmetric).
double mbk_coherent_reflectance(double sigma_s_um, double wavelength_um, double theta_rad,
                                std::complex<double> index);

// n~_ref = i |n~| (see above).
std::complex<double> mbk_lossless_reference_index(std::complex<double> index);

// ASF / (1 - exp(-g_s)) of the form at this geometry (1/sr), with the sigma_s -> 0 limit taken
// analytically. Requires cos theta_i > 0.
double mbk_normalized_asf(MbkForm form, const MbkSurface& s, double wavelength_um,
                          const ScatterGeometry& g);

struct MbkEnergyIntegral {
  double value = 0;           // int ASF Q_ref/2 cos theta_s dw_s / (1 - exp(-g_s)), 1
  double error_estimate = 0;  // of value
  long evaluations = 0;
  bool converged = false;
};

// The integral above by the adaptive half-vector quadrature of reflectance.h (the lobe width
// from mbk_lobe_width_rad), to rel_tol. theta_i in [0, pi/2).
MbkEnergyIntegral mbk_incoherent_energy(MbkForm form, const MbkSurface& s, double wavelength_um,
                                        double theta_i_rad, std::complex<double> reference_index,
                                        double rel_tol = 1e-9);

// K = 1 / mbk_incoherent_energy (0 at theta_i = 90 deg), computed directly (no table).
double mbk_energy_K(MbkForm form, const MbkSurface& s, double wavelength_um, double theta_i_rad,
                    std::complex<double> reference_index);

// K_energy(theta_i) at one wavelength, tabulated on demand and interpolated: [0, pi/2] is cut
// into 6 base panels, built when first needed; a panel holds K at its 9 Chebyshev-Lobatto
// nodes and is bisected while the 5-node interpolant of the nested subset misses the 4 other
// nodes by more than 1e-3 (absolute; K is of order 1). The 9-node interpolant is used
// (barycentric form): within 2e-6 of the direct K, absolute (tests/physics/
// test_mbk_energy.cpp; 8.9e-7 measured where K = 0.156, mbk-polished at 80 deg). Each K is an integral to 1e-8 relative (mbk_energy_K).
// Cost (measured, one core): 68 nodes and 1.2 s CPU for the whole table of the nickel example
// (sigma_s 1 um, l_c 20 um, 10 um); 82 nodes and minutes for g_s ~ 600 with a broad lobe
// (the series has hundreds of terms).
// Thread-safe: each base panel is built once (std::call_once), reads need no lock.
class MbkEnergyKTable {
 public:
  MbkEnergyKTable(MbkForm form, MbkSurface s, double wavelength_um,
                  std::complex<double> reference_index);
  ~MbkEnergyKTable();
  MbkEnergyKTable(const MbkEnergyKTable&) = delete;
  MbkEnergyKTable& operator=(const MbkEnergyKTable&) = delete;

  double operator()(double theta_i_rad) const;
  // K evaluations (integrals) made so far.
  long nodes_computed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace brdf::phys
