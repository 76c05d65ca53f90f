#pragma once
// Spectral atmosphere files (docs/atmosphere.md): a CSV of the atmosphere at full spectral
// resolution along one ground-to-sensor path.
//
//   wavenumber_cm-1,transmission,path_radiance_uW_cm2_sr_cm-1,downwelling_uW_cm2_sr_cm-1
//   800.0,0.91,68.2,75.0
//   ...
//
// Columns (header row; '#' comment lines and blank lines ignored):
//   * the spectral axis, one of `wavenumber_cm-1` or `wavelength_um`, strictly increasing or
//     strictly decreasing (the order of the rows is the file's choice);
//   * `transmission`, ground to sensor along the view path, in [0, 1];
//   * `path_radiance_<unit>` and `downwelling_<unit>` (downwelling = E_down / pi, the radiance
//     of an isotropic sky with the ground's downwelling irradiance), unit `W_m2_sr_um`
//     (W m^-2 sr^-1 um^-1) or `uW_cm2_sr_cm-1` (uW cm^-2 sr^-1 (cm^-1)^-1), >= 0;
//   * optionally `solar_irradiance_<unit>`, the direct solar irradiance at the ground on a plane
//     normal to the beam, unit `W_m2_um` or `uW_cm2_cm-1`, >= 0.
// Every other column is an error.
//
// Interpolation (DECISION): between two samples each column's value, in the file's own unit,
// is linear in the file's own spectral axis. That defines the spectra everywhere inside the
// file's range, and the band integrals of atmosphere_bands.h are integrals of these
// piecewise-linear functions. Units are converted exactly, point by point:
//   uW cm^-2 -> W m^-2: x 1e-2;  per cm^-1 -> per um: x 1e4 / lambda_um^2 (= nu^2 / 1e4).
#include <cstddef>
#include <string>
#include <vector>

namespace brdf::io {

enum class SpectralAxis { wavenumber_cm1, wavelength_um };

// What one column's values are a density per: per um of wavelength, or per cm^-1 of wavenumber.
enum class SpectralDensity { per_um, per_cm1 };

// One quantity of the file, after the exact unit scale (uW/cm2 -> W/m2) but before the density
// conversion (which depends on the wavelength): values in W m^-2 [sr^-1] per um or per cm^-1.
struct SpectralColumn {
  std::string name;  // the header name, e.g. "path_radiance_uW_cm2_sr_cm-1"
  SpectralDensity density = SpectralDensity::per_um;
  double unit_scale = 1.0;     // the file's unit -> W m^-2: 1 or 1e-2 (uW cm^-2)
  std::vector<double> values;  // one per sample, in sample order (increasing x)
  bool present() const { return !values.empty(); }
};

// A file's spectra, samples sorted by increasing x (the file's own axis).
struct AtmosphereSpectrum {
  std::string source;
  SpectralAxis axis = SpectralAxis::wavelength_um;
  std::vector<double> x;      // wavenumber (cm^-1) or wavelength (um), strictly increasing
  std::vector<int> line;      // source line of each sample
  std::vector<double> tau;    // transmission, dimensionless
  SpectralColumn path, down;  // radiances
  SpectralColumn sun;         // irradiance; empty when the file has no solar_irradiance

  std::size_t size() const { return x.size(); }
  // Wavelength (um) of sample coordinate x.
  double wavelength_um(double x_value) const;
  // The file's coordinate of a wavelength.
  double x_of_wavelength(double wavelength_um) const;
  // The range the file covers, in um (lo < hi).
  double lambda_lo_um() const;
  double lambda_hi_um() const;
};

// The per-um value of a column at wavelength lambda_um (lambda_um = wavelength_um(x)), given the
// linearly interpolated value v in the column's own unit: exact conversion per cm^-1 -> per um.
double per_um(const SpectralColumn& column, double value, double lambda_um);

// Reads and validates a file. Throws phys::InputError with one line naming the file, the row
// (line) and the column: an unknown column or unit suffix, a missing column, a non-numeric
// field, a non-monotone or non-positive spectral axis, a transmission outside [0, 1], a
// negative radiance or irradiance, fewer than two rows.
// `solar_only`: a sun file of [[atmosphere.sun]]: the spectral column and solar_irradiance are
// required, the others optional (and unused).
AtmosphereSpectrum read_atmosphere_csv(const std::string& path, bool solar_only = false);
AtmosphereSpectrum parse_atmosphere_csv(const std::string& text, const std::string& source,
                                        bool solar_only = false);

// Writes a spectrum in the documented layout (17 significant digits, the file's own axis and
// units): what `brdf atmosphere import` produces. Column names as given in the spectrum.
std::string format_atmosphere_csv(const AtmosphereSpectrum& s, const std::string& comment);

// The documented column names and units (for --help and error messages).
std::string atmosphere_csv_columns_help();

// A value as the atmosphere readers' messages print it (10 significant digits).
std::string message_number(double v);

}  // namespace brdf::io
