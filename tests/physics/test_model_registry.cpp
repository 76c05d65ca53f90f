// The parameter tables drive validation: exact messages for unknown names and bad ranges.
#include <gtest/gtest.h>

#include <cmath>

#include "lut/physics/errors.h"
#include "lut/physics/model.h"

namespace brdf::phys {
namespace {

std::string message_of(const ModelSpec& s) {
  try {
    (void)resolve_spec(s);
  } catch (const InputError& e) { return e.what(); }
  return "(no error)";
}

TEST(ModelRegistry, UnknownModelNamesTheKnownOnes) {
  ModelSpec s;
  s.model = "no-such-model";
  const std::string m = message_of(s);
  EXPECT_EQ(m.rfind("unknown model 'no-such-model' (known: lambertian", 0), 0u) << m;
}

TEST(ModelRegistry, UnknownParameterIsAnErrorNotIgnored) {
  ModelSpec s;
  s.model = "lambertian";
  s.params["rho_x"] = 0.3;
  EXPECT_EQ(message_of(s), "model 'lambertian': unknown parameter 'rho_x' (allowed: rho_d)");
}

TEST(ModelRegistry, OutOfRangeValueNamesRangeAndMeaning) {
  ModelSpec s;
  s.model = "lambertian";
  s.params["rho_d"] = -0.1;
  EXPECT_EQ(message_of(s),
            "model 'lambertian': parameter 'rho_d' = -0.1 is outside its range [0, 1] "
            "(diffuse reflectance (DHR), 1)");
  s.params["rho_d"] = std::nan("");
  EXPECT_EQ(message_of(s), "model 'lambertian': parameter 'rho_d' is NaN");
}

TEST(ModelRegistry, DefaultsAreFilledIn) {
  ModelSpec s;
  s.model = "lambertian";
  const ResolvedSpec r = resolve_spec(s);
  EXPECT_EQ(r.param("rho_d"), 0.5);
}

TEST(ModelRegistry, EveryModelHasDocumentedParameters) {
  for (const auto& e : model_catalogue()) {
    EXPECT_FALSE(e.info.equation.empty()) << e.info.name;
    EXPECT_FALSE(e.info.summary.empty()) << e.info.name;
    for (const auto& p : e.info.params) {
      EXPECT_FALSE(p.units.empty()) << e.info.name << "." << p.name;
      EXPECT_FALSE(p.description.empty()) << e.info.name << "." << p.name;
      EXPECT_LE(p.min_value, p.max_value) << e.info.name << "." << p.name;
      // the default must itself pass validation
      ModelSpec s;
      s.model = e.info.name;
      s.params[p.name] = p.default_value;
      EXPECT_EQ(message_of(s), "(no error)") << e.info.name << "." << p.name;
    }
  }
}

}  // namespace
}  // namespace brdf::phys
