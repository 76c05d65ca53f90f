#include "lut/physics/polarimetric.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/radiometry.h"
#include "lut/physics/wave_optics.h"

namespace brdf::phys {

namespace {

using cplx = std::complex<double>;

// Unit vector along w x z, or the zero vector when w is the normal (sin(theta) = 0).
// w x z = (w_y, -w_x, 0) is exact in floating point: no cancellation near the normal.
Vec3 plane_normal_of_beam(Vec3 w) {
  const double r = std::hypot(w.x, w.y);
  if (r == 0.0) return {0.0, 0.0, 0.0};
  return {w.y / r, -w.x / r, 0.0};
}

// (cos, sin) of the angle from unit vector a to vector b about the unit axis k, where a and b
// are perpendicular to k: cos = a.b/|b|, sin = k.(a x b)/|b|. Returns false when |b| is below
// kFacetPlaneGuard (b is then no direction).
bool angle_about_axis(Vec3 a, Vec3 b, Vec3 k, double& c, double& s) {
  const double x = dot(a, b);
  const double y = dot(k, cross(a, b));
  const double r = std::hypot(x, y);
  if (!(r >= kFacetPlaneGuard)) return false;
  c = x / r;
  s = y / r;
  return true;
}

}  // namespace

MuellerMatrix operator+(const MuellerMatrix& a, const MuellerMatrix& b) {
  MuellerMatrix out;
  for (std::size_t k = 0; k < 16; ++k) out.m[k] = a.m[k] + b.m[k];
  return out;
}

MuellerMatrix operator*(double scale, const MuellerMatrix& a) {
  MuellerMatrix out;
  for (std::size_t k = 0; k < 16; ++k) out.m[k] = scale * a.m[k];
  return out;
}

StokesVector operator*(const MuellerMatrix& a, const StokesVector& s) {
  const std::array<double, 4> v{s.s0, s.s1, s.s2, s.s3};
  std::array<double, 4> o{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c)
      o[static_cast<std::size_t>(r)] += a(r, c) * v[static_cast<std::size_t>(c)];
  return {o[0], o[1], o[2], o[3]};
}

MuellerMatrix mueller_identity() {
  MuellerMatrix m;
  for (int k = 0; k < 4; ++k) m(k, k) = 1.0;
  return m;
}

MuellerMatrix depolarizer() {
  MuellerMatrix m;
  // eq 84
  m(0, 0) = 1.0;
  return m;
}

double degree_of_polarization(const StokesVector& s) {
  if (s.s0 == 0.0) return 0.0;  // no light: no polarization
  // eq 15
  return std::hypot(s.s1, s.s2, s.s3) / s.s0;
}

double degree_of_linear_polarization(const StokesVector& s) {
  if (s.s0 == 0.0) return 0.0;  // no light: no polarization
  // eq 16
  return std::hypot(s.s1, s.s2) / s.s0;
}

PolarizationBasis incident_basis(Vec3 wi) {
  PolarizationBasis b;
  b.k = -wi;
  b.s = plane_normal_of_beam(wi);
  // Normal incidence guard: the plane of incidence is undefined; the limit along phi_i = 0,
  // w x z -> (0, -sin theta, 0), is taken (geometry.h takes phi_i = 0 there too).
  if (b.s.x == 0.0 && b.s.y == 0.0) b.s = {0.0, -1.0, 0.0};
  b.p = cross(b.k, b.s);
  return b;
}

PolarizationBasis scattered_basis(Vec3 ws, Vec3 wi) {
  PolarizationBasis b;
  b.k = ws;
  b.s = plane_normal_of_beam(ws);
  // Normal viewing guard: the limit along phi_s = phi_i + 180 deg (geometry.h's choice for
  // w_s = z), where (w_s x z)/|w_s x z| -> -s_i.
  if (b.s.x == 0.0 && b.s.y == 0.0) b.s = -incident_basis(wi).s;
  b.p = cross(b.k, b.s);
  return b;
}

FacetRotation facet_rotation(const ScatterGeometry& g) {
  const PolarizationBasis bi = incident_basis(g.wi);
  const PolarizationBasis bo = scattered_basis(g.ws, g.wi);
  FacetRotation r;
  // Facet s of the incident beam along w_i x w_h = w_i x (w_s - w_i) / |h| (the difference is
  // exact near backscatter, where w_i x w_s would cancel).
  Vec3 sh = cross(g.wi, g.ws - g.wi);
  // eq 80 with the sign of eta_i: cos = s_i . s_h, sin = w_i . (s_i x s_h).
  if (!angle_about_axis(bi.s, sh, g.wi, r.cos_eta_i, r.sin_eta_i)) {
    // Backscatter / degenerate half vector guard (see the header): s_h = s_i.
    sh = bi.s;
    r.cos_eta_i = 1.0;
    r.sin_eta_i = 0.0;
  }
  // eq 81 with the sign of eta_o: s_h' = -s_h, cos = s_h' . s_o, sin = w_s . (s_h' x s_o).
  // angle_about_axis gives the angle from s_o to s_h'; eta_o is its negative.
  // Always succeeds: |s_h'| = |s_h| >= kFacetPlaneGuard (or 1 after the guard) and s_h' is
  // perpendicular to w_s (s_h is along w_i x w_s; after the guard w_s = +-w_i).
  double c = 1.0, s = 0.0;
  angle_about_axis(bo.s, -sh, g.ws, c, s);
  r.cos_eta_o = c;
  r.sin_eta_o = -s;
  return r;
}

JonesMatrix fresnel_jones(const FacetRotation& q, const FresnelAmplitudes& f) {
  const double ci = q.cos_eta_i, si = q.sin_eta_i, co = q.cos_eta_o, so = q.sin_eta_o;
  const cplx rs = f.r_s, rp = f.r_p;
  JonesMatrix j;
  // eq 79
  j.ss = rs * (ci * co) + rp * (si * so);
  j.ps = -rs * (co * si) + rp * (ci * so);
  j.sp = rp * (co * si) - rs * (ci * so);
  j.pp = rp * (ci * co) + rs * (si * so);
  return j;
}

JonesMatrix fresnel_jones(const ScatterGeometry& g, std::complex<double> index) {
  return fresnel_jones(facet_rotation(g), fresnel_amplitudes(g.cos_theta_d, index));
}

MuellerMatrix mueller_from_jones(const JonesMatrix& j) {
  const cplx ss = j.ss, ps = j.ps, sp = j.sp, pp = j.pp;
  const cplx I(0.0, 1.0);
  auto n2 = [](cplx z) { return std::norm(z); };
  auto cj = [](cplx z) { return std::conj(z); };
  MuellerMatrix m;
  // eq 82 (each F_xy is real; the real part drops the rounding residue of the imaginary part)
  m(0, 0) = n2(ss) + n2(sp) + n2(ps) + n2(pp);
  m(0, 1) = n2(ss) + n2(sp) - n2(ps) - n2(pp);
  m(0, 2) = (ss * cj(ps) + cj(ss) * ps + sp * cj(pp) + cj(sp) * pp).real();
  m(0, 3) = (I * (ps * cj(ss) - cj(ps) * ss) + I * (pp * cj(sp) - cj(pp) * sp)).real();
  m(1, 0) = n2(ss) - n2(sp) + n2(ps) - n2(pp);
  m(1, 1) = n2(ss) - n2(sp) - n2(ps) + n2(pp);
  m(1, 2) = (ss * cj(ps) + cj(ss) * ps - sp * cj(pp) - cj(sp) * pp).real();
  m(1, 3) = (I * (ps * cj(ss) - cj(ps) * ss) - I * (pp * cj(sp) - cj(pp) * sp)).real();
  m(2, 0) = (ss * cj(sp) + cj(ss) * sp + ps * cj(pp) + cj(ps) * pp).real();
  m(2, 1) = (ss * cj(sp) + cj(ss) * sp - ps * cj(pp) - cj(ps) * pp).real();
  m(2, 2) = (ss * cj(pp) + cj(ss) * pp + ps * cj(sp) + cj(ps) * sp).real();
  m(2, 3) = (I * (ps * cj(sp) - cj(ps) * sp) - I * (ss * cj(pp) - cj(ss) * pp)).real();
  m(3, 0) = (I * (ss * cj(sp) - cj(ss) * sp) + I * (ps * cj(pp) - cj(ps) * pp)).real();
  m(3, 1) = (I * (ss * cj(sp) - cj(ss) * sp) - I * (ps * cj(pp) - cj(ps) * pp)).real();
  m(3, 2) = (I * (ss * cj(pp) - cj(ss) * pp) + I * (ps * cj(sp) - cj(ps) * sp)).real();
  m(3, 3) = (ss * cj(pp) + cj(ss) * pp - ps * cj(sp) - cj(ps) * sp).real();
  // eq 83
  return 0.5 * m;
}

MuellerMatrix fresnel_mueller_facet(double cos_theta_d, std::complex<double> index) {
  const FresnelAmplitudes r = fresnel_amplitudes(cos_theta_d, index);
  const double Fs = std::norm(r.r_s), Fp = std::norm(r.r_p);
  const cplx x = r.r_s * std::conj(r.r_p);
  MuellerMatrix m;
  // eq 76
  m(0, 0) = 0.5 * (Fs + Fp);
  m(0, 1) = 0.5 * (Fs - Fp);
  m(1, 0) = 0.5 * (Fs - Fp);
  m(1, 1) = 0.5 * (Fs + Fp);
  m(2, 2) = x.real();
  m(2, 3) = x.imag();
  m(3, 2) = -x.imag();
  m(3, 3) = x.real();
  return m;
}

MuellerMatrix fresnel_mueller(const ScatterGeometry& g, std::complex<double> index) {
  return mueller_from_jones(fresnel_jones(g, index));
}

MuellerMatrix mbk_coherent_mueller(double sigma_s_um, double wavelength_um, double theta_i_rad,
                                   std::complex<double> index) {
  const double t = std::clamp(theta_i_rad, 0.0, 0.5 * kPi);
  const double c = t == 0.5 * kPi ? 0.0 : std::cos(t);
  const double theta_deg = t * kRadToDeg;
  const ScatterGeometry mirror = scatter_geometry_deg(theta_deg, 0.0, theta_deg, 180.0);
  // decision 1: exp(-g_s) x the Fresnel Mueller matrix at specular
  return std::exp(-mbk_specular_roughness_g(sigma_s_um, wavelength_um, c)) *
         fresnel_mueller(mirror, index);
}

MuellerMatrix microfacet_pbrdf(double surface_per_sr, const MuellerMatrix& fresnel,
                               double volumetric_per_sr, const MuellerMatrix& volumetric_mueller,
                               double rho_d) {
  MuellerMatrix out;
  for (std::size_t k = 0; k < 16; ++k) {
    // eq 85
    out.m[k] = surface_per_sr * fresnel.m[k] + volumetric_per_sr * volumetric_mueller.m[k];
  }
  // eq 85's Lambertian term with M_d (eq 84): only m00.
  out(0, 0) += rho_d / kPi;
  return out;
}

std::array<std::complex<double>, 16> coherency_matrix(const MuellerMatrix& m) {
  const cplx I(0.0, 1.0);
  // A of the header (Stokes from E (x) E*), and A^-1 = A^dagger / 2.
  const std::array<cplx, 16> A{1, 0, 0, 1, 1, 0, 0, -1, 0, 1, 1, 0, 0, I, -I, 0};
  auto a = [&](int r, int c) { return A[static_cast<std::size_t>(4 * r + c)]; };
  // N = A^-1 M A = A^dagger M A / 2.
  std::array<cplx, 16> MA{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      cplx acc = 0;
      for (int k = 0; k < 4; ++k) acc += m(r, k) * a(k, c);
      MA[static_cast<std::size_t>(4 * r + c)] = acc;
    }
  std::array<cplx, 16> N{};
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      cplx acc = 0;
      for (int k = 0; k < 4; ++k)
        acc += std::conj(a(k, r)) * MA[static_cast<std::size_t>(4 * k + c)];
      N[static_cast<std::size_t>(4 * r + c)] = 0.5 * acc;
    }
  // Reshuffle: H[(2a + c), (2b + d)] = N[(2a + b), (2c + d)] / 2.
  std::array<cplx, 16> H{};
  for (int ia = 0; ia < 2; ++ia)
    for (int ib = 0; ib < 2; ++ib)
      for (int ic = 0; ic < 2; ++ic)
        for (int id = 0; id < 2; ++id)
          H[static_cast<std::size_t>(4 * (2 * ia + ic) + (2 * ib + id))] =
              0.5 * N[static_cast<std::size_t>(4 * (2 * ia + ib) + (2 * ic + id))];
  return H;
}

