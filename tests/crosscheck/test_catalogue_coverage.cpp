// Coverage of the hand-kept lists: every model of phys::model_catalogue() must have
//   1. an independent cross-check reference (tests/crosscheck/reference_models.h): RefModel
//      built from the catalogue's defaults evaluates it, and agrees with the library there
//      (relative 1e-6 at one ordinary geometry: the reference implements this model, not a
//      neighbour; the cross-check proper holds it to 1e-9 + c_row);
//   2. a hard-case configuration: a Case of tests/crosscheck/test_crosscheck_eval.cpp naming it
//      (`spec("NAME", ...)`; every Case runs the hard rows of geometry_rows());
//   3. a `brdf eval --help` entry (run through BRDF_TOOL_PATH): its "  NAME  " line, with its
//      equation reference, and every parameter of the model named in the text.
// This file only reads those lists; it adds no reference of its own.
//
// Known gaps, listed below with the reason: a listed model must still lack what it is listed
// for (the test fails once the gap is closed, so the entry cannot outlive it); every other
// model must have all three. Today: hyde (eqs 87-88, in the catalogue since the polarimetric
// models) has neither a reference nor a Case; its unpolarized form is Priest-Germer with G_c,
// which the reference's "microfacet" composition could express once a Case is written for it.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <map>
#include <set>
#include <sstream>
#include <string>

#include <unistd.h>

#include "lut/physics/geometry.h"
#include "lut/physics/model.h"
#include "tests/crosscheck/reference_models.h"
#include "tests/tools/tool_runner.h"

