// Every stored fuzz input through its parser, in the ordinary build: the seed corpora
// (tests/fuzz/corpus/TARGET) and the minimized findings (tests/fuzz/regressions/TARGET).
// Reference: the parsers' documented contracts (each header names its error type); the feeds in
// tests/fuzz/feed_*.h are the ones the libFuzzer targets run, with their properties.
// Expected: no exception other than the parser's own error, no crash, no broken property; and
// for seed files named ok-* acceptance, for bad-* a clean refusal (other names: either).
// Tests: one per target for its seed corpus (at least 3 files each), one per stored finding.
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "tests/fuzz/feed_atmosphere_csv.h"
#include "tests/fuzz/feed_bake_scene.h"
#include "tests/fuzz/feed_csv.h"
#include "tests/fuzz/feed_envi_cube.h"
#include "tests/fuzz/feed_envi_header.h"
#include "tests/fuzz/feed_fit_spec.h"
#include "tests/fuzz/feed_line_nav.h"
#include "tests/fuzz/feed_lut_file.h"
#include "tests/fuzz/feed_measurements_csv.h"
#include "tests/fuzz/feed_merl.h"
#include "tests/fuzz/feed_model_toml.h"
#include "tests/fuzz/feed_nav_record.h"
#include "tests/fuzz/feed_nk_yaml.h"
#include "tests/fuzz/feed_scene_toml.h"
#include "tests/fuzz/feed_sensor_config.h"

namespace {

namespace fs = std::filesystem;
using brdf::fuzz::Bytes;
using brdf::fuzz::Outcome;

struct Target {
  const char* name;
  Outcome (*feed)(Bytes);
};

const Target kTargets[] = {
    {"model_toml", brdf::fuzz::feed_model_toml},
    {"scene_toml", brdf::fuzz::feed_scene_toml},
    {"bake_scene", brdf::fuzz::feed_bake_scene},
    {"csv", brdf::fuzz::feed_csv},
    {"measurements_csv", brdf::fuzz::feed_measurements_csv},
    {"merl", brdf::fuzz::feed_merl},
    {"envi_header", brdf::fuzz::feed_envi_header},
    {"envi_cube", brdf::fuzz::feed_envi_cube},
    {"nav_record", brdf::fuzz::feed_nav_record},
    {"line_nav", brdf::fuzz::feed_line_nav},
    {"sensor_config", brdf::fuzz::feed_sensor_config},
    {"lut_file", brdf::fuzz::feed_lut_file},
    {"nk_yaml", brdf::fuzz::feed_nk_yaml},
    {"fit_spec", brdf::fuzz::feed_fit_spec},
    {"atmosphere_csv", brdf::fuzz::feed_atmosphere_csv},
};

std::vector<fs::path> files_in(const fs::path& dir) {
  std::vector<fs::path> out;
  if (!fs::is_directory(dir)) return out;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.is_regular_file()) out.push_back(e.path());
  std::sort(out.begin(), out.end());
  return out;
}

std::vector<std::uint8_t> read_bytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  return std::vector<std::uint8_t>(std::istreambuf_iterator<char>(f),
                                   std::istreambuf_iterator<char>());
}

void run_file(const Target& t, const fs::path& p) {
  SCOPED_TRACE(p.string());
  const std::vector<std::uint8_t> bytes = read_bytes(p);
  Outcome o = Outcome::kRejected;
  EXPECT_NO_THROW(o = t.feed(Bytes(bytes.data(), bytes.size())));
  const std::string name = p.filename().string();
  if (name.rfind("ok-", 0) == 0) {
    EXPECT_EQ(o, Outcome::kAccepted) << "a valid seed is refused";
  } else if (name.rfind("bad-", 0) == 0) {
    EXPECT_EQ(o, Outcome::kRejected) << "an invalid seed is accepted";
  }
}

const fs::path kFuzzDir = fs::path(BRDF_SOURCE_DIR) / "tests" / "fuzz";

class FuzzInputs : public ::testing::TestWithParam<Target> {};

// The seed corpus: a handful of valid and edge-case inputs per target.
TEST_P(FuzzInputs, SeedCorpus) {
  const auto files = files_in(kFuzzDir / "corpus" / GetParam().name);
  EXPECT_GE(files.size(), 3u) << "every target has a seed corpus";
  for (const auto& p : files) run_file(GetParam(), p);
}

INSTANTIATE_TEST_SUITE_P(Parsers, FuzzInputs, ::testing::ValuesIn(kTargets),
                         [](const ::testing::TestParamInfo<Target>& p) {
                           return std::string(p.param.name);
                         });

// Minimized findings: one test per stored finding (tests/fuzz/regressions/TARGET/FILE), so the
// count of these tests is the count of real findings; a target without any has none (no
// empty test that passes for it).
struct Finding {
  const Target* target;
  fs::path path;
};

const Target* target_named(const std::string& name) {
  for (const Target& t : kTargets)
    if (name == t.name) return &t;
  return nullptr;
}

// Every file under regressions/, whatever its folder: a folder that names no target is kept
// (with a null target) so that the test for it fails instead of the file being ignored.
std::vector<Finding> stored_findings() {
  std::vector<Finding> out;
  const fs::path root = kFuzzDir / "regressions";
  if (!fs::is_directory(root)) return out;
  std::vector<fs::path> dirs;
  for (const auto& e : fs::directory_iterator(root))
    if (e.is_directory()) dirs.push_back(e.path());
  std::sort(dirs.begin(), dirs.end());
  for (const fs::path& d : dirs)
    for (const fs::path& p : files_in(d)) out.push_back({target_named(d.filename().string()), p});
  return out;
}

std::string test_name_of(const Finding& f) {
  std::string n = f.path.parent_path().filename().string() + "_" + f.path.filename().string();
  for (char& c : n)
    if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
  return n;
}

// gtest prints the parameter beside the test's name (--gtest_list_tests): TARGET/FILE.
void PrintTo(const Finding& f, std::ostream* os) {
  *os << (f.path.parent_path().filename() / f.path.filename()).string();
}

class FuzzFinding : public ::testing::TestWithParam<Finding> {};

TEST_P(FuzzFinding, StaysFixed) {
  const Finding& f = GetParam();
  ASSERT_NE(f.target, nullptr) << f.path << ": its folder names no fuzz target";
  run_file(*f.target, f.path);
}

INSTANTIATE_TEST_SUITE_P(Regressions, FuzzFinding, ::testing::ValuesIn(stored_findings()),
                         [](const ::testing::TestParamInfo<Finding>& p) {
                           return test_name_of(p.param);
                         });
GTEST_ALLOW_UNINSTANTIATED_PARAMETERIZED_TEST(FuzzFinding);

}  // namespace
