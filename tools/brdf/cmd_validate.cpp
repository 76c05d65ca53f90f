// `brdf validate`: replay with the double-precision reference chain beside the kernel.
#include <cstdio>
#include <string>

#include "host/replay.h"
#include "host/validate.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {

// Defined in cmd_replay.cpp (the options the two subcommands share).
struct ReplaySetup {
  host::ReplayInputs inputs;
  host::ReplayOptions options;
  std::string compare;
  std::string report;
};
std::set<std::string> replay_value_options();
std::set<std::string> replay_flag_options();
ReplaySetup replay_setup(const Args& args);
int compare_with_firmware(const ReplaySetup& s);
extern const char* kReplayOptionsHelp;

namespace {

const char* kHelp =
    "usage: brdf validate --cube C --lut S.lut (--nav N | --geometry G) [--scene S.toml]\n"
    "                     [--worst N] [replay options]\n"
    "\n"
    "Replays the cube (as brdf replay: same products and pictures) and, for every pixel and band,\n"
    "evaluates the double-precision reference chain (lut/bake/reference.h: the material model at\n"
    "the band centre, the HDR integral, band-integrated Planck, band brightness temperature by\n"
    "safeguarded Newton; no tables) from the same float32 radiance and direction vectors the\n"
    "kernel got. Reports per band and overall the worst and RMS temperature error (K, kernel -\n"
    "reference), the worst relative radiance error of the emission, the worst glint and\n"
    "Lambertian-difference errors, the worst pixels with their geometry, an error map PNG\n"
    "(PREFIX_error_map.png) and, with --report, a Markdown report of speed beside error.\n"
    "Samples the kernel flags (outside the baked domain, saturated, invalid, view below the\n"
    "horizon) are counted, not compared.\n"
    "rho_H of the reference: exact HDR integrals at Chebyshev nodes in theta_s over the table's\n"
    "range, interpolated (error measured against fresh integrals and reported).\n"
    "\n"
    "  --scene S.toml  the scene the table was baked from (default: the one its PROV names)\n"
    "  --worst N       worst pixels to list (10)\n"
    "\n"
    "Exit status: 0 within the table's declared budget (PROV budget_bt_K,\n"
    "budget_relative_radiance); 1 when it is exceeded, a sample is refused or spurious, or\n"
    "--compare finds a difference; 2 for bad input.\n"
    "\n";

int run_validate(int argc, char** argv) {
  auto values = replay_value_options();
  values.insert({"scene", "worst"});
  Args args(argc, argv, values, replay_flag_options());
  if (args.help()) {
    std::fputs(kHelp, stdout);
    std::fputs(kReplayOptionsHelp, stdout);
    return 0;
  }
  ReplaySetup s = replay_setup(args);
  host::ValidationOptions v;
  v.scene = args.get("scene").value_or("");
  const long worst = args.integer("worst", 10);
  if (worst < 0) throw UsageError("--worst must not be negative");
  v.worst_pixels = static_cast<std::size_t>(worst);
  host::ReplayStats st;
  const host::ValidationResult r = host::validate(s.inputs, s.options, v, &st);
  std::fputs(host::format_replay_summary(st).c_str(), stdout);
  std::fputs(host::format_validation_summary(r).c_str(), stdout);
  if (!s.report.empty()) {
    host::write_report(s.report, "Validation of " + s.inputs.cube, s.inputs, st, &r);
    std::printf("report: %s\n", s.report.c_str());
  }
  const int cmp = compare_with_firmware(s);
  return r.passed && cmp == 0 ? 0 : 1;
}

const Registration reg{
    {"validate", "replay with the double-precision reference beside the kernel", &run_validate}};

}  // namespace
}  // namespace brdf::cli
