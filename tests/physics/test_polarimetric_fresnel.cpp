// Fresnel Jones -> Mueller matrices (eqs 76-83), depolarizer (84), DoP/DoLP (15-16) and the
// Cloude realizability criterion. References: the special cases the seed states after eq 83,
// eq 76 at exact specular, textbook facts (Brewster angle, handedness reversal by a
// normal-incidence mirror), and an independent 3-D Jones calculus written here.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <complex>
#include <random>
#include <sstream>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/fresnel.h"
#include "lut/physics/geometry.h"
#include "lut/physics/polarimetric.h"

namespace brdf::phys {
namespace {

using cplx = std::complex<double>;

// Indices used throughout: dielectrics (kappa = 0), a metal with n < 1 (the seed's hard case
// 0.25 + 3i), strong absorbers, an almost index-matched medium.
const std::vector<cplx> kIndices = {{1.5, 0.0},   {4.0, 0.0},    {0.25, 3.0}, {2.2, 0.05},
                                    {12.0, 40.0}, {1.0001, 0.0}, {3.0, 3.0}};

// Conditioning allowance for nearly index-matched media: fresnel.h's r_p = (n~^2 c - w) /
// (n~^2 c + w) cancels by a factor ~1/|n~ - 1|, so two correct evaluations whose cos(theta_d)
// differ by one ulp differ by ~1e-16/|n~ - 1| relative. Tolerances are multiplied by this.
double conditioning(cplx n) { return std::max(1.0, 1e-3 / std::abs(n - 1.0)); }

Vec3 random_upper_direction(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> th(0.0, kPi / 2), ph(0.0, kTwoPi);
  return direction_from_angles(th(rng), ph(rng));
}

double max_abs(const MuellerMatrix& m) {
  double v = 0;
  for (double x : m.m) v = std::max(v, std::fabs(x));
  return v;
}

// ---------------------------------------------------------------------------------------
// Independent Jones calculus with explicit 3-D field vectors (no eta angles, no eq 79/82).
// ---------------------------------------------------------------------------------------
struct CVec3 {
  cplx x, y, z;
};
CVec3 operator*(cplx a, Vec3 v) { return {a * v.x, a * v.y, a * v.z}; }
CVec3 operator+(CVec3 a, CVec3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
cplx cdot(CVec3 a, Vec3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }  // bilinear (no conj)

// The header's beam bases, built from their definitions.
Vec3 beam_s(Vec3 w) { return normalized(cross(w, {0, 0, 1})); }
void test_bases(Vec3 wi, Vec3 ws, Vec3& si, Vec3& pi, Vec3& so, Vec3& po) {
  si = (std::hypot(wi.x, wi.y) > 0) ? beam_s(wi) : Vec3{0, -1, 0};
  so = (std::hypot(ws.x, ws.y) > 0) ? beam_s(ws) : -si;
  pi = cross(-wi, si);
  po = cross(ws, so);
}

// Physical Jones matrix: the incident field E = E_s s_i + E_p p_i is split on the facet's own
// (s_f, p_f) basis, reflected with r_s, r_p (fresnel.h: p = k x s on both beams, one s_f),
// and projected on the scattered basis. Returns [[ss, ps], [sp, pp]].
std::array<cplx, 4> jones_3d(Vec3 wi, Vec3 ws, cplx index) {
  Vec3 si, pi, so, po;
  test_bases(wi, ws, si, pi, so, po);
  const Vec3 ki = -wi, ko = ws;
  const Vec3 hsum = wi + ws;
  const Vec3 h = normalized(hsum);
  Vec3 sf = cross(ki, h);
  if (norm(sf) < 1e-200) {
    // Normal incidence on the facet: any s_f perpendicular to k_i gives the same result.
    sf = cross(ki, std::fabs(ki.x) < 0.9 ? Vec3{1, 0, 0} : Vec3{0, 1, 0});
  }
  // Near backscatter k_i x h is a difference of nearly equal products whose direction is
  // uncertain; remove its rounding component along k_i so that s_f is exactly transverse
  // (its direction in the transverse plane does not matter there).
  sf = normalized(sf - dot(sf, ki) * ki);
  const Vec3 pf_in = cross(ki, sf), pf_out = cross(ko, sf);
  // cos(theta_d) = |w_i + w_s| / 2 (the dot product w_i . h loses accuracy near grazing facets).
  const double cos_theta_d = std::clamp(norm(hsum) / 2.0, 0.0, 1.0);
  const FresnelAmplitudes r = fresnel_amplitudes(cos_theta_d, index);
  std::array<cplx, 4> J{};
  for (int col = 0; col < 2; ++col) {
    const CVec3 E = (col == 0) ? cplx(1.0) * si : cplx(1.0) * pi;
    const cplx a = cdot(E, sf), b = cdot(E, pf_in);
    const CVec3 Er = (r.r_s * a) * sf + (r.r_p * b) * pf_out;
    J[static_cast<std::size_t>(col)] = cdot(Er, so);      // row s
    J[static_cast<std::size_t>(2 + col)] = cdot(Er, po);  // row p
  }
  return J;  // {ss, ps, sp, pp} in row-major order
}

// Standard Mueller-Jones product M = A (J (x) J*) A^-1, A^-1 = A^dagger / 2.
MuellerMatrix mueller_by_kronecker(const std::array<cplx, 4>& J) {
  const cplx I(0, 1);
  const cplx A[4][4] = {{1, 0, 0, 1}, {1, 0, 0, -1}, {0, 1, 1, 0}, {0, I, -I, 0}};
  cplx K[4][4];
  for (int a = 0; a < 2; ++a)
    for (int b = 0; b < 2; ++b)
      for (int c = 0; c < 2; ++c)
        for (int d = 0; d < 2; ++d)
          K[2 * a + b][2 * c + d] = J[static_cast<std::size_t>(2 * a + c)] *
                                    std::conj(J[static_cast<std::size_t>(2 * b + d)]);
  MuellerMatrix M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      cplx acc = 0;
      for (int k = 0; k < 4; ++k)
        for (int l = 0; l < 4; ++l) acc += A[r][k] * K[k][l] * std::conj(A[c][l]) * 0.5;
      M(r, c) = acc.real();
    }
  return M;
}

TEST(PolarimetricFresnel, BeamBasesAreRightHandedAndFollowTheNormalLimits) {
  // Header conventions: (s, p, k) orthonormal and right-handed, k = -w_i or w_s, s
  // perpendicular to the plane of the beam and z; at the normal s_i = -y and s_o = -s_i.
  // Tolerance 1e-15.
  std::mt19937_64 rng(13);
  for (int k = 0; k < 500; ++k) {
    const Vec3 wi = (k == 0) ? Vec3{0, 0, 1} : random_upper_direction(rng);
    const Vec3 ws = (k < 2) ? Vec3{0, 0, 1} : random_upper_direction(rng);
    for (const PolarizationBasis& b : {incident_basis(wi), scattered_basis(ws, wi)}) {
      EXPECT_NEAR(norm(b.s), 1.0, 1e-15);
      EXPECT_NEAR(norm(b.p), 1.0, 1e-15);
      EXPECT_NEAR(dot(b.s, b.k), 0.0, 1e-15);
      EXPECT_NEAR(dot(b.s, {0, 0, 1}), 0.0, 1e-15);
      const Vec3 sxp = cross(b.s, b.p);
      EXPECT_NEAR(norm(sxp - b.k), 0.0, 1e-15);
    }
    EXPECT_NEAR(norm(incident_basis(wi).k + wi), 0.0, 0.0);
    EXPECT_NEAR(norm(scattered_basis(ws, wi).k - ws), 0.0, 0.0);
  }
  const PolarizationBasis bi = incident_basis({0, 0, 1});
  EXPECT_EQ(bi.s.y, -1.0);
  EXPECT_EQ(scattered_basis({0, 0, 1}, {0, 0, 1}).s.y, 1.0);
  const Vec3 wi = direction_from_deg(30, 70);
  const Vec3 so = scattered_basis({0, 0, 1}, wi).s, si = incident_basis(wi).s;
  EXPECT_NEAR(norm(so + si), 0.0, 1e-15);
}

TEST(PolarimetricFresnel, AgreesWithIndependent3dJonesCalculusOnRandomGeometries) {
  // Reference: explicit 3-D fields above. Tolerance 1e-14 of m00 per element (the README's
  // measured 2e-15 with a margin of 5: both sides round a dozen complex products), times
  // conditioning(n) (measured worst: printed and recorded), and the library's Jones matrix
  // equals minus the physical one (header).
  std::mt19937_64 rng(20240611);
  double worst = 0.0;
  for (int k = 0; k < 4000; ++k) {
    const Vec3 wi = random_upper_direction(rng), ws = random_upper_direction(rng);
    const cplx n = kIndices[static_cast<std::size_t>(k) % kIndices.size()];
    const ScatterGeometry g = make_scatter_geometry(wi, ws);
    const MuellerMatrix M = fresnel_mueller(g, n);
    const std::array<cplx, 4> Jt = jones_3d(wi, ws, n);
    const MuellerMatrix R = mueller_by_kronecker(Jt);
    for (int e = 0; e < 16; ++e) {
      const double d =
          std::fabs(M.m[static_cast<std::size_t>(e)] - R.m[static_cast<std::size_t>(e)]) / R(0, 0);
      if (conditioning(n) == 1.0) worst = std::max(worst, d);
      ASSERT_LT(d, 1e-14 * conditioning(n)) << "element " << e << " k " << k;
    }
    const JonesMatrix J = fresnel_jones(g, n);
    const double scale = std::sqrt(2.0 * R(0, 0)) * conditioning(n);
    EXPECT_LT(std::abs(J.ss + Jt[0]), 1e-12 * scale);
    EXPECT_LT(std::abs(J.ps + Jt[1]), 1e-12 * scale);
    EXPECT_LT(std::abs(J.sp + Jt[2]), 1e-12 * scale);
    EXPECT_LT(std::abs(J.pp + Jt[3]), 1e-12 * scale);
  }
  std::ostringstream os;
  os << worst;
  RecordProperty("worst_relative_deviation", os.str());
  std::printf(
      "[ measured ] Fresnel Mueller vs 3-D Jones, 4000 geometries: worst %.2g of m00 "
      "(bound 1e-14)\n",
      worst);
}

TEST(PolarimetricFresnel, AgreesWithIndependentJonesAtTheSingularGeometries) {
  // Normal incidence, normal viewing, exact backscatter, exact specular, both, grazing.
  // Reference: the 3-D Jones calculus; tolerance 1e-12 of m00. (w_s = -w_i has no facet and
  // no physical answer; see DegenerateHalfVectorStaysFiniteAndRealizable.)
  const std::vector<std::array<double, 4>> cases = {
      {0, 0, 0, 0},      {0, 0, 30, 77},     {40, 20, 0, 0},  {35, 10, 35, 10},
      {35, 10, 35, 190}, {89.9, 0, 89.9, 0}, {90, 0, 90, 0},  {90, 30, 45, 250},
      {60, 0, 60, 180},  {1e-7, 0, 1e-7, 0}, {0, 0, 1e-9, 45}};
  for (const cplx n : kIndices)
    for (const auto& c : cases) {
      const ScatterGeometry g = scatter_geometry_deg(c[0], c[1], c[2], c[3]);
      const MuellerMatrix M = fresnel_mueller(g, n);
      const MuellerMatrix R = mueller_by_kronecker(jones_3d(g.wi, g.ws, n));
      for (int e = 0; e < 16; ++e)
        EXPECT_NEAR(M.m[static_cast<std::size_t>(e)], R.m[static_cast<std::size_t>(e)],
                    1e-12 * conditioning(n) * R(0, 0))
            << "element " << e << " at " << c[0] << "," << c[1] << "," << c[2] << "," << c[3];
    }
}

TEST(PolarimetricFresnel, DegenerateHalfVectorStaysFiniteAndRealizable) {
  // w_s = -w_i on the horizon: the facet is undefined, s_h = s_i is taken (header); the
  // matrix must still be finite, a Mueller-Jones matrix, with m00 = F(90 deg) = 1.
  const Vec3 wi = direction_from_deg(90, 30);
  const ScatterGeometry g = make_scatter_geometry(wi, -wi);
  ASSERT_TRUE(g.degenerate_half_vector);
  for (const cplx n : kIndices) {
    const MuellerMatrix M = fresnel_mueller(g, n);
    for (double v : M.m) EXPECT_TRUE(std::isfinite(v));
    EXPECT_NEAR(M(0, 0), 1.0, 1e-15);
    EXPECT_TRUE(check_realizability(M).realizable);
  }
}

TEST(PolarimetricFresnel, InPlaneSymmetryOfTheSeed) {
  // Seed, after eq 83: in-plane, F00 = F11, F01 = F10, F22 = F33, F23 = -F32, others 0.
  // Tolerance 1e-15 of m00 (the rotations are exactly 0 or pi in-plane).
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> th(0.0, 89.9);
  for (int k = 0; k < 500; ++k) {
    const double phi_s = (k % 2 == 0) ? 180.0 : 0.0;
    const double phi_i = (k % 3 == 0) ? 0.0 : 37.0;
    const ScatterGeometry g = scatter_geometry_deg(th(rng), phi_i, th(rng), phi_i + phi_s);
    const MuellerMatrix M =
        fresnel_mueller(g, kIndices[static_cast<std::size_t>(k) % kIndices.size()]);
    const double tol = 1e-15 * M(0, 0) + 1e-300;
    EXPECT_NEAR(M(0, 0), M(1, 1), 4 * tol);
    EXPECT_NEAR(M(0, 1), M(1, 0), 4 * tol);
    EXPECT_NEAR(M(2, 2), M(3, 3), 4 * tol);
    EXPECT_NEAR(M(2, 3), -M(3, 2), 4 * tol);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) {
        const bool block = (r < 2 && c < 2) || (r >= 2 && c >= 2);
        if (!block) { EXPECT_NEAR(M(r, c), 0.0, 4 * tol) << r << c; }
      }
  }
}

TEST(PolarimetricFresnel, RealIndexGivesNoCircularCoupling) {
  // Seed, after eq 83: a real index (n > sin theta_d, no total-reflection phase) gives a real
  // Jones matrix, so F3x = Fx3 = 0 for x != 3, for any geometry. Tolerance 1e-15 of m00.
  std::mt19937_64 rng(11);
  for (const double n : {1.2, 1.5, 2.4, 4.0, 10.0})
    for (int k = 0; k < 400; ++k) {
      const MuellerMatrix M = fresnel_mueller(
          make_scatter_geometry(random_upper_direction(rng), random_upper_direction(rng)),
          {n, 0.0});
      for (int x = 0; x < 3; ++x) {
        EXPECT_NEAR(M(3, x), 0.0, 1e-15 * M(0, 0));
        EXPECT_NEAR(M(x, 3), 0.0, 1e-15 * M(0, 0));
      }
    }
  // The exception: kappa = 0 with n < 1 reflects totally beyond sin(theta_d) = n with a phase
  // difference between r_s and r_p, which couples into circular polarization.
  const ScatterGeometry g = scatter_geometry_deg(70.0, 0.0, 50.0, 120.0);
  const MuellerMatrix M = fresnel_mueller(g, {0.5, 0.0});
  ASSERT_GT(g.sin_theta_d, 0.5);
  EXPECT_GT(std::fabs(M(3, 2)) + std::fabs(M(2, 3)), 0.1 * M(0, 0));
}

TEST(PolarimetricFresnel, ExactSpecularEqualsEq76) {
  // At exact specular the incident, facet and scattered s vectors coincide up to sign:
  // F(w_i, w_s) = F_h(theta_i) of eq 76. Tolerance 1e-15 of m00.
  for (const cplx n : kIndices)
    for (double ti : {0.0, 1e-8, 5.0, 30.0, 56.31, 75.0, 89.0, 89.9999})
      for (double phi : {0.0, 33.0, 180.0, 271.0}) {
        const Vec3 wi = direction_from_deg(ti, phi);
        const ScatterGeometry g = make_scatter_geometry(wi, mirror_direction(wi));
        ASSERT_EQ(g.theta_h_rad, 0.0);
        const MuellerMatrix M = fresnel_mueller(g, n);
        const MuellerMatrix E = fresnel_mueller_facet(g.cos_theta_d, n);
        for (int e = 0; e < 16; ++e)
          EXPECT_NEAR(M.m[static_cast<std::size_t>(e)], E.m[static_cast<std::size_t>(e)],
                      1e-15 * E(0, 0))
              << e << " ti " << ti << " phi " << phi;
      }
}

TEST(PolarimetricFresnel, M00IsTheUnpolarizedFresnelEverywhere) {
  // m00 = F(theta_d) (eq 22) for every geometry, including the guards, because the rotations
  // are unitary: continuity of m00 across the guards. Tolerance 2e-15 relative (rounding of
  // the sum of four squared moduli against two).
  std::mt19937_64 rng(3);
  for (int k = 0; k < 3000; ++k) {
    const ScatterGeometry g =
        make_scatter_geometry(random_upper_direction(rng), random_upper_direction(rng));
    const cplx n = kIndices[static_cast<std::size_t>(k) % kIndices.size()];
    const double F = fresnel_unpolarized(g.cos_theta_d, n);
    EXPECT_NEAR(fresnel_mueller(g, n)(0, 0), F, 2e-15 * F);
  }
  for (const auto& c : std::vector<std::array<double, 4>>{{0, 0, 0, 0},
                                                          {0, 0, 40, 10},
                                                          {40, 0, 0, 0},
                                                          {50, 20, 50, 20},
                                                          {90, 0, 90, 180},
                                                          {1e-300, 0, 1e-300, 0}}) {
    const ScatterGeometry g = scatter_geometry_deg(c[0], c[1], c[2], c[3]);
    for (const cplx n : kIndices) {
      const double F = fresnel_unpolarized(g.cos_theta_d, n);
      EXPECT_NEAR(fresnel_mueller(g, n)(0, 0), F, 2e-15 * F);
    }
  }
}

TEST(PolarimetricFresnel, ContinuousIntoTheNormalIncidenceAndBackscatterGuards) {
  // Approaching a guarded point along the conventions' limits, every element converges to the
  // guarded value linearly: max |M(eps) - M(0)| <= 20 eps m00 for eps = 1e-3, 1e-5, 1e-7 rad
  // (a jump, i.e. a wrong limit, would stay O(m00)). Limits: normal incidence along phi_i = 0;
  // normal viewing along phi_s = phi_i + 180 deg; exact backscatter from any side.
  const cplx n(0.25, 3.0);
  auto max_diff = [&](const ScatterGeometry& a, const ScatterGeometry& b) {
    const MuellerMatrix A = fresnel_mueller(a, n), B = fresnel_mueller(b, n);
    double d = 0;
    for (int e = 0; e < 16; ++e)
      d = std::max(
          d,
          std::fabs(A.m[static_cast<std::size_t>(e)] - B.m[static_cast<std::size_t>(e)]) / B(0, 0));
    return d;
  };
  const ScatterGeometry normal_in = scatter_geometry_deg(0.0, 0.0, 40.0, 70.0);
  const ScatterGeometry normal_out = scatter_geometry_deg(40.0, 25.0, 0.0, 0.0);
  const ScatterGeometry back = scatter_geometry_deg(50.0, 10.0, 50.0, 10.0);
  for (double eps : {1e-3, 1e-5, 1e-7}) {
    const double eps_deg = eps * kRadToDeg;
    EXPECT_LE(max_diff(scatter_geometry_deg(eps_deg, 0.0, 40.0, 70.0), normal_in), 20 * eps);
    EXPECT_LE(max_diff(scatter_geometry_deg(40.0, 25.0, eps_deg, 205.0), normal_out), 20 * eps);
    for (double dphi : {0.0, 90.0, 200.0}) {
      const Vec3 off = direction_from_angles(eps, dphi * kDegToRad);
      const Vec3 ws = normalized(back.wi + Vec3{off.x, off.y, 0.0});
      EXPECT_LE(max_diff(make_scatter_geometry(back.wi, ws), back), 20 * eps) << dphi;
    }
  }
}

TEST(PolarimetricFresnel, NormalIncidenceMirrorReversesHandedness) {
  // Textbook (e.g. Chipman, Polarized Light and Optical Systems, ch. 8): a mirror at normal
  // incidence is R0 diag(1, 1, -1, -1): +45 deg becomes -45 deg and right circular becomes
  // left (in each beam's own basis). Tolerance 1e-15 of m00, divided by |n~ - 1| when that
  // is small: fresnel.h's r_p = (n~^2 - n~)/(n~^2 + n~) cancels like 1e-16/|n~ - 1| there.
  for (const cplx n : kIndices) {
    const MuellerMatrix M = fresnel_mueller(scatter_geometry_deg(0, 0, 0, 0), n);
    const double R0 = fresnel_unpolarized(1.0, n);
    const double tol = 1e-15 * R0 / std::min(1.0, std::abs(n - 1.0));
    const double d[4] = {1, 1, -1, -1};
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) EXPECT_NEAR(M(r, c), r == c ? d[r] * R0 : 0.0, tol);
  }
}

