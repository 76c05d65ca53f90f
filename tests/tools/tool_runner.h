#pragma once
// Runs the built `brdf` executable (BRDF_TOOL_PATH) in a scratch directory and captures its
// exit status, stdout and stderr, so tests exercise the command line exactly as users do.
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <sys/wait.h>

namespace brdf::testing {

struct ToolResult {
  int status = -1;
  std::string out, err;
};

class Scratch {
 public:
  explicit Scratch(const std::string& name)
      : dir_(std::filesystem::temp_directory_path() / ("brdf_tool_test_" + name)) {
    std::filesystem::remove_all(dir_);
    std::filesystem::create_directories(dir_);
  }
  ~Scratch() { std::filesystem::remove_all(dir_); }
  std::string path(const std::string& f) const { return (dir_ / f).string(); }
  std::string write(const std::string& f, const std::string& text) const {
    std::ofstream o(dir_ / f, std::ios::binary);
    o << text;
    return path(f);
  }
  std::string read(const std::string& f) const {
    std::ifstream i(dir_ / f, std::ios::binary);
    std::ostringstream s;
    s << i.rdbuf();
    return s.str();
  }
  // Runs `brdf ARGS` with the scratch directory as working directory.
  ToolResult run(const std::string& args) const {
    const std::string out = path(".stdout"), err = path(".stderr");
    const std::string cmd = "cd '" + dir_.string() + "' && '" + std::string(BRDF_TOOL_PATH) + "' " +
                            args + " > '" + out + "' 2> '" + err + "' < /dev/null";
    const int raw = std::system(cmd.c_str());
    ToolResult r;
    r.status = WIFEXITED(raw) ? WEXITSTATUS(raw) : -1;
    r.out = read(".stdout");
    r.err = read(".stderr");
    return r;
  }

 private:
  std::filesystem::path dir_;
};

}  // namespace brdf::testing