std::array<double, 4> hermitian_eigenvalues(const std::array<std::complex<double>, 16>& h) {
  // Real symmetric embedding [[X, -Y], [Y, X]] of the Hermitian part X + iY of h.
  double a[8][8];
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const cplx v = 0.5 * (h[static_cast<std::size_t>(4 * r + c)] +
                            std::conj(h[static_cast<std::size_t>(4 * c + r)]));
      a[r][c] = v.real();
      a[r + 4][c + 4] = v.real();
      a[r][c + 4] = -v.imag();
      a[r + 4][c] = v.imag();
    }
  double frob2 = 0.0;
  for (auto& row : a)
    for (double v : row) frob2 += v * v;
  // Cyclic Jacobi: each rotation zeroes a[p][q]; the off-diagonal mass falls quadratically.
  // 30 sweeps are far more than an 8x8 matrix needs (typically 6-8).
  for (int sweep = 0; sweep < 30; ++sweep) {
    double off2 = 0.0;
    for (int p = 0; p < 8; ++p)
      for (int q = p + 1; q < 8; ++q) off2 += a[p][q] * a[p][q];
    if (off2 <= 1e-34 * frob2) break;
    for (int p = 0; p < 8; ++p)
      for (int q = p + 1; q < 8; ++q) {
        if (a[p][q] == 0.0) continue;
        const double theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q]);
        // Smaller root of t^2 + 2 t theta - 1 = 0 (rotation angle <= pi/4); for huge theta
        // t = 1/(2 theta) avoids overflow of theta^2.
        const double t = std::fabs(theta) > 1e150 ? 0.5 / theta
                                                  : std::copysign(1.0, theta) /
                                                        (std::fabs(theta) + std::hypot(theta, 1.0));
        const double c = 1.0 / std::hypot(t, 1.0), s = t * c;
        for (int k = 0; k < 8; ++k) {
          const double akp = a[k][p], akq = a[k][q];
          a[k][p] = c * akp - s * akq;
          a[k][q] = s * akp + c * akq;
        }
        for (int k = 0; k < 8; ++k) {
          const double apk = a[p][k], aqk = a[q][k];
          a[p][k] = c * apk - s * aqk;
          a[q][k] = s * apk + c * aqk;
        }
      }
  }
  std::array<double, 8> d{};
  for (int k = 0; k < 8; ++k) d[static_cast<std::size_t>(k)] = a[k][k];
  std::sort(d.begin(), d.end());
  // Each eigenvalue of h appears twice: average the pair.
  return {0.5 * (d[0] + d[1]), 0.5 * (d[2] + d[3]), 0.5 * (d[4] + d[5]), 0.5 * (d[6] + d[7])};
}