TEST(PolarimetricFresnel, BrewsterAngleReflectsPurelySPolarizedLight) {
  // Textbook: at tan(theta_B) = n a dielectric has r_p = 0, so unpolarized light is
  // reflected fully s-polarized: s1/s0 = +1, DoLP = 1 (eq 16). Tolerance 1e-12.
  for (const double n : {1.5, 2.4, 4.0}) {
    const double tb = std::atan(n) * kRadToDeg;
    const MuellerMatrix M = fresnel_mueller(scatter_geometry_deg(tb, 0.0, tb, 180.0), {n, 0.0});
    const StokesVector out = M * StokesVector{1, 0, 0, 0};
    EXPECT_NEAR(out.s1 / out.s0, 1.0, 1e-12);
    EXPECT_NEAR(degree_of_linear_polarization(out), 1.0, 1e-12);
    EXPECT_NEAR(degree_of_polarization(out), 1.0, 1e-12);
  }
}

TEST(PolarimetricFresnel, NonDepolarizingMatricesKeepFullPolarization) {
  // A Mueller-Jones matrix maps fully polarized light to fully polarized light (DoP = 1,
  // eq 14). Random geometries, indices and input states; tolerance 1e-12.
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 1000; ++k) {
    const MuellerMatrix M = fresnel_mueller(
        make_scatter_geometry(random_upper_direction(rng), random_upper_direction(rng)),
        kIndices[static_cast<std::size_t>(k) % kIndices.size()]);
    Vec3 v = normalized({u(rng), u(rng), u(rng)});
    const StokesVector out = M * StokesVector{1, v.x, v.y, v.z};
    EXPECT_NEAR(degree_of_polarization(out), 1.0, 1e-12);
  }
}

