#pragma once
// Polarimetric reflection: Fresnel Jones -> Mueller matrices for arbitrary (w_i, w_s)
// (eqs 76-83), the ideal depolarizer (eq 84), degree of (linear) polarization (eqs 15-16),
// physical realizability of Mueller matrices (Cloude coherency criterion), the pBRDF models
// (eq 85: Priest-Germer 86, Hyde 87-88, Conant-Iannarilli 89, polarimetric Cook-Torrance 90),
// Mueller DHR/HDR (eqs 28-29 element by element) and polarized self-emission (eq 24).
//
// Conventions (binding for every function declared here and in the pBRDF models):
//  * Frame: local surface frame, z = macro-surface normal; w_i points from the surface to the
//    source, w_s to the observer (geometry.h). phi_i = 0, in-plane forward scatter at
//    phi_s = 180 deg. Index of refraction n + i kappa, kappa >= 0, with time dependence
//    exp(-i omega t) and fields E exp(i (k.r - omega t)), as in fresnel.h.
//  * Polarization basis of a beam (s, p, k), right-handed (s x p = k), k = the propagation
//    direction: k = -w_i for the incident beam, k = w_s for the scattered beam.
//      s = (w x z) / |w x z|   (perpendicular to the plane containing the beam and the normal;
//                               "s_i", "s_o" of eqs 80-81), and p = k x s.
//    Normal directions (w = z, plane undefined), the limits geometry.h's azimuth choices give:
//      incident  w_i = z: s_i = -y, the limit along phi_i = 0;
//      scattered w_s = z: s_o = -s_i(w_i), the limit along phi_s = phi_i + 180 deg (the plane
//                         of incidence of w_i; with w_i = z as well, s_o = +y).
//    A basis flipped by 180 deg (s, p -> -s, -p) changes the Jones matrix by a sign only and
//    leaves every Mueller matrix unchanged.
//  * Jones vector (E_s, E_p). Jones matrix rows = scattered (s, p), columns = incident (s, p),
//    named as in eq 79: [[F_ss, F_ps], [F_sp, F_pp]] (F_ps couples incident p into scattered s).
//    r_s, r_p are fresnel.h's, whose sign convention is exactly p = k x s on both beams (at
//    normal incidence r_p = -r_s and the reflected field is r_s times the incident field).
//  * Stokes vector (eq 13 with x = s, y = p), each beam in its own (s, p) basis:
//      s0 = |E_s|^2 + |E_p|^2
//      s1 = |E_s|^2 - |E_p|^2       (s1 > 0: s-polarized, "horizontal" of eq 13)
//      s2 = 2 Re(E_s* E_p)          (s2 > 0: linear at +45 deg, between +s and +p)
//      s3 = 2 Im(E_s* E_p)          (s3 > 0: see handedness)
//    Handedness: s3 > 0 is a field that turns from +s towards +p in time at a fixed point,
//    i.e. counterclockwise as seen by the receiver looking back towards the source, which is
//    right-handed about k (IEEE naming; Born & Wolf call the same state left-handed). It is the
//    e_+ = (e_s + i e_p)/sqrt 2 state of eqs 11-13.
//  * A Mueller matrix maps the incident Stokes vector (incident basis) to the scattered Stokes
//    vector (scattered basis); elements m[row][col] are stored row-major, m00 first.
//  * Mueller-Jones relation: M = A (J (x) J*) A^-1 with A = [[1,0,0,1], [1,0,0,-1], [0,1,1,0],
//    [0,i,-i,0]] acting on (E_s E_s*, E_s E_p*, E_p E_s*, E_p E_p*); eq 82 is this product
//    written out, and eq 76 is its value for J = diag(r_s, r_p).
//  * Reciprocity in these bases (Fresnel matrices and every reciprocal pBRDF, tested):
//    M(w_s -> w_i) = Q M(w_i -> w_s)^T Q with Q = diag(1, 1, -1, 1).
#include <array>
#include <complex>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "lut/physics/fresnel.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "lut/physics/reflectance.h"

