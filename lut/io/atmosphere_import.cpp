#include "lut/io/atmosphere_import.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <vector>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/radiometry.h"

namespace brdf::io {

using phys::InputError;

namespace {

// W cm^-2 -> uW cm^-2 (the CSV's per-cm^-1 unit).
constexpr double kWattToMicroWatt = 1e6;
// uW cm^-2 -> W m^-2 (what SpectralColumn values hold).
constexpr double kMicroWattPerCm2ToWattPerM2 = 1e-2;

std::vector<std::string> split_ws(const std::string& line) {
  std::istringstream in(line);
  std::vector<std::string> out;
  for (std::string t; in >> t;) out.push_back(t);
  return out;
}

bool parse_double(const std::string& t, double* v) {
  const char* b = t.c_str();
  char* e = nullptr;
  *v = std::strtod(b, &e);
  return e != b && *e == '\0' && std::isfinite(*v);
}

// A whitespace table: named columns, numeric rows with their line numbers.
struct Table {
  std::string source;
  std::vector<std::string> columns;
  std::vector<std::vector<double>> rows;
  std::vector<int> lines;
  std::size_t col(const std::string& name) const {
    for (std::size_t c = 0; c < columns.size(); ++c)
      if (columns[c] == name) return c;
    throw InputError(source + ": no column '" + name + "' in the header row");
  }
};

// Reads numeric rows after the header at line `header_line` until "-9999" or the end.
void read_rows(const std::vector<std::string>& lines, std::size_t first, Table* t) {
  for (std::size_t i = first; i < lines.size(); ++i) {
    const auto tok = split_ws(lines[i]);
    if (tok.empty()) continue;
    if (tok[0].rfind("-9999", 0) == 0) break;
    const int lineno = static_cast<int>(i) + 1;
    if (tok.size() != t->columns.size())
      throw InputError(t->source + ":" + std::to_string(lineno) + ": " +
                       std::to_string(tok.size()) + " fields, the header has " +
                       std::to_string(t->columns.size()));
    std::vector<double> row(tok.size());
    for (std::size_t c = 0; c < tok.size(); ++c)
      if (!parse_double(tok[c], &row[c]))
        throw InputError(t->source + ":" + std::to_string(lineno) + ": column '" + t->columns[c] +
                         "' = '" + tok[c] + "' is not a number");
    t->rows.push_back(std::move(row));
    t->lines.push_back(lineno);
  }
  if (t->rows.size() < 2)
    throw InputError(t->source + ": " + std::to_string(t->rows.size()) +
                     " spectral rows (at least 2 are needed)");
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> lines;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) {
    if (!l.empty() && l.back() == '\r') l.pop_back();
    lines.push_back(l);
  }
  return lines;
}

// tape7: finds the spectral header row; radiance mode (TOT_TRANS) or transmitted solar
// (IEMSCT = 3: FREQ TRANS SOL TR SOLAR).
enum class Tape7Mode { radiance, solar };

Table read_tape7(const std::string& text, const std::string& source, Tape7Mode mode) {
  const auto lines = lines_of(text);
  Table t;
  t.source = source;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const auto tok = split_ws(lines[i]);
    if (tok.empty() || tok[0] != "FREQ") continue;
    const bool radiance = tok.size() > 2 && tok[1] == "TOT_TRANS";
    const bool multi_los = tok.size() > 2 && tok[1] == "LOS";
    const bool solar = tok.size() == 5 && tok[1] == "TRANS" && tok[2] == "SOL" && tok[3] == "TR";
    const std::string at = source + ":" + std::to_string(i + 1) + ": ";
    if (multi_los)
      throw InputError(at + "several lines of sight (LOS column): give one path per file");
    if (mode == Tape7Mode::radiance && !radiance)
      throw InputError(at +
                       "not a radiance-mode tape7 (IEMSCT = 1 or 2: header FREQ TOT_TRANS "
                       "PTH_THRML ...)");
    if (mode == Tape7Mode::solar && !solar)
      throw InputError(at +
                       "not a transmitted-solar tape7 (IEMSCT = 3: header FREQ TRANS SOL "
                       "TR SOLAR)");
    t.columns = solar ? std::vector<std::string>{"FREQ", "TRANS", "SOL_TR", "SOLAR"} : tok;
    read_rows(lines, i + 1, &t);
    return t;
  }
  throw InputError(source + ": no tape7 spectral header row (a line starting with FREQ)");
}