TEST(PolarimetricFresnel, DegreeOfPolarizationDefinitions) {
  // eqs 15-16 by hand; no light gives 0 (guard).
  EXPECT_DOUBLE_EQ(degree_of_polarization({2, 1, 1, 1}), std::sqrt(3.0) / 2);
  EXPECT_DOUBLE_EQ(degree_of_linear_polarization({2, 1, 1, 1}), std::sqrt(2.0) / 2);
  EXPECT_EQ(degree_of_linear_polarization({1, 0, 0, 1}), 0.0);
  EXPECT_EQ(degree_of_polarization({0, 0, 0, 0}), 0.0);
  // eq 17, ideal horizontal (s) polarizer: unpolarized in -> half intensity, DoP = 1.
  MuellerMatrix Mh;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) Mh(r, c) = 0.5;
  const StokesVector out = Mh * StokesVector{1, 0, 0, 0};
  EXPECT_DOUBLE_EQ(out.s0, 0.5);
  EXPECT_DOUBLE_EQ(degree_of_polarization(out), 1.0);
}

// ---------------------------------------------------------------------------------------
// Realizability
// ---------------------------------------------------------------------------------------

TEST(PolarimetricRealizability, HermitianEigenvaluesOfKnownSpectra) {
  // Reference: H = U diag(lambda) U^dagger with a random unitary U (Gram-Schmidt of random
  // complex vectors). Tolerance 1e-14 of the largest |lambda|.
  std::mt19937_64 rng(99);
  std::normal_distribution<double> g(0.0, 1.0);
  for (int trial = 0; trial < 200; ++trial) {
    std::array<std::array<cplx, 4>, 4> U{};
    for (int c = 0; c < 4; ++c) {
      std::array<cplx, 4> v{};
      for (auto& x : v) x = {g(rng), g(rng)};
      for (int p = 0; p < c; ++p) {
        cplx proj = 0;
        for (int r = 0; r < 4; ++r)
          proj += std::conj(U[static_cast<std::size_t>(p)][static_cast<std::size_t>(r)]) *
                  v[static_cast<std::size_t>(r)];
        for (int r = 0; r < 4; ++r)
          v[static_cast<std::size_t>(r)] -=
              proj * U[static_cast<std::size_t>(p)][static_cast<std::size_t>(r)];
      }
      double nn = 0;
      for (auto& x : v) nn += std::norm(x);
      for (auto& x : v) x /= std::sqrt(nn);
      U[static_cast<std::size_t>(c)] = v;
    }
    std::array<double, 4> lam{g(rng), g(rng), 1e-3 * g(rng), (trial % 2) ? 0.0 : 5.0 * g(rng)};
    std::array<cplx, 16> H{};
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        for (int k = 0; k < 4; ++k)
          H[static_cast<std::size_t>(4 * r + c)] +=
              U[static_cast<std::size_t>(k)][static_cast<std::size_t>(r)] *
              lam[static_cast<std::size_t>(k)] *
              std::conj(U[static_cast<std::size_t>(k)][static_cast<std::size_t>(c)]);
    const std::array<double, 4> ev = hermitian_eigenvalues(H);
    std::sort(lam.begin(), lam.end());
    double scale = 0;
    for (double l : lam) scale = std::max(scale, std::fabs(l));
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(ev[static_cast<std::size_t>(k)], lam[static_cast<std::size_t>(k)], 1e-14 * scale);
  }
}

