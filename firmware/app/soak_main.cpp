// brdf-soak: the soak run of the on-board pipeline (firmware/app/soak.h).
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>

#include "firmware/app/soak.h"

namespace {

constexpr const char* kHelp =
    "usage: brdf-soak --lut S.lut [options]\n"
    "Hours of simulated flight through the whole on-board pipeline and the fake drivers at the\n"
    "fastest rate this machine allows, with every fault kind injected; checks the invariants\n"
    "after every flight line and prints one JSON report (exit 0: every invariant held).\n"
    "  --lut PATH          correction table (required)\n"
    "  --material NAME     material name or index (default 0)\n"
    "  --hours H           simulated flight time (default 2)\n"
    "  --duration-s S      the same in seconds (overrides --hours)\n"
    "  --segment-s S       simulated seconds per flight line (default 600)\n"
    "  --pixels N          spatial pixels (default 384; bands are the table's)\n"
    "  --line-rate-hz R    sensor line rate (default 100)\n"
    "  --fault-rate R      frame fault rate; the other kinds scale from it (default 0.001)\n"
    "  --seed S            first segment's seed (default 1; segment i uses S + i)\n"
    "  --threads 1|3       one-thread (default) or three-stage pipeline\n"
    "  --envi DIR          also write ENVI products to DIR (deleted after each segment)\n"
    "  --products LIST     products with --envi (default temperature,flags,glint_mask)\n"
    "  --quiet             no progress line per segment\n";

double number(const char* flag, const char* text) {
  char* end = nullptr;
  const double v = std::strtod(text, &end);
  if (end == text || *end != '\0') {
    std::fprintf(stderr, "brdf-soak: %s: '%s' is not a number\n", flag, text);
    std::exit(2);
  }
  return v;
}

}  // namespace

int main(int argc, char** argv) {
  brdf::fw::SoakConfig c;
  bool quiet = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--help" || a == "-h") {
      std::fputs(kHelp, stdout);
      return 0;
    }
    if (a == "--quiet") {
      quiet = true;
      continue;
    }
    if (i + 1 >= argc) {
      std::fprintf(stderr, "brdf-soak: %s needs a value (--help)\n", a.c_str());
      return 2;
    }
    const char* v = argv[++i];
    if (a == "--lut")
      c.lut_path = v;
    else if (a == "--material")
      c.material = v;
    else if (a == "--hours")
      c.hours = number("--hours", v);
    else if (a == "--duration-s")
      c.hours = number("--duration-s", v) / 3600.0;
    else if (a == "--segment-s")
      c.segment_s = number("--segment-s", v);
    else if (a == "--pixels")
      c.pixels = static_cast<std::uint32_t>(number("--pixels", v));
    else if (a == "--line-rate-hz")
      c.line_rate_hz = number("--line-rate-hz", v);
    else if (a == "--fault-rate")
      c.fault_rate = number("--fault-rate", v);
    else if (a == "--seed")
      c.seed = static_cast<std::uint64_t>(number("--seed", v));
    else if (a == "--threads")
      c.threaded = number("--threads", v) == 3;
    else if (a == "--envi")
      c.envi_directory = v;
    else if (a == "--products")
      c.products = v;
    else {
      std::fprintf(stderr, "brdf-soak: unknown option %s (--help)\n", a.c_str());
      return 2;
    }
  }
  if (c.pixels < 1 || c.pixels > 8192 || !(c.fault_rate >= 0 && c.fault_rate <= 0.2) ||
      !(c.hours > 0)) {
    std::fprintf(stderr, "brdf-soak: --pixels 1-8192, --fault-rate 0-0.2, --hours > 0\n");
    return 2;
  }
  bool ok = false;
  const std::string report = brdf::fw::run_soak(c, quiet ? nullptr : stderr, ok);
  std::printf("%s\n", report.c_str());
  return ok ? 0 : 1;
}