// The FREQ grids of two runs must agree sample by sample.
void same_grid(const Table& a, std::size_t ca, const Table& b, std::size_t cb) {
  if (a.rows.size() != b.rows.size())
    throw InputError(b.source + ": " + std::to_string(b.rows.size()) + " spectral rows, " +
                     a.source + " has " + std::to_string(a.rows.size()) +
                     " (the runs must share one spectral grid)");
  for (std::size_t i = 0; i < a.rows.size(); ++i) {
    const double x = a.rows[i][ca], y = b.rows[i][cb];
    if (std::fabs(x - y) > 1e-9 * std::fabs(x))
      throw InputError(b.source + ":" + std::to_string(b.lines[i]) + ": spectral value " +
                       message_number(y) + " differs from " + message_number(x) + " in " +
                       a.source + " (the runs must share one spectral grid)");
  }
}

void check_transmission(const Table& t, std::size_t i, double tau) {
  if (tau < 0.0 || tau > 1.0)
    throw InputError(t.source + ":" + std::to_string(t.lines[i]) + ": transmission " +
                     message_number(tau) + " is outside [0, 1]");
}

void check_nonnegative(const Table& t, std::size_t i, const std::string& what, double v) {
  if (!(v >= 0.0))
    throw InputError(t.source + ":" + std::to_string(t.lines[i]) + ": " + what + " = " +
                     message_number(v) + " is negative");
}

// The CSV's per-cm^-1 columns: values held in W m^-2 (sr^-1) / cm^-1, written in uW cm^-2.
SpectralColumn cm1_column(const std::string& name) {
  SpectralColumn c;
  c.name = name;
  c.density = SpectralDensity::per_cm1;
  c.unit_scale = kMicroWattPerCm2ToWattPerM2;
  return c;
}

SpectralColumn um_column(const std::string& name) {
  SpectralColumn c;
  c.name = name;
  c.density = SpectralDensity::per_um;
  c.unit_scale = 1.0;
  return c;
}

// Orders the samples by increasing x (AtmosphereSpectrum's invariant) and checks monotony.
void finish(AtmosphereSpectrum& s) {
  const bool decreasing = s.x.back() < s.x.front();
  for (std::size_t i = 1; i < s.x.size(); ++i)
    if ((s.x[i] > s.x[i - 1]) == decreasing || s.x[i] == s.x[i - 1])
      throw InputError(s.source + ":" + std::to_string(s.line[i]) + ": spectral value " +
                       message_number(s.x[i]) + " after " + message_number(s.x[i - 1]) +
                       ": the spectral axis is not monotone");
  if (decreasing) {
    const auto flip = [](auto& v) { std::reverse(v.begin(), v.end()); };
    flip(s.x);
    flip(s.line);
    flip(s.tau);
    flip(s.path.values);
    flip(s.down.values);
    flip(s.sun.values);
  }
}

}  // namespace

std::string read_text_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open");
  std::ostringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

AtmosphereSpectrum import_tape7(const std::string& view_text, const std::string& view_source,
                                const std::string& sky_text, const std::string& sky_source,
                                const std::string& sun_text, const std::string& sun_source) {
  const Table view = read_tape7(view_text, view_source, Tape7Mode::radiance);
  const Table sky = read_tape7(sky_text, sky_source, Tape7Mode::radiance);
  const std::size_t vf = view.col("FREQ"), vt = view.col("TOT_TRANS"), vp = view.col("PTH_THRML"),
                    vs = view.col("SOL_SCAT");
  const std::size_t sf = sky.col("FREQ"), sp = sky.col("PTH_THRML"), ss = sky.col("SOL_SCAT");
  same_grid(view, vf, sky, sf);
  std::optional<Table> sun;
  if (!sun_text.empty()) {
    sun = read_tape7(sun_text, sun_source, Tape7Mode::solar);
    same_grid(view, vf, *sun, sun->col("FREQ"));
  }
  AtmosphereSpectrum s;
  s.source = view_source;
  s.axis = SpectralAxis::wavenumber_cm1;
  s.path = cm1_column("path_radiance_uW_cm2_sr_cm-1");
  s.down = cm1_column("downwelling_uW_cm2_sr_cm-1");
  if (sun) s.sun = cm1_column("solar_irradiance_uW_cm2_cm-1");
  // W cm^-2 sr^-1 / cm^-1 -> uW cm^-2 ... (x 1e6), held in W m^-2 ... (x 1e-2).
  const double scale = kWattToMicroWatt * kMicroWattPerCm2ToWattPerM2;
  for (std::size_t i = 0; i < view.rows.size(); ++i) {
    const auto& r = view.rows[i];
    check_transmission(view, i, r[vt]);
    const double path = r[vp] + r[vs], sky_radiance = sky.rows[i][sp] + sky.rows[i][ss];
    check_nonnegative(view, i, "PTH_THRML + SOL_SCAT", path);
    check_nonnegative(sky, i, "PTH_THRML + SOL_SCAT", sky_radiance);
    s.x.push_back(r[vf]);
    s.line.push_back(view.lines[i]);
    s.tau.push_back(r[vt]);
    s.path.values.push_back(path * scale);
    s.down.values.push_back(sky_radiance * scale);
    if (sun) {
      const double e = sun->rows[i][sun->col("SOL_TR")];
      check_nonnegative(*sun, i, "SOL TR", e);
      s.sun.values.push_back(e * scale);
    }
  }
  finish(s);
  return s;
}