TEST(PolarimetricRealizability, HermitianEigenvaluesGuards) {
  // Zero matrix (no rotation at all) and a rotation angle far below 1e-150 (the t = 1/(2
  // theta) branch, where theta^2 would overflow): finite, exact to rounding.
  EXPECT_EQ(hermitian_eigenvalues({}), (std::array<double, 4>{0, 0, 0, 0}));
  std::array<cplx, 16> H{};
  H[5] = 1.0;  // diag(0, 1, 2, 3) ...
  H[10] = 2.0;
  H[15] = 3.0;
  H[1] = {1e-160, 1e-160};  // ... with a tiny coupling of the first two
  H[4] = std::conj(H[1]);
  const std::array<double, 4> ev = hermitian_eigenvalues(H);
  EXPECT_NEAR(ev[0], 0.0, 1e-300);
  EXPECT_DOUBLE_EQ(ev[1], 1.0);
  EXPECT_DOUBLE_EQ(ev[2], 2.0);
  EXPECT_DOUBLE_EQ(ev[3], 3.0);
}

TEST(PolarimetricRealizability, CoherencySpectraOfKnownMuellerMatrices) {
  // Cloude: identity and the ideal polarizer (eq 17) are Mueller-Jones (one eigenvalue m00,
  // three 0); the ideal depolarizer (eq 84) has four eigenvalues m00/4; diag(1, 1, 1, -1)
  // maps Stokes vectors to Stokes vectors but is not physical (eigenvalue -1/2, by hand).
  // Tolerance 1e-15.
  auto expect_spectrum = [](const MuellerMatrix& M, std::array<double, 4> want, bool ok) {
    const Realizability r = check_realizability(M);
    for (int k = 0; k < 4; ++k)
      EXPECT_NEAR(r.eigenvalues[static_cast<std::size_t>(k)], want[static_cast<std::size_t>(k)],
                  1e-15);
    EXPECT_EQ(r.realizable, ok);
  };
  expect_spectrum(mueller_identity(), {0, 0, 0, 1}, true);
  expect_spectrum(depolarizer(), {0.25, 0.25, 0.25, 0.25}, true);
  MuellerMatrix Mh;
  for (int r = 0; r < 2; ++r)
    for (int c = 0; c < 2; ++c) Mh(r, c) = 0.5;
  expect_spectrum(Mh, {0, 0, 0, 0.5}, true);
  MuellerMatrix T = mueller_identity();
  T(3, 3) = -1.0;
  expect_spectrum(T, {-0.5, 0.5, 0.5, 0.5}, false);
  // Diattenuation beyond 1 (m01 > m00) is unphysical too.
  MuellerMatrix D = depolarizer();
  D(0, 1) = 1.1;
  EXPECT_FALSE(check_realizability(D).realizable);
}