Realizability check_realizability(const MuellerMatrix& m, double rel_tol) {
  Realizability out;
  out.eigenvalues = hermitian_eigenvalues(coherency_matrix(m));
  double scale = 0.0;
  for (double v : m.m) scale = std::max(scale, std::fabs(v));
  out.realizable = out.eigenvalues[0] >= -rel_tol * scale;
  return out;
}

namespace {

// eqs 28-29 element by element (see the header): rho_00 first, the others to an absolute
// tolerance on the scale of rho_00.
MuellerReflectanceResult mueller_reflectance(const PolarimetricBrdfModel& model, double theta_rad,
                                             double phi_rad, double wavelength_um,
                                             const ReflectanceOptions& options, int columns,
                                             bool fixed_is_incident) {
  if (columns < 1 || columns > 4)
    throw InputError("Mueller reflectance: columns = " + std::to_string(columns) +
                     " is outside 1..4");
  const double width = model.lobe_width_rad(wavelength_um, theta_rad);
  auto integrate = [&](int row, int col, const ReflectanceOptions& o) {
    const BrdfFunction f = [&model, wavelength_um, row, col](const ScatterGeometry& g) {
      return model.eval(g, wavelength_um)(row, col);
    };
    return fixed_is_incident ? dhr(f, width, theta_rad, phi_rad, o)
                             : hdr(f, width, theta_rad, phi_rad, o);
  };
  MuellerReflectanceResult out;
  const ReflectanceResult r00 = integrate(0, 0, options);
  out.value(0, 0) = r00.value;
  out.error_estimate(0, 0) = r00.error_estimate;
  out.evaluations = r00.evaluations;
  out.converged = r00.converged;
  ReflectanceOptions element = options;
  element.abs_tol = std::max(options.abs_tol, options.rel_tol * std::fabs(r00.value));
  for (int row = 0; row < 4; ++row)
    for (int col = 0; col < columns; ++col) {
      if (row == 0 && col == 0) continue;
      const ReflectanceResult r = integrate(row, col, element);
      out.value(row, col) = r.value;
      out.error_estimate(row, col) = r.error_estimate;
      out.evaluations += r.evaluations;
      out.converged = out.converged && r.converged;
    }
  return out;
}

}  // namespace