namespace {

// uvspec with `output_user lambda edir edn uu`: four numbers a row, no header.
Table read_uvspec(const std::string& text, const std::string& source) {
  Table t;
  t.source = source;
  t.columns = {"lambda", "edir", "edn", "uu"};
  const auto lines = lines_of(text);
  std::size_t first = 0;
  while (first < lines.size() && (split_ws(lines[first]).empty() || lines[first][0] == '#'))
    ++first;
  read_rows(lines, first, &t);
  return t;
}

}  // namespace

AtmosphereSpectrum import_uvspec(const UvspecRuns& u) {
  double to_W_m2_um = 0;
  // per nm -> per um: x 1e3; mW -> W: x 1e-3.
  if (u.unit == "W_m2_nm")
    to_W_m2_um = 1e3;
  else if (u.unit == "mW_m2_nm")
    to_W_m2_um = 1.0;
  else
    throw InputError("uvspec unit '" + u.unit + "' is not one of W_m2_nm, mW_m2_nm");
  if (!(u.hot_K > u.cold_K) || !(u.cold_K >= 0))
    throw InputError("uvspec: the hot run's surface temperature (" + message_number(u.hot_K) +
                     " K) must exceed the cold run's (" + message_number(u.cold_K) + " K)");
  const Table hot = read_uvspec(u.hot_text, u.hot_source);
  const Table cold = read_uvspec(u.cold_text, u.cold_source);
  const Table ground = read_uvspec(u.ground_text, u.ground_source);
  same_grid(hot, 0, cold, 0);
  same_grid(hot, 0, ground, 0);
  std::optional<Table> sun;
  double cos_sza = 1;
  if (!u.sun_text.empty()) {
    sun = read_uvspec(u.sun_text, u.sun_source);
    same_grid(hot, 0, *sun, 0);
    if (!(u.sza_deg >= 0 && u.sza_deg < 89))
      throw InputError("uvspec: --sza-deg " + message_number(u.sza_deg) + " must be in [0, 89)");
    cos_sza = std::cos(u.sza_deg * phys::kDegToRad);
  }
  AtmosphereSpectrum s;
  s.source = u.hot_source;
  s.axis = SpectralAxis::wavelength_um;
  s.path = um_column("path_radiance_W_m2_sr_um");
  s.down = um_column("downwelling_W_m2_sr_um");
  if (sun) s.sun = um_column("solar_irradiance_W_m2_um");
  // Rounding of the printed values can put tau a hair outside [0, 1]: up to 1e-4 is clamped,
  // beyond that the runs do not fit the recipe and the import stops.
  constexpr double kTauSlack = 1e-4;
  for (std::size_t i = 0; i < hot.rows.size(); ++i) {
    const double lambda_um = hot.rows[i][0] * 1e-3;
    const double b_hot = phys::planck_radiance(lambda_um, u.hot_K);
    const double b_cold = phys::planck_radiance(lambda_um, u.cold_K);
    const double uu_hot = hot.rows[i][3] * to_W_m2_um, uu_cold = cold.rows[i][3] * to_W_m2_um;
    double tau = (uu_hot - uu_cold) / (b_hot - b_cold);
    if (!(tau >= -kTauSlack && tau <= 1 + kTauSlack))
      throw InputError(u.hot_source + ":" + std::to_string(hot.lines[i]) + ": transmission " +
                       message_number(tau) + " from the hot and cold runs is outside [0, 1]");
    tau = std::fmin(std::fmax(tau, 0.0), 1.0);
    const double path = std::fmax(uu_cold - tau * b_cold, 0.0);
    const double down = ground.rows[i][2] * to_W_m2_um / phys::kPi;
    check_nonnegative(ground, i, "edn", down);
    s.x.push_back(lambda_um);
    s.line.push_back(hot.lines[i]);
    s.tau.push_back(tau);
    s.path.values.push_back(path);
    s.down.values.push_back(down);
    if (sun) {
      const double e = sun->rows[i][1] * to_W_m2_um / cos_sza;
      check_nonnegative(*sun, i, "edir", e);
      s.sun.values.push_back(e);
    }
  }
  finish(s);
  return s;
}

}  // namespace brdf::io
