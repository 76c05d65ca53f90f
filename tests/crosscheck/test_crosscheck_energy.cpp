// The MBK family's coherent part and energy K (docs/physics.md) against the independent
// long-double reference (tests/crosscheck/reference_models.cpp: its own series, Q, Fresnel and
// a fixed graded polar rule over the direction-cosine disc, sharing no code with lut/physics).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <map>
#include <string>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "tests/crosscheck/reference_models.h"

namespace brdf::xcheck {
namespace {

struct Case {
  const char* model;
  double sigma_s_um, lc_um, n, kappa, wavelength_um;
};

phys::ModelSpec library_spec(const Case& c, const char* renormalize) {
  phys::ModelSpec s;
  s.model = c.model;
  s.params = {{"sigma_s_um", c.sigma_s_um}, {"lc_um", c.lc_um}, {"n", c.n}, {"kappa", c.kappa}};
  s.options = {{"renormalize", renormalize}};
  return s;
}

RefModel reference(const Case& c) {
  RefSpec s;
  s.model = c.model;
  s.num = {{"sigma_s_um", c.sigma_s_um}, {"lc_um", c.lc_um}, {"n", c.n}, {"kappa", c.kappa}};
  s.opt = {{"renormalize", "energy"}};
  return RefModel(s);
}

TEST(CrossCheckMbkEnergy, LibraryKAndCoherentPartMatchTheReference) {
  // The library's K (its interpolated table) = eval(energy) / eval(none) at a geometry near
  // specular; required within 2e-6 absolute (K is of order 1: the table's accuracy; its
  // direct K agrees with the reference to 1e-10, e.g. 0.156169172517 for mbk-polished at 80
  // deg). The coherent share exp(-g_s) F to 1e-13.
  struct Angles {
    Case c;
    std::vector<double> theta_deg;
  };
  const Angles cases[] = {{{"mbk", 1.0, 20.0, 5.0, 30.0, 10.0}, {0.0, 80.0}},
                          {{"mbk", 0.3, 2.0, 1.5, 0.0, 8.0}, {50.0}},
                          {{"mbk-polished", 0.05, 10.0, 4.0, 10.0, 10.0}, {80.0}},
                          {{"mbk-rough", 25.0, 250.0, 4.0, 10.0, 10.0}, {50.0}}};
  for (const Angles& a : cases) {
    const Case& c = a.c;
    const auto energy = phys::make_model(library_spec(c, "energy"));
    const auto none = phys::make_model(library_spec(c, "none"));
    const RefModel ref = reference(c);
    for (double ti : a.theta_deg) {
      const phys::ScatterGeometry g = phys::scatter_geometry_deg(ti, 0.0, ti + 1.0, 179.0);
      const double K_lib = energy->eval(g, c.wavelength_um) / none->eval(g, c.wavelength_um);
      const Real K_ref = ref.energy_K(c.wavelength_um, ti * phys::kDegToRad);
      EXPECT_NEAR(K_lib, static_cast<double>(K_ref), 2e-6)
          << c.model << " sigma_s " << c.sigma_s_um << " theta_i " << ti;
      const double coh = energy->coherent_reflectance(ti * phys::kDegToRad, c.wavelength_um);
      EXPECT_NEAR(
          coh, static_cast<double>(ref.coherent_reflectance(c.wavelength_um, ti * phys::kDegToRad)),
          1e-13)
          << c.model << " " << ti;
    }
  }
}

}  // namespace
}  // namespace brdf::xcheck