namespace brdf::phys {

struct StokesVector {
  double s0 = 0, s1 = 0, s2 = 0, s3 = 0;
};

// A real 4x4 Mueller matrix, row-major. Dimensionless for a Fresnel matrix, 1/sr for a pBRDF.
struct MuellerMatrix {
  std::array<double, 16> m{};
  double operator()(int row, int col) const { return m[static_cast<std::size_t>(4 * row + col)]; }
  double& operator()(int row, int col) { return m[static_cast<std::size_t>(4 * row + col)]; }
};

MuellerMatrix operator+(const MuellerMatrix& a, const MuellerMatrix& b);
MuellerMatrix operator*(double scale, const MuellerMatrix& a);
StokesVector operator*(const MuellerMatrix& a, const StokesVector& s);

// The identity (a non-polarizing, non-depolarizing element).
MuellerMatrix mueller_identity();

// eq 84: the ideal depolarizer M_d, m00 = 1 and every other element 0.
MuellerMatrix depolarizer();

// eq 15: DoP = sqrt(s1^2 + s2^2 + s3^2) / s0. s0 = 0 (no light) returns 0.
double degree_of_polarization(const StokesVector& s);
// eq 16: DoLP = sqrt(s1^2 + s2^2) / s0. s0 = 0 returns 0.
double degree_of_linear_polarization(const StokesVector& s);

// ---------------------------------------------------------------------------------------
// Polarization bases and the rotation angles of eqs 78-81
// ---------------------------------------------------------------------------------------

struct PolarizationBasis {
  Vec3 s, p, k;  // unit vectors, s x p = k
};

// Basis of the incident beam travelling along -w_i (see the conventions above).
PolarizationBasis incident_basis(Vec3 wi);
// Basis of the scattered beam travelling along w_s; wi is needed only when w_s = z.
PolarizationBasis scattered_basis(Vec3 ws, Vec3 wi);

// The rotations eta_i, eta_o of eqs 78-81 as (cos, sin) pairs. eta_i turns the incident (s, p)
// basis into the facet's (cos eta_i = s_i . s_h, eq 80) and eta_o turns the facet basis of
// the reflected beam into the scattered (s, p) basis (cos eta_o = s_h' . s_o, eq 81), with
//   facet s of the incident beam   s_h  = (w_i x w_h)/|w_i x w_h|,
//   facet s of the reflected beam  s_h' = (w_s x w_h)/|w_s x w_h| = -s_h,
// and the signs of the sines fixed by the right-handed bases:
//   sin eta_i = w_i . (s_i x s_h),    sin eta_o = w_s . (s_h' x s_o).
// Evaluated from the vectors (w_i x w_h is computed as w_i x (w_s - w_i), accurate near
// backscatter), so there is no 0/0 where eqs 80-81's closed forms divide by sin(theta_i),
// sin(theta_s) or sin(theta_d). Guards:
//  * sin(theta_i) = 0 or sin(theta_s) = 0: the normal-direction bases above.
//  * exact backscatter (theta_d = 0, |w_i x w_s| < kFacetPlaneGuard): the facet plane of
//    incidence is undefined; s_h = s_i is taken. Any choice gives the same Mueller matrix
//    there, because at normal incidence on the facet r_p = -r_s and diag(r_s, -r_s) R(-eta)
//    = R(eta) diag(r_s, -r_s), so J = r_s R(eta_o + eta_i) diag(1, -1) with eta_o + eta_i = pi
//    for every choice of s_h (s_h' = -s_h, s_o = s_i): J = diag(r_s, r_p) up to sign. Near the
//    guard the matrix approaches that limit continuously: the facet-dependent part of J is
//    proportional to r_s + r_p = O(theta_d^2).
//  * w_s = -w_i (both on the horizon, half vector undefined): the same choice s_h = s_i;
//    every pBRDF surface term is 0 there (microfacet.h kHorizonCosine).
//  * exact specular (theta_h = 0) needs no guard: s_h = s_i, eta_i = 0, eta_o = 0.
inline constexpr double kFacetPlaneGuard = 1e-150;
struct FacetRotation {
  double cos_eta_i = 1, sin_eta_i = 0;
  double cos_eta_o = 1, sin_eta_o = 0;
};
FacetRotation facet_rotation(const ScatterGeometry& g);

// ---------------------------------------------------------------------------------------
// Fresnel Jones and Mueller matrices
// ---------------------------------------------------------------------------------------

struct JonesMatrix {
  std::complex<double> ss, ps, sp, pp;  // eq 79 names: [[ss, ps], [sp, pp]]
};

// eqs 78-79: F_j = R(eta_o) diag(r_s, r_p) R(-eta_i), r at the facet angle theta_d. With eq 81's
// s_h' = -s_h this is the physical Jones matrix in the incident/scattered bases times -1 (the
// facet's own Fresnel convention keeps one s vector for both beams); an overall sign leaves
// every Mueller matrix unchanged.
JonesMatrix fresnel_jones(const FacetRotation& rotation, const FresnelAmplitudes& r);
JonesMatrix fresnel_jones(const ScatterGeometry& g, std::complex<double> index);

// eqs 82-83: the Mueller matrix of a Jones matrix (1/2 of the F_xy of eq 82).
MuellerMatrix mueller_from_jones(const JonesMatrix& j);

// eq 76: Fresnel Mueller matrix in the facet (s, p) basis at facet angle theta_d.
MuellerMatrix fresnel_mueller_facet(double cos_theta_d, std::complex<double> index);

// eqs 77-83: Fresnel Mueller matrix F(w_i, w_s) in the incident/scattered bases.
// m00 = F(theta_d) = (|r_s|^2 + |r_p|^2)/2 for every geometry (the rotations are unitary and
// the Frobenius norm of J is invariant under them), so m00 is continuous everywhere,
// including across the guards of facet_rotation.
MuellerMatrix fresnel_mueller(const ScatterGeometry& g, std::complex<double> index);

// The coherent (specular-delta) part of the MBK family in polarimetric form (decision 1,
// wave_optics.h): exp(-g_s) times the Fresnel Mueller matrix of the mirror geometry (w_i at
// theta_i, phi_i = 0; w_s = mirror(w_i), phi_s = 180 deg), g_s = (4 pi sigma_s cos theta_i /
// lambda)^2. Dimensionless: the weight of the delta, m00 = exp(-g_s) F(theta_i).
MuellerMatrix mbk_coherent_mueller(double sigma_s_um, double wavelength_um, double theta_i_rad,
                                   std::complex<double> index);

// eq 85, the polarimetric microfacet form:
//   f = S F(w_i, w_s) + rho_v V M_v + (rho_d / pi) M_d,
// with S = P rho_s sigma G D the scalar surface factor (1/sr, any pre-factor P included), F
// the Fresnel Mueller matrix (or any matrix taking its place), rho_v V the directional
// volumetric term (1/sr) with its Mueller matrix M_v (M_d, F(theta_d) or the model's own), and
// rho_d the Lambertian reflectance. f_00 = S F_00 + rho_v V (M_v)_00 + rho_d / pi, the scalar
// eq 38 when F_00 = F and (M_v)_00 = 1.
MuellerMatrix microfacet_pbrdf(double surface_per_sr, const MuellerMatrix& fresnel,
                               double volumetric_per_sr, const MuellerMatrix& volumetric_mueller,
                               double rho_d);

// ---------------------------------------------------------------------------------------
// Physical realizability (Cloude)
// ---------------------------------------------------------------------------------------

// Cloude's coherency matrix H (4x4 Hermitian, row-major), built in this header's basis as the
// reshuffle of N = A^-1 M A: for M = A (J (x) J*) A^-1, N = J (x) J*, and
//   H[(2a + c), (2b + d)] = N[(2a + b), (2c + d)] / 2 = J_ac J_bd* / 2,
// i.e. H = vec(J) vec(J)^dagger / 2, rank 1 with trace m00. A Mueller matrix is physically
// realizable (a positive sum of Mueller-Jones matrices) exactly when H is positive
// semi-definite; trace H = m00.
std::array<std::complex<double>, 16> coherency_matrix(const MuellerMatrix& m);

// Eigenvalues of a 4x4 Hermitian matrix (row-major; only the Hermitian part is used), in
// increasing order. Cyclic Jacobi on the equivalent real symmetric 8x8 matrix
// [[Re H, -Im H], [Im H, Re H]], whose eigenvalues are those of H, each twice. Absolute error
// below 1e-14 times the Frobenius norm of H (tested).
std::array<double, 4> hermitian_eigenvalues(const std::array<std::complex<double>, 16>& h);

struct Realizability {
  std::array<double, 4> eigenvalues{};  // of H, increasing; they sum to m00
  bool realizable = false;              // min eigenvalue >= -rel_tol * max |m_ij|
};
// The Cloude criterion with a rounding allowance: a Mueller-Jones matrix computed in double
// precision has three zero eigenvalues only to about 1e-16 m00.
Realizability check_realizability(const MuellerMatrix& m, double rel_tol = 1e-12);

// ---------------------------------------------------------------------------------------
// pBRDF models (eq 85 and its presets 86-90), in lut/physics/polarimetric_models.cpp
// ---------------------------------------------------------------------------------------

// A polarimetric BRDF: f(w_i, w_s) is a Mueller matrix in 1/sr mapping the incident Stokes
// irradiance (incident basis) to the scattered Stokes radiance (scattered basis). Immutable;
// eval is const, pure and re-entrant. Every model is built from the same model file as its
// unpolarized counterpart, and m00 equals that model's f_r (eq 85: f_r,00 = f_r), to rounding.
class PolarimetricBrdfModel {
 public:
  virtual ~PolarimetricBrdfModel() = default;
  virtual MuellerMatrix eval(const ScatterGeometry& g, double wavelength_um) const = 0;
  // The unpolarized model of the same file (its m00; its lobe width drives the integrators).
  virtual const BrdfModel& unpolarized() const = 0;
  virtual std::string_view name() const = 0;      // "priest-germer", ...
  virtual std::string_view equation() const = 0;  // "eq 86", ...
  double lobe_width_rad(double wavelength_um, double theta_i_rad) const {
    return unpolarized().lobe_width_rad(wavelength_um, theta_i_rad);
  }
};

struct PolarimetricModelInfo {
  std::string unpolarized;  // model name in the model file: "priest", "cook-torrance", ...
  std::string name;         // "priest-germer", ...
  std::string equation;
  std::string summary;
  std::string notes;  // decisions where the seed is ambiguous
};

// The models with a polarimetric form, in --help order:
//   priest             -> priest-germer               eq 86: rho_s sigma D_g F
//   hyde               -> hyde                        eq 87: rho_s sigma D_g G_c F + rho_d/pi M_d
//   cook-torrance      -> polarimetric-cook-torrance  eq 90: 4 rho_s sigma D_b G_c F + rho_d/pi M_d
//   sandford-robertson -> conant-iannarilli           eq 89: f_s F/F_00 + f_v M_d
const std::vector<PolarimetricModelInfo>& polarimetric_catalogue();
const PolarimetricModelInfo* find_polarimetric_model(std::string_view unpolarized_name);

// Builds the polarimetric form of a validated spec. InputError (naming the models that have
// one) when spec.info->name has no polarimetric form.
std::unique_ptr<PolarimetricBrdfModel> make_polarimetric_model(const ResolvedSpec& spec);
// resolve_spec + the above.
std::unique_ptr<PolarimetricBrdfModel> make_polarimetric_model(const ModelSpec& spec);

// Unpolarized models that the seed introduces only with their polarimetric form: "hyde"
// (eq 87 with the Mueller matrix replaced by the scalar F, plus a Lambertian rho_d/pi; eq 88's
// sigma_g = sigma_h sqrt 2 / l). Registered in the model catalogue next to the microfacet
// family (model_registry.cpp).
std::vector<ModelEntry> polarimetric_model_entries();

// The index of refraction that the Conant-Iannarilli pBRDF assigns to a Sandford-Robertson
// surface (see polarimetric_catalogue() notes): the real n in (1, 1000] whose unpolarized
// Fresnel reflectance F(theta; n) best matches, in least squares over projected solid angle
// (du, u = sin^2 theta), the model's specular DHR 1 - (rho_v + epsilon0) F_s(theta; b):
//   n = argmin int_0^1 [F(theta; n) - 1 + (rho_v + epsilon0) F_s(theta; b)]^2 du.
// The objective is a 512-node midpoint rule in ln(cos theta) on [ln 1e-5, 0] (it resolves
// the grazing dip of F at cos theta ~ 1/n; the omitted sliver weighs < 1e-10). The minimum
// is located on the grid n = 1 + e^t, t from ln 1e-6 to ln 999 in steps of 0.1, and refined
// by golden section to |dt| < 1e-10. Measured: the objective at the result exceeds its
// finely integrated minimum by < 3e-7 (relative). Deterministic; n = 1000 when
// rho_v + epsilon0 = 0 (nothing enters the body: a perfect reflector) and at the upper bound
// when the best fit lies beyond it.
double conant_iannarilli_index(double rho_v, double epsilon0, double b,
                               SandfordRobertsonNormalization norm);

// ---------------------------------------------------------------------------------------
// Mueller reflectances (eqs 28-29 with each pBRDF element) and polarized emission (eq 24)
// ---------------------------------------------------------------------------------------

struct MuellerReflectanceResult {
  MuellerMatrix value;           // dimensionless
  MuellerMatrix error_estimate;  // estimated absolute error of each element
  long evaluations = 0;          // pBRDF evaluations, all elements together
  bool converged = false;        // every element met its tolerance
};

// eq 28 element by element: rho_ij(w_i) = int f_ij(w_i, w_s) cos(theta_s) dw_s. Row 0 is basis
// independent (total reflected power for each incident Stokes component); the other rows add
// Stokes vectors of different scattered directions, each in its own basis.
// eq 29 element by element: rho_ij(w_s) = int f_ij(w_i, w_s) cos(theta_i) dw_i. Column 0
// (unpolarized illumination from the whole hemisphere) is basis independent and is the one
// eq 24 uses.
// Each element is one reflectance.h integral (half-vector quadrature around the lobe) of that
// element. rho_00 is integrated first to options.rel_tol; every other element to the absolute
// tolerance max(options.abs_tol, options.rel_tol * |rho_00|), the natural scale because
// |f_ij| <= f_00 for a realizable pBRDF. `columns` limits the work to columns 0..columns-1.
MuellerReflectanceResult mueller_dhr(const PolarimetricBrdfModel& model, double theta_i_rad,
                                     double phi_i_rad, double wavelength_um,
                                     const ReflectanceOptions& options = {}, int columns = 4);
MuellerReflectanceResult mueller_hdr(const PolarimetricBrdfModel& model, double theta_s_rad,
                                     double phi_s_rad, double wavelength_um,
                                     const ReflectanceOptions& options = {}, int columns = 4);

// eq 24: emissivity Stokes vector of an opaque surface towards w_s from its HDR Mueller
// matrix: epsilon = s_B - rho_hdr s_B = (1 - rho_00, -rho_10, -rho_20, -rho_30) with
// s_B = (1, 0, 0, 0). (Kirchhoff's law as detailed balance: in an isothermal enclosure the
// emitted plus the reflected radiance towards w_s is the unpolarized blackbody radiance.)
StokesVector polarized_emissivity(const MuellerMatrix& rho_hdr);

struct PolarizedEmissivityResult {
  StokesVector emissivity;  // dimensionless, scattered basis of w_s
  StokesVector error_estimate;
  long evaluations = 0;
  bool converged = false;
};
// eq 24 from the model: column 0 of mueller_hdr only (4 integrals).
PolarizedEmissivityResult polarized_emissivity(const PolarimetricBrdfModel& model,
                                               double theta_s_rad, double phi_s_rad,
                                               double wavelength_um,
                                               const ReflectanceOptions& options = {});

// Polarization signature of one pixel: Stokes radiances (W m^-2 sr^-1 um^-1) towards w_s,
// in the scattered basis.
struct PolarizationSignature {
  StokesVector reflected_solar;  // E_sun cos(theta_i) f(w_i, w_s) (1, 0, 0, 0)   (eq 2's L_S)
  StokesVector emitted;          // epsilon L_B(lambda, T)                       (eq 24)
  StokesVector total;            // the sum (downwelling, path and transmission excluded)
  double dolp_reflected = 0, dolp_emitted = 0, dolp_total = 0;  // eq 16
  double dop_total = 0;                                         // eq 15
};
// Sun (unpolarized, irradiance solar_irradiance_W_m2_um normal to the beam) along g.wi, view
// along g.ws, surface at temperature_K with emissivity Stokes vector `emissivity` towards g.ws
// (from polarized_emissivity). Polarized glint shows as dolp_reflected and, against the
// emission of opposite sign of s1, as the DoLP of the sum.
PolarizationSignature polarization_signature(const PolarimetricBrdfModel& model,
                                             const ScatterGeometry& g, double wavelength_um,
                                             double solar_irradiance_W_m2_um, double temperature_K,
                                             const StokesVector& emissivity);

}  // namespace brdf::phys
