// lut/site is linked by the board (like lut/format and lut/runtime): it may include only the
// C++ standard library, POSIX file I/O (the tile reader), lut/format and itself; libsodium only
// in site_signature.cpp (its own library). Reference: the source tree, through BRDF_SOURCE_DIR.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <regex>
#include <set>
#include <string>

namespace {

TEST(SiteLayering, LutSiteIncludesOnlyTheStandardLibraryPosixAndLutFormat) {
  const std::set<std::string> standard = {
      "algorithm", "array",   "cerrno",   "cmath", "cstdint", "cstring", "limits", "memory",
      "mutex",     "numbers", "optional", "set",   "string",  "utility", "vector", "span"};
  const std::set<std::string> posix = {"fcntl.h", "sys/stat.h", "unistd.h"};
  const std::regex include_re(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  const auto dir = std::filesystem::path(BRDF_SOURCE_DIR) / "lut/site";
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (name == "CMakeLists.txt") continue;
    ++files;
    std::ifstream in(entry.path());
    std::string line;
    for (int n = 1; std::getline(in, line); ++n) {
      std::smatch m;
      if (!std::regex_search(line, m, include_re)) continue;
      const std::string what = m[2], where = name + ":" + std::to_string(n);
      if (m[1] == "<")
        EXPECT_TRUE(standard.count(what) || posix.count(what) ||
                    (name == "site_signature.cpp" && what == "sodium.h"))
            << where << " includes <" << what << ">";
      else
        EXPECT_TRUE(what.rfind("lut/format/", 0) == 0 || what.rfind("lut/site/", 0) == 0)
            << where << " includes \"" << what << "\" from another layer";
    }
  }
  EXPECT_GE(files, 6);
}

}  // namespace
