#pragma once
// Independent reference implementation of every model of `brdf eval`, in long double (x86-64:
// 64-bit mantissa, unit roundoff 5.4e-20), written from the seed's equations (Butler 2015:
// eqs 19-22, 33-75, 98-114, 138, 141-142, 156) and the decisions documented in
// `brdf eval --help`. It shares no code with lut/physics: angles come from spherical
// trigonometry with half-angle identities, Fresnel and Q are plain std::complex<long double>
// arithmetic, the MBK series is summed term by term from its largest term, and K (eq 114) is
// its own one-dimensional quadrature of erf/erfc. Used only by the cross-check tests, which
// compare it with the `brdf` executable.
//
// Conventions (the project's): local frame with z the macro-surface normal; w_i points to the
// source, w_s to the observer; phi_i = 0 for isotropic models and in-plane forward scatter
// (specular) at phi_s = 180 deg; index n + i kappa with kappa >= 0; wavelengths in um.
#include <complex>
#include <functional>
#include <map>
#include <string>
#include <utility>
#include <vector>

namespace brdf::xcheck {

using Real = long double;
using Complex = std::complex<Real>;

inline constexpr Real kPiL = 3.141592653589793238462643383279502884L;

// sin and cos of an angle in degrees, reduced in degrees first (exact for the decimal and
// binary angles of the tests), so that sin(180 deg) = 0 and cos(90 deg) = 0 exactly and an
// angle 1e-7 rad from 90 deg keeps full relative accuracy in its cosine.
Real sin_deg(Real angle_deg);
Real cos_deg(Real angle_deg);

// Scattering geometry in the incidence frame: x along the azimuth of w_i, so
// w_i = (sin_i, 0, cos_i) and w_s = (sin_s cos phi, sin_s sin phi, cos_s), phi = phi_s - phi_i.
// It stores the components of h = w_i + w_s and d = w_i - w_s, each computed from half-angle
// sums of non-negative terms, so that |h_xy| (0 at exact specular) and |d| (0 at exact
// backscatter) keep full relative accuracy at any distance from those directions:
//   h_x = 2 cos((t_i + t_s)/2) sin((t_i - t_s)/2) + 2 sin_s cos^2(phi/2),  h_y = sin_s sin phi
//   d_x = 2 cos((t_i + t_s)/2) sin((t_i - t_s)/2) + 2 sin_s sin^2(phi/2),  d_y = -h_y
//   h_z = cos_i + cos_s,  d_z = cos_i - cos_s = -2 sin((t_i + t_s)/2) sin((t_i - t_s)/2).
// Then |h| = 2 cos(theta_d), |d| = 2 sin(theta_d), tan(theta_h) = |h_xy| / h_z (eq 146) and
// |h_xy| = eta_r (eq 99): the seed's eqs 33-35 without their acos.
struct RefGeometry {
  Real cos_i = 1, sin_i = 0, cos_s = 1, sin_s = 0;
  Real cos_phi = 1, sin_phi = 0;      // relative azimuth phi = phi_s - phi_i
  Real cos_phi_i = 1, sin_phi_i = 0;  // absolute azimuth of w_i (anisotropic distributions)
  Real hx = 0, hy = 0, hz = 2;        // w_i + w_s
  Real dx = 0, dy = 0, dz = 0;        // w_i - w_s

  static RefGeometry from_degrees(Real theta_i_deg, Real phi_i_deg, Real theta_s_deg,
                                  Real phi_s_deg);
  // w_s = 2 (w_i . h) h - w_i for the unit half vector h = (theta_h, phi_h) in the incidence
  // frame (phi_i = 0); used by the DHR quadrature. Requires w_s.z > 0.
  static RefGeometry from_half_vector(Real theta_i_rad, Real theta_h_rad, Real phi_h_rad);

  Real eta_r2() const { return hx * hx + hy * hy; }     // eq 99: eta_r^2 = |h_xy|^2
  Real tan2_h() const { return eta_r2() / (hz * hz); }  // eq 146
  Real cos2_h() const { return hz * hz / (hz * hz + eta_r2()); }
  Real cos_h() const;
  Real theta_h_rad() const;
  Real cos_d() const;   // |h| / 2
  Real sin2_d() const;  // |d|^2 / 4
  Real theta_d_rad() const;
  // Half-vector components in the surface frame (rotated by phi_i).
  Real h_surface_x() const;
  Real h_surface_y() const;
};

// Tabulated n, k (refractiveindex.info `tabulated nk` block), interpolated linearly in
// wavelength as the library documents (refractive_index.h: "linear interpolation in
// wavelength, as the database's own tools do"). Only the `tabulated nk` data type is read.
class NkTable {
 public:
  explicit NkTable(const std::string& yaml_path);
  Complex at(Real wavelength_um) const;  // throws std::runtime_error outside the table
  Real min_um() const { return rows_.front()[0]; }
  Real max_um() const { return rows_.back()[0]; }

