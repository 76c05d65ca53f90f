// `brdf`: the command line of the spectral BRDF correction toolkit.
#include <algorithm>
#include <cstdio>
#include <cstring>
#include <exception>
#include <string>

#include "lut/physics/errors.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace {

void print_usage() {
  std::puts(
      "usage: brdf <subcommand> [options]      (brdf <subcommand> --help for details)\n\n"
      "Spectral BRDF correction for airborne LWIR hyperspectral sensing.\n"
      "Conventions everywhere: angles in degrees at the interfaces, wavelengths in um,\n"
      "BRDF in 1/sr, radiance in W m^-2 sr^-1 um^-1, temperature in K; phi_i = 0 and in-plane\n"
      "forward scatter (specular) at phi_s = 180 deg; index of refraction n + i kappa, kappa >= "
      "0.\n\n"
      "subcommands:");
  auto cmds = brdf::cli::registry();
  std::sort(cmds.begin(), cmds.end(), [](auto& a, auto& b) { return a.name < b.name; });
  for (const auto& c : cmds) std::printf("  %-10s %s\n", c.name.c_str(), c.summary.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    print_usage();
    return argc < 2 ? 2 : 0;
  }
  const std::string sub = argv[1];
  for (const auto& c : brdf::cli::registry()) {
    if (c.name != sub) continue;
    try {
      return c.run(argc - 1, argv + 1);
    } catch (const brdf::cli::UsageError& e) {
      std::fprintf(stderr, "brdf %s: %s\n", sub.c_str(), e.what());
      return 2;
    } catch (const brdf::phys::InputError& e) {
      std::fprintf(stderr, "brdf %s: %s\n", sub.c_str(), e.what());
      return 2;
    } catch (const std::exception& e) {
      std::fprintf(stderr, "brdf %s: error: %s\n", sub.c_str(), e.what());
      return 1;
    }
  }
  std::fprintf(stderr, "brdf: unknown subcommand '%s' (see brdf --help)\n", sub.c_str());
  return 2;
}
