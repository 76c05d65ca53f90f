#pragma once
// Measured BRDF samples: the CSV format `brdf fit` reads and `brdf synth` writes.
//
//   # comments start with '#'
//   wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg,brdf_per_sr[,sigma_per_sr]
//
// Conventions (the project's): angles in degrees, theta from the macro-surface normal,
// phi_i = 0 and in-plane forward scatter (specular) at phi_s = 180 deg, backscatter at
// phi_s = 0; wavelengths in um; BRDF and its 1-sigma uncertainty in 1/sr. Column order is free;
// extra columns are ignored.
//
// A row is bad when a field is not a number, NaN or infinite, the wavelength is not positive,
// theta_i or theta_s is negative or >= 90 deg, the BRDF is negative, or sigma is not positive.
// Bad rows are collected with their line numbers (never silently dropped); the caller decides
// (brdf fit refuses to run unless --drop-bad).
#include <cstdint>
#include <iosfwd>
#include <limits>
#include <string>
#include <vector>

namespace brdf::fit {

struct Measurement {
  double wavelength_um = 0;
  double theta_i_deg = 0, phi_i_deg = 0, theta_s_deg = 0, phi_s_deg = 0;
  double brdf_per_sr = 0;
  double sigma_per_sr = std::numeric_limits<double>::quiet_NaN();  // NaN: not given
  int line = 0;                                                    // source line (0: generated)
};

struct BadRow {
  int line = 0;
  std::string reason;  // "field 'theta_s_deg' = 95 is >= 90 deg"
};

struct MeasurementSet {
  std::string source;
  std::vector<Measurement> rows;  // good rows, in file order
  std::vector<BadRow> bad;
  bool has_sigma = false;  // the sigma_per_sr column exists (every good row has one)
};

// Reads the CSV ("-" = stdin). Structural problems (unreadable file, missing column, field
// count) throw InputError; row problems go to `bad`.
MeasurementSet read_measurements_csv(const std::string& path);
MeasurementSet parse_measurements_csv(const std::string& text, const std::string& source);

// "FILE:12: field 'brdf_per_sr' = -0.2 is negative" lines, at most `max_listed`, then
// "... and N more".
std::string describe_bad_rows(const MeasurementSet& set, size_t max_listed = 20);

// Writes the CSV with 17 significant digits (and sigma_per_sr when with_sigma). `comment`
// lines are written first, each prefixed with "# ".
void write_measurements_csv(std::ostream& out, const std::vector<Measurement>& rows,
                            bool with_sigma, const std::vector<std::string>& comment = {});

// Distinct wavelengths of a sample set, ascending.
std::vector<double> distinct_wavelengths(const std::vector<Measurement>& rows);

// In-plane signed scattering angle (deg): +theta_s on the forward side (phi_s - phi_i = 180),
// -theta_s on the backscatter side; nullopt-like NaN when the row is out of the plane of
// incidence by more than `tolerance_deg` in azimuth (theta_s = 0 counts as in-plane).
double signed_in_plane_theta_s_deg(const Measurement& m, double tolerance_deg = 0.01);

// Angle (deg) between the row's scattered direction and the mirror image of its incident
// direction (0 at exact specular), from unit vectors (atan2 of the cross and dot products:
// accurate at 0).
double angle_from_specular_deg(const Measurement& m);

// Decision 5 (the MBK family's coherent part): a measured scan holds the specular delta
// exp(-g_s) F convolved with the instrument's aperture, which no BRDF value models (eval() is
// the incoherent part). Rows whose angle from specular is <= cone_deg are removed; the count
// removed is returned in *excluded. cone_deg <= 0 keeps every row. The CSV and MERL data carry
// no aperture, so there is no default cone.
std::vector<Measurement> exclude_specular_cone(const std::vector<Measurement>& rows,
                                               double cone_deg, std::size_t* excluded);

}  // namespace brdf::fit
