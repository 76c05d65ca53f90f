// Layering (STYLE item 14, DESIGN section 9): lut/format and lut/runtime are linked by the
// firmware, so they may include only the C++ standard library and each other (format may not
// include runtime). Reference: the source tree itself, read through BRDF_SOURCE_DIR.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <string>

namespace {

const std::set<std::string> kStandardHeaders = {
    "algorithm", "array",      "atomic",   "bit",       "cassert", "cerrno",      "cmath",
    "concepts",  "cstddef",    "cstdint",  "cstdio",    "cstdlib", "cstring",     "exception",
    "fstream",   "functional", "iterator", "limits",    "memory",  "numeric",     "optional",
    "set",       "span",       "sstream",  "stdexcept", "string",  "string_view", "type_traits",
    "utility",   "vector",     "map",      "mutex",     "chrono",  "ios",         "ostream"};

// `extra_system` maps a file name to the non-standard <headers> that file alone may include.
void check_folder(const std::string& folder, const std::set<std::string>& allowed_prefixes,
                  const std::map<std::string, std::set<std::string>>& extra_system = {}) {
  const std::filesystem::path dir = std::filesystem::path(BRDF_SOURCE_DIR) / folder;
  ASSERT_TRUE(std::filesystem::is_directory(dir)) << dir;
  const std::regex include_re(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  int files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    ++files;
    std::ifstream in(entry.path());
    std::string line;
    int n = 0;
    while (std::getline(in, line)) {
      ++n;
      std::smatch m;
      if (!std::regex_search(line, m, include_re)) continue;
      const std::string what = m[2];
      const std::string where = entry.path().filename().string() + ":" + std::to_string(n);
      const auto extra = extra_system.find(entry.path().filename().string());
      if (m[1] == "<") {
        EXPECT_TRUE(kStandardHeaders.count(what) ||
                    (extra != extra_system.end() && extra->second.count(what)))
            << where << " includes <" << what << ">, not a standard header";
      } else {
        bool ok = false;
        for (const auto& p : allowed_prefixes) ok = ok || what.rfind(p, 0) == 0;
        EXPECT_TRUE(ok) << where << " includes \"" << what << "\" from another layer";
      }
    }
  }
  EXPECT_GT(files, 0);
}

// signature.cpp is its own library (brdf_signature, lut/format/CMakeLists.txt) that links
// libsodium and reads key files through POSIX; its header, and everything brdf_format is built
// from, stay standard-only.
TEST(Layering, FormatIncludesOnlyTheStandardLibrary) {
  check_folder("lut/format", {"lut/format/"},
               {{"signature.cpp", {"sodium.h", "fcntl.h", "sys/stat.h", "unistd.h"}}});
}

// The x86-64-v3 and -v4 kernel paths alone may include the compiler's intrinsics header (part
// of the toolchain, not a library).
TEST(Layering, RuntimeIncludesOnlyFormatAndTheStandardLibrary) {
  check_folder("lut/runtime", {"lut/format/", "lut/runtime/"},
               {{"kernel_x86_v3.cpp", {"immintrin.h"}}, {"kernel_x86_v4.cpp", {"immintrin.h"}}});
}

}  // namespace