MuellerReflectanceResult mueller_dhr(const PolarimetricBrdfModel& model, double theta_i_rad,
                                     double phi_i_rad, double wavelength_um,
                                     const ReflectanceOptions& options, int columns) {
  return mueller_reflectance(model, theta_i_rad, phi_i_rad, wavelength_um, options, columns, true);
}

MuellerReflectanceResult mueller_hdr(const PolarimetricBrdfModel& model, double theta_s_rad,
                                     double phi_s_rad, double wavelength_um,
                                     const ReflectanceOptions& options, int columns) {
  return mueller_reflectance(model, theta_s_rad, phi_s_rad, wavelength_um, options, columns, false);
}

StokesVector polarized_emissivity(const MuellerMatrix& rho) {
  // eq 24
  return {1.0 - rho(0, 0), -rho(1, 0), -rho(2, 0), -rho(3, 0)};
}

PolarizedEmissivityResult polarized_emissivity(const PolarimetricBrdfModel& model,
                                               double theta_s_rad, double phi_s_rad,
                                               double wavelength_um,
                                               const ReflectanceOptions& options) {
  const MuellerReflectanceResult r =
      mueller_hdr(model, theta_s_rad, phi_s_rad, wavelength_um, options, 1);
  PolarizedEmissivityResult out;
  out.emissivity = polarized_emissivity(r.value);
  out.error_estimate = {r.error_estimate(0, 0), r.error_estimate(1, 0), r.error_estimate(2, 0),
                        r.error_estimate(3, 0)};
  out.evaluations = r.evaluations;
  out.converged = r.converged;
  return out;
}

