// Every stored fuzz input through its parser, in the ordinary build: the seed corpora
// (tests/fuzz/corpus/TARGET) and the minimized findings (tests/fuzz/regressions/TARGET).
// Reference: the parsers' documented contracts (each header names its error type); the feeds in
// tests/fuzz/feed_*.h are the ones the libFuzzer targets run, with their properties.
// Expected: no exception other than the parser's own error, no crash, no broken property; and
// for seed files named ok-* acceptance, for bad-* a clean refusal (other names: either).
#include <gtest/gtest.h>

#include <algorithm>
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

// Minimized findings (the directory may be empty: no finding for this parser yet).
TEST_P(FuzzInputs, Regressions) {
  for (const auto& p : files_in(kFuzzDir / "regressions" / GetParam().name))
    run_file(GetParam(), p);
}

INSTANTIATE_TEST_SUITE_P(Parsers, FuzzInputs, ::testing::ValuesIn(kTargets),
                         [](const ::testing::TestParamInfo<Target>& p) {
                           return std::string(p.param.name);
                         });

}  // namespace
