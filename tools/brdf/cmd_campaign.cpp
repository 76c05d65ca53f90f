// `brdf campaign`: replay (and validate) the flight lines of a manifest on a Dask cluster.
//
// The campaign runner is Python (tools/python/brdf_lwir/campaign.py, on Dask): this subcommand
// runs `python3 -m brdf_lwir.campaign ARGS` with the package of this build tree on PYTHONPATH
// (<build>/tools/python, next to this executable's <build>/tools/). The interpreter is
// $BRDF_PYTHON, else /usr/bin/python3 (the one the module is built for).
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "tools/brdf/command.h"

namespace brdf::cli {
namespace {

// <build>/tools/python, from /proc/self/exe = <build>/tools/brdf.
std::string package_dir() {
  std::error_code ec;
  const std::filesystem::path exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (ec) return "";
  return (exe.parent_path() / "python").string();
}

int run_campaign(int argc, char** argv) {
  const char* env_python = std::getenv("BRDF_PYTHON");
  const std::string python = env_python && *env_python ? env_python : "/usr/bin/python3";
  const std::string dir = package_dir();
  if (dir.empty() || !std::filesystem::exists(std::filesystem::path(dir) / "brdf_lwir")) {
    std::fprintf(stderr,
                 "brdf campaign: the Python package brdf_lwir is not built next to this "
                 "executable (%s); build the brdf_python target\n",
                 dir.empty() ? "unknown location" : dir.c_str());
    return 2;
  }
  const char* old = std::getenv("PYTHONPATH");
  const std::string path = old && *old ? dir + ":" + old : dir;
  if (setenv("PYTHONPATH", path.c_str(), 1) != 0) {
    std::fprintf(stderr, "brdf campaign: cannot set PYTHONPATH: %s\n", std::strerror(errno));
    return 1;
  }
  std::vector<std::string> args = {python, "-m", "brdf_lwir.campaign"};
  for (int i = 1; i < argc; ++i) args.emplace_back(argv[i]);
  std::vector<char*> cargs;
  for (auto& a : args) cargs.push_back(a.data());
  cargs.push_back(nullptr);
  std::fflush(nullptr);
  execv(python.c_str(), cargs.data());
  std::fprintf(stderr, "brdf campaign: cannot run %s: %s\n", python.c_str(), std::strerror(errno));
  return 1;
}

const Registration reg{{"campaign",
                        "replay/validate a manifest of flight lines on a Dask cluster (Python)",
                        &run_campaign}};

}  // namespace
}  // namespace brdf::cli