PolarizationSignature polarization_signature(const PolarimetricBrdfModel& model,
                                             const ScatterGeometry& g, double wavelength_um,
                                             double solar_irradiance_W_m2_um, double temperature_K,
                                             const StokesVector& emissivity) {
  PolarizationSignature out;
  const double E = solar_irradiance_W_m2_um * g.cos_theta_i;
  // eq 2's L_S with the pBRDF: the unpolarized sun (1, 0, 0, 0) selects column 0.
  const MuellerMatrix f = model.eval(g, wavelength_um);
  out.reflected_solar = {E * f(0, 0), E * f(1, 0), E * f(2, 0), E * f(3, 0)};
  const double LB = planck_radiance(wavelength_um, temperature_K);
  // eq 24 times the blackbody radiance (eq 23)
  out.emitted = {emissivity.s0 * LB, emissivity.s1 * LB, emissivity.s2 * LB, emissivity.s3 * LB};
  out.total = {out.reflected_solar.s0 + out.emitted.s0, out.reflected_solar.s1 + out.emitted.s1,
               out.reflected_solar.s2 + out.emitted.s2, out.reflected_solar.s3 + out.emitted.s3};
  out.dolp_reflected = degree_of_linear_polarization(out.reflected_solar);
  out.dolp_emitted = degree_of_linear_polarization(out.emitted);
  out.dolp_total = degree_of_linear_polarization(out.total);
  out.dop_total = degree_of_polarization(out.total);
  return out;
}

}  // namespace brdf::phys