TEST(PolarimetricRealizability, EveryFresnelMuellerMatrixIsAPureJonesMatrix) {
  // Random geometries and indices, including 0.25 + 3i and kappa = 0 (and n < 1 with
  // kappa = 0): the coherency matrix has rank 1, its eigenvalue m00 (tolerance 1e-12
  // relative) and three zeros (|lambda| <= 1e-12 m00), so each matrix is realizable.
  std::mt19937_64 rng(2718);
  std::vector<cplx> indices = kIndices;
  indices.push_back({0.5, 0.0});
  for (int k = 0; k < 3000; ++k) {
    const MuellerMatrix M = fresnel_mueller(
        make_scatter_geometry(random_upper_direction(rng), random_upper_direction(rng)),
        indices[static_cast<std::size_t>(k) % indices.size()]);
    const Realizability r = check_realizability(M);
    ASSERT_TRUE(r.realizable) << k;
    EXPECT_NEAR(r.eigenvalues[3], M(0, 0), 1e-12 * M(0, 0));
    for (int e = 0; e < 3; ++e)
      EXPECT_LE(std::fabs(r.eigenvalues[static_cast<std::size_t>(e)]), 1e-12 * M(0, 0));
    // Every Mueller element is bounded by m00 (a consequence of realizability).
    EXPECT_LE(max_abs(M), M(0, 0) * (1 + 1e-12));
  }
}

}  // namespace
}  // namespace brdf::phys
