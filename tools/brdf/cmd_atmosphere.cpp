// `brdf atmosphere import`: radiative-transfer outputs -> the documented atmosphere CSV
// (lut/io/atmosphere_import.h, docs/atmosphere.md).
#include <cstdio>
#include <fstream>
#include <string>

#include "lut/io/atmosphere_csv.h"
#include "lut/io/atmosphere_import.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {
namespace {

const char* kHelpHead =
    "usage: brdf atmosphere import --out ATM.csv\n"
    "         (--tape7 VIEW.tp7 --sky-tape7 SKY.tp7 [--sun-tape7 SUN.tp7]\n"
    "          | --uvspec-hot H.out --uvspec-cold C.out --hot-K T --cold-K T\n"
    "            --uvspec-ground G.out [--uvspec-sun S.out --sza-deg Z] --uvspec-unit U)\n"
    "\n"
    "Converts radiative-transfer output into the spectral atmosphere CSV that a scene names\n"
    "with [atmosphere] file = \"ATM.csv\" (docs/atmosphere.md). The tool's own spectral grid\n"
    "is kept (no resampling); the CSV's spectra are piecewise linear between its samples.\n"
    "\n"
    "MODTRAN tape7 (text, one line of sight; wavenumber, W cm^-2 sr^-1 / cm^-1):\n"
    "  --tape7 VIEW      radiance mode (IEMSCT 1 or 2) along the view path, ground to sensor.\n"
    "                    Used: FREQ -> wavenumber_cm-1, TOT_TRANS -> transmission,\n"
    "                    PTH_THRML + SOL_SCAT -> path_radiance (the other columns are not used).\n"
    "  --sky-tape7 SKY   the downwelling: a second radiance-mode run from the ground looking up;\n"
    "                    its PTH_THRML + SOL_SCAT is taken as the isotropic sky radiance\n"
    "                    E_down / pi (run it at the diffusivity zenith 53 deg unless the sky is\n"
    "                    isotropic). The view run has no downwelling; the .flx file is not read.\n"
    "  --sun-tape7 SUN   optional: transmitted-solar mode (IEMSCT 3) with the observer at the\n"
    "                    ground; SOL TR -> solar_irradiance (normal to the beam). Without it the\n"
    "                    scene's blackbody sun is used (docs/atmosphere.md).\n"
    "  Output in uW cm^-2 sr^-1 / cm^-1 (x 1e6); all runs on one FREQ grid.\n"
    "\n"
    "libRadtran uvspec, every run with   output_user lambda edir edn uu   (one umu, one phi;\n"
    "lambda in nm), all on one wavelength grid:\n"
    "  --uvspec-hot H, --uvspec-cold C   source thermal, zout at the sensor, umu/phi along the\n"
    "                    view path, albedo 0 (a black surface) at sur_temperature --hot-K and\n"
    "                    --cold-K: uu = tau L_B(T_s) + L_path gives tau = (uu_H - uu_C) /\n"
    "                    (L_B(T_hot) - L_B(T_cold)) and L_path = uu_C - tau L_B(T_cold)\n"
    "  --uvspec-ground G source thermal, zout sur: downwelling = edn / pi\n"
    "  --uvspec-sun S    optional, source solar, zout sur: solar_irradiance = edir / cos(sza),\n"
    "                    --sza-deg the run's solar zenith\n"
    "  --uvspec-unit U   the runs' unit: W_m2_nm or mW_m2_nm (per nm; radiances per sr too)\n"
    "  Output in wavelength_um and W m^-2 sr^-1 um^-1 (per nm -> per um x 1e3).\n"
    "\n"
    "Bad input: one line naming file, row and column, exit status 2.\n"
    "\n"
    "The CSV's columns:\n";

int run_atmosphere(int argc, char** argv) {
  Args args(argc, argv,
            {"out", "tape7", "sky-tape7", "sun-tape7", "uvspec-hot", "uvspec-cold", "hot-K",
             "cold-K", "uvspec-ground", "uvspec-sun", "sza-deg", "uvspec-unit"},
            {});
  if (args.help()) {
    std::fputs(kHelpHead, stdout);
    std::fputs(io::atmosphere_csv_columns_help().c_str(), stdout);
    return 0;
  }
  if (args.positional().size() != 1 || args.positional()[0] != "import")
    throw UsageError("expected `brdf atmosphere import ...` (see --help)");
  const std::string out = args.require("out");
  const bool tape7 = args.has("tape7"), uvspec = args.has("uvspec-hot");
  if (tape7 == uvspec) throw UsageError("give either --tape7 ... or --uvspec-hot ... (see --help)");
  io::AtmosphereSpectrum s;
  std::string comment;
  if (tape7) {
    const std::string view = args.require("tape7"), sky = args.require("sky-tape7");
    const auto sun = args.get("sun-tape7");
    s = io::import_tape7(io::read_text_file(view), view, io::read_text_file(sky), sky,
                         sun ? io::read_text_file(*sun) : "", sun.value_or(""));
    comment = "imported by brdf atmosphere import from MODTRAN tape7: view " + view + ", sky " +
              sky + (sun ? ", sun " + *sun : "");
  } else {
    io::UvspecRuns u;
    u.hot_source = args.require("uvspec-hot");
    u.cold_source = args.require("uvspec-cold");
    u.ground_source = args.require("uvspec-ground");
    u.hot_text = io::read_text_file(u.hot_source);
    u.cold_text = io::read_text_file(u.cold_source);
    u.ground_text = io::read_text_file(u.ground_source);
    if (!args.has("hot-K") || !args.has("cold-K"))
      throw UsageError("--hot-K and --cold-K (the black surface's temperatures) are required");
    u.hot_K = args.number("hot-K", 0);
    u.cold_K = args.number("cold-K", 0);
    u.unit = args.require("uvspec-unit");
    if (auto sun = args.get("uvspec-sun")) {
      if (!args.has("sza-deg")) throw UsageError("--uvspec-sun needs --sza-deg");
      u.sun_source = *sun;
      u.sun_text = io::read_text_file(*sun);
      u.sza_deg = args.number("sza-deg", 0);
    }
    s = io::import_uvspec(u);
    comment =
        "imported by brdf atmosphere import from libRadtran uvspec (output_user lambda edir "
        "edn uu): hot " +
        u.hot_source + ", cold " + u.cold_source + ", ground " + u.ground_source +
        (u.sun_source.empty() ? "" : ", sun " + u.sun_source);
  }
  std::ofstream f(out, std::ios::binary);
  if (!f) throw UsageError("cannot write " + out);
  f << io::format_atmosphere_csv(s, comment);
  std::printf("wrote %s: %zu spectral samples, %.6g-%.6g um%s\n", out.c_str(), s.size(),
              s.lambda_lo_um(), s.lambda_hi_um(), s.sun.present() ? ", with solar_irradiance" : "");
  return 0;
}

const Registration reg{{"atmosphere",
                        "import MODTRAN / libRadtran output as a spectral atmosphere CSV",
                        &run_atmosphere}};

}  // namespace
}  // namespace brdf::cli