namespace brdf::xcheck {
namespace {

const std::string& eval_help_text() {
  static const std::string help = [] {
    brdf::testing::Scratch s("coverage_help_" + std::to_string(::getpid()));  // per process
    const brdf::testing::ToolResult r = s.run("eval --help");
    EXPECT_EQ(r.status, 0) << r.err;
    return r.out;
  }();
  return help;
}

// Model names of the cross-check's cases: every `spec("NAME"` in test_crosscheck_eval.cpp.
const std::set<std::string>& crosscheck_case_models() {
  static const std::set<std::string> names = [] {
    std::set<std::string> out;
    std::ifstream f(std::string(BRDF_SOURCE_DIR) + "/tests/crosscheck/test_crosscheck_eval.cpp");
    EXPECT_TRUE(f.good());
    std::stringstream ss;
    ss << f.rdbuf();
    const std::string text = ss.str();
    const std::string key = "spec(\"";
    for (std::size_t at = text.find(key); at != std::string::npos; at = text.find(key, at + 1)) {
      const std::size_t b = at + key.size(), e = text.find('"', b);
      if (e != std::string::npos) out.insert(text.substr(b, e - b));
    }
    return out;
  }();
  return names;
}

// The catalogue's defaults as a reference spec and as a library spec.
RefSpec ref_spec_of(const phys::ModelInfo& info) {
  RefSpec s;
  s.model = info.name;
  for (const phys::ParamInfo& p : info.params) s.num[p.name] = p.default_value;
  for (const phys::OptionInfo& o : info.options) s.opt[o.name] = o.default_value;
  for (const phys::OptionInfo& o : info.flags) s.flag[o.name] = o.default_value == "true";
  return s;
}

phys::ModelSpec library_spec_of(const phys::ModelInfo& info) {
  phys::ModelSpec s;
  s.model = info.name;
  for (const phys::ParamInfo& p : info.params) s.params[p.name] = p.default_value;
  for (const phys::OptionInfo& o : info.options) s.options[o.name] = o.default_value;
  for (const phys::OptionInfo& o : info.flags) s.flags[o.name] = o.default_value == "true";
  return s;
}

// Models known to lack a reference (and so a Case): name -> reason.
const std::map<std::string, std::string> kKnownGaps = {
    {"hyde", "no RefModel branch and no Case in test_crosscheck_eval.cpp yet"},
};

bool known_gap(const std::string& name) { return kKnownGaps.count(name) == 1; }

class CatalogueCoverage : public ::testing::TestWithParam<std::string> {
 protected:
  const phys::ModelInfo& info() const {
    const phys::ModelEntry* e = phys::find_model(GetParam());
    EXPECT_NE(e, nullptr);
    return e->info;
  }
};

std::vector<std::string> catalogue_names() {
  std::vector<std::string> v;
  for (const phys::ModelEntry& e : phys::model_catalogue()) v.push_back(e.info.name);
  return v;
}

TEST_P(CatalogueCoverage, HasAnIndependentReferenceThatAgreesAtTheDefaults) {
  const phys::ModelInfo& mi = info();
  // 40 deg incidence, 30 deg out of plane, near the forward lobe; 10 um.
  const double ti = 40.0, ts = 35.0, ps = 150.0, wl = 10.0;
  Real ref = 0;
  try {
    const RefModel model(ref_spec_of(mi));
    ref = model.eval(wl, RefGeometry::from_degrees(ti, 0.0, ts, ps));
  } catch (const std::exception& e) {
    if (known_gap(mi.name)) {
      std::printf("[ gap ] %s: %s (%s)\n", mi.name.c_str(), kKnownGaps.at(mi.name).c_str(),
                  e.what());
      return;
    }
    FAIL() << mi.name
           << ": no independent cross-check reference (reference_models.h): " << e.what();
  }
  EXPECT_FALSE(known_gap(mi.name))
      << mi.name << " now has a reference: remove it from kKnownGaps (and write its Case)";
  const auto lib = phys::make_model(library_spec_of(mi));
  const double f = lib->eval(phys::make_scatter_geometry(phys::direction_from_deg(ti, 0.0),
                                                         phys::direction_from_deg(ts, ps)),
                             wl);
  ASSERT_GT(std::fabs(static_cast<double>(ref)), 0.0) << mi.name;
  EXPECT_NEAR(f / static_cast<double>(ref), 1.0, 1e-6)
      << mi.name << ": library " << f << ", reference " << static_cast<double>(ref);
}

TEST_P(CatalogueCoverage, HasAHardCaseConfigurationInTheCrossCheck) {
  if (known_gap(GetParam())) {
    EXPECT_EQ(crosscheck_case_models().count(GetParam()), 0u)
        << GetParam() << " now has a Case: remove it from kKnownGaps";
    return;
  }
  EXPECT_EQ(crosscheck_case_models().count(GetParam()), 1u)
      << GetParam() << ": no Case of tests/crosscheck/test_crosscheck_eval.cpp names it, so the "
      << "hard rows (normal incidence, exact specular/backscatter, 1e-7 rad from them, grazing) "
      << "never run on it";
}

TEST_P(CatalogueCoverage, HasABrdfEvalHelpEntry) {
  const phys::ModelInfo& mi = info();
  const std::string& help = eval_help_text();
  const std::size_t at = help.find("\n  " + mi.name + "  ");
  ASSERT_NE(at, std::string::npos) << mi.name << ": no entry in `brdf eval --help`";
  // The entry runs to the next model's line.
  std::size_t end = std::string::npos;
  for (const phys::ModelEntry& e : phys::model_catalogue()) {
    if (e.info.name == mi.name) continue;
    const std::size_t other = help.find("\n  " + e.info.name + "  ", at + 1);
    if (other != std::string::npos && other < end) end = other;
  }
  const std::string entry = help.substr(at, end == std::string::npos ? end : end - at);
  EXPECT_NE(entry.find(mi.equation), std::string::npos)
      << mi.name << ": its entry does not cite " << mi.equation;
  for (const phys::ParamInfo& p : mi.params)
    EXPECT_NE(entry.find(p.name), std::string::npos)
        << mi.name << ": parameter " << p.name << " is not in its --help entry";
}

INSTANTIATE_TEST_SUITE_P(Models, CatalogueCoverage, ::testing::ValuesIn(catalogue_names()),
                         [](const ::testing::TestParamInfo<std::string>& p) {
                           std::string n = p.param;
                           for (char& c : n)
                             if (c == '-') c = '_';
                           return n;
                         });

// The walk itself: the catalogue is not empty and has no duplicate names (a duplicate would
// hide a model from find_model and from this coverage).
TEST(CatalogueCoverageWalk, EveryNameOnce) {
  std::set<std::string> seen;
  for (const phys::ModelEntry& e : phys::model_catalogue())
    EXPECT_TRUE(seen.insert(e.info.name).second) << e.info.name;
  EXPECT_GE(seen.size(), 19u);
}

}  // namespace
}  // namespace brdf::xcheck
