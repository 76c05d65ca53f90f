// Fresnel amplitudes (eqs 19-20) against an independent long-double evaluation of the literal
// equations, in particular near index matching (n~ -> 1), where the literal double form loses
// relative accuracy in proportion to 1 / |n~ - 1|.
#include <gtest/gtest.h>

#include <cmath>
#include <complex>

#include "lut/physics/fresnel.h"

namespace brdf::phys {
namespace {

using cld = std::complex<long double>;

// eqs 19-20 literally, in long double (64-bit significand), decaying branch of the root.
struct LdAmplitudes {
  cld r_s, r_p;
};
LdAmplitudes literal_ld(long double c, cld n) {
  const long double s2 = (1.0L - c) * (1.0L + c);
  cld w = std::sqrt(n * n - s2);
  if (w.imag() < 0) w = -w;
  return {(c - w) / (c + w), (n * n * c - w) / (n * n * c + w)};
}

double relative_error(std::complex<double> got, cld want) {
  const cld g(got.real(), got.imag());
  return static_cast<double>(std::abs(g - want) / std::abs(want));
}

TEST(Fresnel, AmplitudesMatchTheLiteralEquationsOnMetalsAndDielectrics) {
  for (const std::complex<double> n :
       {std::complex<double>{1.5, 0.0}, {7.12, 29.0}, {2.4, 0.3}, {0.4, 4.0}})
    for (double deg = 0; deg < 90; deg += 7.5) {
      const double c = std::cos(deg * 3.14159265358979323846 / 180);
      const FresnelAmplitudes r = fresnel_amplitudes(c, n);
      const LdAmplitudes ref = literal_ld(c, cld(n.real(), n.imag()));
      EXPECT_LT(relative_error(r.r_s, ref.r_s), 1e-14) << n << " at " << deg << " deg";
      if (std::abs(ref.r_p) > 1e-6) {  // away from Brewster's zero of r_p
        EXPECT_LT(relative_error(r.r_p, ref.r_p), 1e-13) << n << " at " << deg << " deg";
      }
    }
}

// n~ = 1 + 1e-6 (+ 1e-7 i): the long-double reference keeps ~1e-13 relative there, the literal
// double form only ~1e-10. Also the limit: F -> 0 as (n - 1)^2 / 4 at normal incidence.
TEST(Fresnel, NearIndexMatchingKeepsFullRelativeAccuracy) {
  for (const std::complex<double> n :
       {std::complex<double>{1.0 + 1e-6, 0.0}, {1.0 - 1e-6, 1e-7}, {1.0 + 3e-7, 2e-7}})
    for (double deg = 0; deg < 85; deg += 5) {
      const double c = std::cos(deg * 3.14159265358979323846 / 180);
      const FresnelAmplitudes r = fresnel_amplitudes(c, n);
      const LdAmplitudes ref = literal_ld(c, cld(n.real(), n.imag()));
      EXPECT_LT(relative_error(r.r_s, ref.r_s), 1e-11) << n << " at " << deg << " deg";
      if (std::abs(ref.r_p) > 1e-3 * std::abs(ref.r_s)) {
        EXPECT_LT(relative_error(r.r_p, ref.r_p), 1e-11) << n << " at " << deg << " deg";
      }
    }
  const double dn = 1e-6;
  const double F0 = fresnel_unpolarized(1.0, {1.0 + dn, 0.0});
  EXPECT_NEAR(F0 / (dn * dn / 4), 1.0, 2e-6);
  EXPECT_EQ(fresnel_unpolarized(0.3, {1.0, 0.0}), 0.0);  // exactly matched: no reflection
}

}  // namespace
}  // namespace brdf::phys
