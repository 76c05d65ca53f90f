#include "lut/io/atmosphere_csv.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <optional>
#include <sstream>

#include "lut/io/csv.h"
#include "lut/physics/errors.h"

namespace brdf::io {

using phys::InputError;

namespace {

constexpr double kMicroWattPerCm2ToWattPerM2 = 1e-2;  // 1e-6 W / 1e-4 m^2
constexpr double kUmPerCm = 1e4;                      // lambda_um = 1e4 / nu_cm1

struct Unit {
  const char* suffix;
  SpectralDensity density;
  double scale;  // to W m^-2 (sr^-1) per um or per cm^-1
};

const Unit kRadianceUnits[] = {
    {"W_m2_sr_um", SpectralDensity::per_um, 1.0},
    {"uW_cm2_sr_cm-1", SpectralDensity::per_cm1, kMicroWattPerCm2ToWattPerM2}};
const Unit kIrradianceUnits[] = {
    {"W_m2_um", SpectralDensity::per_um, 1.0},
    {"uW_cm2_cm-1", SpectralDensity::per_cm1, kMicroWattPerCm2ToWattPerM2}};

// Where a column of a given quantity is, with its unit.
struct ColumnSpec {
  std::size_t index = 0;
  Unit unit{};
};

template <std::size_t N>
std::optional<ColumnSpec> match_quantity(const CsvTable& t, std::size_t c, const std::string& stem,
                                         const Unit (&units)[N]) {
  const std::string& name = t.columns[c];
  const std::string prefix = stem + "_";
  if (name.rfind(prefix, 0) != 0) return std::nullopt;
  const std::string suffix = name.substr(prefix.size());
  for (const Unit& u : units)
    if (suffix == u.suffix) return ColumnSpec{c, u};
  std::string allowed;
  for (const Unit& u : units) allowed += std::string(allowed.empty() ? "" : ", ") + u.suffix;
  throw InputError(t.source + ": column '" + name + "': unknown unit suffix '" + suffix +
                   "' (allowed: " + allowed + ")");
}

void set_once(std::optional<ColumnSpec>& slot, ColumnSpec spec, const CsvTable& t) {
  if (slot)
    throw InputError(t.source + ": columns '" + t.columns[slot->index] + "' and '" +
                     t.columns[spec.index] + "' give the same quantity");
  slot = spec;
}

}  // namespace

double AtmosphereSpectrum::wavelength_um(double x_value) const {
  return axis == SpectralAxis::wavelength_um ? x_value : kUmPerCm / x_value;
}
double AtmosphereSpectrum::x_of_wavelength(double lambda_um) const {
  return axis == SpectralAxis::wavelength_um ? lambda_um : kUmPerCm / lambda_um;
}
double AtmosphereSpectrum::lambda_lo_um() const {
  return std::min(wavelength_um(x.front()), wavelength_um(x.back()));
}
double AtmosphereSpectrum::lambda_hi_um() const {
  return std::max(wavelength_um(x.front()), wavelength_um(x.back()));
}

double per_um(const SpectralColumn& column, double value, double lambda_um) {
  // per cm^-1 -> per um: |d nu / d lambda| = 1e4 / lambda_um^2 (cm^-1 per um).
  return column.density == SpectralDensity::per_um ? value
                                                   : value * (kUmPerCm / (lambda_um * lambda_um));
}

std::string atmosphere_csv_columns_help() {
  return "  wavenumber_cm-1 | wavelength_um     spectral axis, strictly increasing or decreasing\n"
         "  transmission                      ground to sensor along the view path, [0, 1]\n"
         "  path_radiance_<unit>              path radiance at the sensor, >= 0\n"
         "  downwelling_<unit>                E_down / pi at the ground (isotropic sky), >= 0\n"
         "     <unit>: W_m2_sr_um (W m^-2 sr^-1 um^-1) or uW_cm2_sr_cm-1 (uW cm^-2 sr^-1 / cm^-1)\n"
         "  solar_irradiance_<unit> (optional) direct solar irradiance at the ground, normal to\n"
         "                                    the beam; <unit>: W_m2_um or uW_cm2_cm-1\n"
         "  Between samples each column (in its own unit) is linear in the file's own axis.\n"
         "  Conversions: uW cm^-2 -> W m^-2 x 1e-2; per cm^-1 -> per um x 1e4 / lambda_um^2.\n";
}

AtmosphereSpectrum parse_atmosphere_csv(const std::string& text, const std::string& source,
                                        bool solar_only) {
  const CsvTable t = parse_csv(text, source);
  std::optional<ColumnSpec> axis_col, tau_col, path_col, down_col, sun_col;
  AtmosphereSpectrum s;
  s.source = source;
  for (std::size_t c = 0; c < t.columns.size(); ++c) {
    const std::string& name = t.columns[c];
    if (name == "wavenumber_cm-1" || name == "wavelength_um") {
      set_once(axis_col, {c, {}}, t);
      s.axis = name == "wavelength_um" ? SpectralAxis::wavelength_um : SpectralAxis::wavenumber_cm1;
    } else if (name == "transmission") {
      set_once(tau_col, {c, {}}, t);
    } else if (auto p = match_quantity(t, c, "path_radiance", kRadianceUnits)) {
      set_once(path_col, *p, t);
    } else if (auto d = match_quantity(t, c, "downwelling", kRadianceUnits)) {
      set_once(down_col, *d, t);
    } else if (auto e = match_quantity(t, c, "solar_irradiance", kIrradianceUnits)) {
      set_once(sun_col, *e, t);
    } else {
      throw InputError(source + ": unknown column '" + name +
                       "' (allowed: wavenumber_cm-1 or wavelength_um, transmission, "
                       "path_radiance_<unit>, downwelling_<unit>, solar_irradiance_<unit>)");
    }
  }
  if (!axis_col)
    throw InputError(source + ": missing spectral column (wavenumber_cm-1 or wavelength_um)");
  if (solar_only) {
    if (!sun_col)
      throw InputError(source + ": missing column 'solar_irradiance_W_m2_um' (or _uW_cm2_cm-1)");
  } else {
    if (!tau_col) throw InputError(source + ": missing column 'transmission'");
    if (!path_col)
      throw InputError(source + ": missing column 'path_radiance_W_m2_sr_um' (or _uW_cm2_sr_cm-1)");
    if (!down_col)
      throw InputError(source + ": missing column 'downwelling_W_m2_sr_um' (or _uW_cm2_sr_cm-1)");
  }
  if (t.rows.size() < 2)
    throw InputError(source + ": " + std::to_string(t.rows.size()) +
                     " spectral rows (at least 2 are needed)");

  const auto setup = [&](SpectralColumn& col, const std::optional<ColumnSpec>& spec) {
    if (!spec) return;
    col.name = t.columns[spec->index];
    col.density = spec->unit.density;
    col.unit_scale = spec->unit.scale;
    col.values.reserve(t.rows.size());
  };
  setup(s.path, path_col);
  setup(s.down, down_col);
  setup(s.sun, sun_col);
  const auto read_nonnegative = [&](SpectralColumn& col, const std::optional<ColumnSpec>& spec,
                                    std::size_t row) {
    if (!spec) return;
    const double v = t.number(row, spec->index);
    if (!(v >= 0.0) || std::isinf(v))
      throw InputError(t.where(row) + ": column '" + col.name + "' = " + message_number(v) +
                       " is negative or infinite (a radiance is finite and >= 0)");
    col.values.push_back(v * spec->unit.scale);
  };
  for (std::size_t row = 0; row < t.rows.size(); ++row) {
    const double x = t.number(row, axis_col->index);
    const std::string& axis_name = t.columns[axis_col->index];
    if (!(x > 0.0) || std::isinf(x))
      throw InputError(t.where(row) + ": column '" + axis_name + "' = " + message_number(x) +
                       " is not a positive finite value");
    if (row >= 2) {
      const double d0 = s.x[row - 1] - s.x[row - 2], d1 = x - s.x[row - 1];
      if ((d0 > 0) != (d1 > 0) || d1 == 0)
        throw InputError(t.where(row) + ": column '" + axis_name + "' = " + message_number(x) +
                         " after " + message_number(s.x[row - 1]) +
                         ": the spectral axis is not monotone");
    } else if (row == 1 && x == s.x[0]) {
      throw InputError(t.where(row) + ": column '" + axis_name + "' = " + message_number(x) +
                       " repeats the previous row: the spectral axis is not monotone");
    }
    s.x.push_back(x);
    s.line.push_back(t.line_numbers[row]);
    const double tau = tau_col ? t.number(row, tau_col->index) : 1.0;
    if (tau < 0.0)
      throw InputError(t.where(row) + ": column 'transmission' = " + message_number(tau) +
                       " is negative (a transmission is in [0, 1])");
    if (!(tau <= 1.0))
      throw InputError(t.where(row) + ": column 'transmission' = " + message_number(tau) +
                       " exceeds 1 (a transmission is in [0, 1])");
    s.tau.push_back(tau);
    read_nonnegative(s.path, path_col, row);
    read_nonnegative(s.down, down_col, row);
    read_nonnegative(s.sun, sun_col, row);
  }
  if (s.x.back() < s.x.front()) {
    // A decreasing file: the samples are kept in increasing order of the file's own axis.
    const auto flip = [](auto& v) { std::reverse(v.begin(), v.end()); };
    flip(s.x);
    flip(s.line);
    flip(s.tau);
    flip(s.path.values);
    flip(s.down.values);
    flip(s.sun.values);
  }
  return s;
}

AtmosphereSpectrum read_atmosphere_csv(const std::string& path, bool solar_only) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open atmosphere file");
  std::ostringstream text;
  text << f.rdbuf();
  return parse_atmosphere_csv(text.str(), path, solar_only);
}

std::string format_atmosphere_csv(const AtmosphereSpectrum& s, const std::string& comment) {
  std::ostringstream os;
  std::istringstream lines(comment);
  for (std::string l; std::getline(lines, l);) os << "# " << l << "\n";
  os << (s.axis == SpectralAxis::wavelength_um ? "wavelength_um" : "wavenumber_cm-1")
     << ",transmission," << s.path.name << "," << s.down.name;
  if (s.sun.present()) os << "," << s.sun.name;
  os << "\n";
  const auto unscaled = [](const SpectralColumn& c, std::size_t i) {
    return c.values[i] / c.unit_scale;
  };
  for (std::size_t i = 0; i < s.size(); ++i) {
    os << format_double(s.x[i]) << "," << format_double(s.tau[i]) << ","
       << format_double(unscaled(s.path, i)) << "," << format_double(unscaled(s.down, i));
    if (s.sun.present()) os << "," << format_double(unscaled(s.sun, i));
    os << "\n";
  }
  return os.str();
}

std::string message_number(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

}  // namespace brdf::io