 private:
  std::vector<std::vector<Real>> rows_;  // lambda, n, k
};

// eqs 19-22: unpolarized Fresnel reflectance of a surface of index n_c at the angle with
// cosine cos_t (sin^2 = sin2_t): F = (|r_s|^2 + |r_p|^2) / 2,
// r_s = (cos - w)/(cos + w), r_p = (n^2 cos - w)/(n^2 cos + w), w = sqrt(n^2 - sin^2).
Real fresnel_unpolarized(Complex n_c, Real cos_t, Real sin2_t);

// eqs 100-104: polarization factor Q = Q_ss + Q_sp + Q_ps + Q_pp.
Real polarization_factor_Q(Complex n_c, const RefGeometry& g);

// The MBK series of eq 113 without its prefactor:
//   S(g, c) = exp(-g) sum_{m >= 1} g^m / (m! m) exp(-c / m),
// summed outwards from its largest term (the log of the terms is strictly concave in m).
Real mbk_series(Real g, Real c);

// Fraction of the normalized 2-D Gaussian (beta / pi) exp(-beta |x - x0|^2) that lies inside
// the unit circle, for a centre at distance d from the origin (0 <= d <= 1). One-dimensional
// quadrature over the circle's chord (x = sin t) of the analytic erf/erfc integral across it.
Real gaussian_fraction_in_unit_circle(Real beta, Real d);

// eq 114 for the full series (the library's documented recipe): g frozen at its specular
// value g0, lobe centred at (0, sin theta_i), K = (1 - exp(-g0)) / sum_m Poisson(m; g0) P_m,
// P_m the inside fraction of term m, a Gaussian of beta = a / m, a = (pi l_c / lambda)^2.
Real mbk_K_series(Real g0, Real a, Real sin_i);

// eq 63 (Sandford-Robertson distribution normalization N_e(theta_i)).
Real sandford_robertson_Ne(Real c, Real cos_i);
// 1/G_s: energy-conserving (1 - b^2)^2 / (1 - b^2 + 2 b^2 ln b) (its hemispherical mean of
// F_s is 1) or as printed in eq 40, (1 - b)^2 (1 + b) / (1 - b^2 + 2 b^2 ln b).
Real sandford_robertson_inv_Gs(Real b, bool energy_conserving);

// eq 56 (Blinn, Cook-Torrance).
Real cook_torrance_G(const RefGeometry& g);
// eqs 52-55 with the documented corrections (sin^2 theta_p in eq 53's numerator,
// sqrt(1 - A^2) in eq 52, psi_p from the unfolded eq 54: tan psi_p = -cos(phi_h) tan theta_i),
// evaluated literally: G_T = min(G(A(psi_p, theta_p)), G(A(-theta_p, -psi_p))).
Real torrance_sparrow_G(const RefGeometry& g);

// Globally adaptive Gauss-Legendre (20 nodes, computed here by Newton iteration in long
// double): starting from the panels given by `breaks` (ascending), the panel whose estimate
// and sum of halves differ most is bisected until the summed differences are below
// max(abs_tol, rel_tol |integral|, 256 ulp of the integral of |f|), or 4000 panels.
Real integrate(const std::function<Real(Real)>& f, const std::vector<Real>& breaks, Real rel_tol,
               Real abs_tol = 0);

// A model file, as the tests write it.
struct RefSpec {
  std::string model;
  std::map<std::string, Real> num;         // numeric parameters (all given explicitly)
  std::map<std::string, std::string> opt;  // string options (form, distribution, ...)
  std::map<std::string, bool> flag;        // renormalize (the first release's booleans)
  std::string nk_file;                     // tabulated-nk YAML path, or empty
};

class RefModel {
 public:
  explicit RefModel(RefSpec spec);
  // f_r in 1/sr at wavelength_um for a geometry with both directions above the horizon.
  Real eval(Real wavelength_um, const RefGeometry& g) const { return eval(wavelength_um, g, g); }
  // The same with the renormalization K of eq 114 (a function of lambda and theta_i only)
  // taken at the incidence of k_geometry instead: the cross-check's sensitivity estimate
  // perturbs theta_i by 2 ulp, where K changes by far less than f's tolerance, and recomputing
  // K for every perturbed row would dominate the run time.
  Real eval(Real wavelength_um, const RefGeometry& g, const RefGeometry& k_geometry) const;
  const RefSpec& spec() const { return spec_; }
  // MBK family: the coherent share exp(-g_s) F(theta_i) (a delta, not in eval()) and the
  // energy K (docs/physics.md), computed here independently of lut/physics.
  Real coherent_reflectance(Real wavelength_um, Real theta_i_rad) const;
  Real energy_K(Real wavelength_um, Real theta_i_rad) const;

 private:
  Real p(const std::string& name) const;
  const std::string& o(const std::string& name) const;
  Complex index_at(Real wavelength_um) const;
  Real microfacet(Real wavelength_um, const RefGeometry& g) const;
  Real wave_optics(Real wavelength_um, const RefGeometry& g, const RefGeometry& k_geometry) const;
  Real renormalization_K(Real wavelength_um, const RefGeometry& g) const;
  Real asf(Real wavelength_um, const RefGeometry& g) const;  // MBK ASF without K
  std::string renormalization() const;                       // energy | frozen-g | none

  RefSpec spec_;
  std::vector<NkTable> nk_;                                // 0 or 1 entries
  mutable std::map<std::pair<Real, Real>, Real> k_cache_;  // (lambda, theta_i) -> K
  mutable std::map<std::pair<Real, Real>, Real> energy_k_cache_;
};

// eq 28: DHR = integral of f cos(theta_s) over the outgoing hemisphere, phi_i = 0, taken in
// half-vector coordinates (d omega_s = 4 cos(theta_d) d omega_h), with breakpoints in theta_h
// at multiples of lobe_rad. Isotropic models only (the phi_h integral uses the mirror symmetry).
Real reference_dhr(const RefModel& model, Real wavelength_um, Real theta_i_deg, Real lobe_rad,
                   Real rel_tol);

}  // namespace brdf::xcheck
