#pragma once
// `brdf atmosphere import`: radiative-transfer outputs -> the documented atmosphere CSV
// (atmosphere_csv.h; docs/atmosphere.md has the recipes). Nothing is resampled: the CSV keeps
// the tool's own spectral grid, so its piecewise-linear spectra are the tool's samples.
//
// MODTRAN tape7 (text, radiance mode IEMSCT = 1 or 2, one line of sight):
//   the column header row `FREQ TOT_TRANS PTH_THRML THRML_SCT SURF_EMIS SOL_SCAT SING_SCAT
//   GRND_RFLT DRCT_RFLT TOTAL_RAD REF_SOL SOL@OBS DEPTH DIR_EM TOA_SUN BBODY_T[K]` (the rows
//   before it, the tape5 echo, are skipped), data rows until `-9999.` or the end. FREQ in cm^-1,
//   radiances in W cm^-2 sr^-1 / cm^-1. Used: FREQ -> wavenumber_cm-1, TOT_TRANS ->
//   transmission, PTH_THRML + SOL_SCAT -> path_radiance (PTH_THRML already holds THRML_SCT,
//   SOL_SCAT holds SING_SCAT). The view run does not give the downwelling: it comes from a
//   second radiance-mode run from the ground looking up (the sky), whose PTH_THRML + SOL_SCAT is
//   taken as the isotropic sky radiance E_down / pi (exact for an isotropic sky; run it at the
//   diffusivity zenith 53 deg, sec = 1.66, otherwise). The flux file (.flx) is not read.
//   Optionally the solar irradiance from a third run in transmitted-solar mode (IEMSCT = 3,
//   header `FREQ TRANS SOL TR SOLAR`, observer at the ground): SOL TR (W cm^-2 / cm^-1, normal
//   to the beam). All runs on the same FREQ grid.
//
// libRadtran uvspec, with the column list (DECISION)  `output_user lambda edir edn uu`
// (one umu, one phi; lambda in nm; irradiances per nm, radiances per nm per sr, in the unit the
// user states: W_m2_nm or mW_m2_nm):
//   hot, cold: `source thermal`, `zout` at the sensor, umu/phi along the view path, a black
//     surface (`albedo 0`) at `sur_temperature` T_hot and T_cold. uu = tau L_B(T_s) + L_path,
//     so tau = (uu_hot - uu_cold) / (L_B(T_hot) - L_B(T_cold)), L_path = uu_cold -
//     tau L_B(T_cold) (Planck at each lambda).
//   ground: `source thermal`, `zout sur`: downwelling = edn / pi.
//   sun (optional): `source solar`, `zout sur`: solar_irradiance = edir / cos(sza) (edir is on a
//     horizontal plane; the CSV wants the irradiance normal to the beam).
//   All files on the same lambda grid.
#include <optional>
#include <string>

#include "lut/io/atmosphere_csv.h"

namespace brdf::io {

// MODTRAN. Texts and their names (for messages). sun_text may be empty (no solar column).
AtmosphereSpectrum import_tape7(const std::string& view_text, const std::string& view_source,
                                const std::string& sky_text, const std::string& sky_source,
                                const std::string& sun_text = "",
                                const std::string& sun_source = "");

struct UvspecRuns {
  std::string hot_text, hot_source, cold_text, cold_source, ground_text, ground_source;
  std::string sun_text, sun_source;  // optional
  double hot_K = 0, cold_K = 0;      // the black surface's temperatures of the hot/cold runs
  double sza_deg = 0;                // solar zenith of the sun run
  std::string unit;                  // "W_m2_nm" or "mW_m2_nm"
};
AtmosphereSpectrum import_uvspec(const UvspecRuns& runs);

std::string read_text_file(const std::string& path);

}  // namespace brdf::io
