#include "lut/fit/measurements.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <ostream>

#include "lut/io/csv.h"

namespace brdf::fit {

namespace {

MeasurementSet from_table(const io::CsvTable& t) {
  MeasurementSet set;
  set.source = t.source;
  const size_t c_w = t.require("wavelength_um"), c_ti = t.require("theta_i_deg"),
               c_pi = t.require("phi_i_deg"), c_ts = t.require("theta_s_deg"),
               c_ps = t.require("phi_s_deg"), c_f = t.require("brdf_per_sr");
  const auto c_sigma = t.find("sigma_per_sr");
  set.has_sigma = c_sigma.has_value();

  for (size_t r = 0; r < t.rows.size(); ++r) {
    Measurement m;
    m.line = t.line_numbers[r];
    std::string reason;
    auto field = [&](size_t col, double& out) {
      if (!reason.empty()) return;
      const std::string& text = t.rows[r][col];
      char* end = nullptr;
      out = std::strtod(text.c_str(), &end);
      const std::string name = "field '" + t.columns[col] + "'";
      if (text.empty() || end != text.c_str() + text.size())
        reason = name + " = '" + text + "' is not a number";
      else if (std::isnan(out))
        reason = name + " is NaN";
      else if (std::isinf(out))
        reason = name + " is infinite";
    };
    auto require = [&](bool ok, size_t col, const std::string& what) {
      if (reason.empty() && !ok)
        reason = "field '" + t.columns[col] + "' = " + t.rows[r][col] + " " + what;
    };
    field(c_w, m.wavelength_um);
    field(c_ti, m.theta_i_deg);
    field(c_pi, m.phi_i_deg);
    field(c_ts, m.theta_s_deg);
    field(c_ps, m.phi_s_deg);
    field(c_f, m.brdf_per_sr);
    if (c_sigma) field(*c_sigma, m.sigma_per_sr);
    require(m.wavelength_um > 0.0, c_w, "must be a positive wavelength in um");
    require(m.theta_i_deg >= 0.0, c_ti, "is negative (theta is measured from the normal)");
    require(m.theta_i_deg < 90.0, c_ti, "is >= 90 deg (no surface reflection is defined)");
    require(m.theta_s_deg >= 0.0, c_ts, "is negative (theta is measured from the normal)");
    require(m.theta_s_deg < 90.0, c_ts, "is >= 90 deg (no surface reflection is defined)");
    require(m.brdf_per_sr >= 0.0, c_f, "is negative");
    if (c_sigma) require(m.sigma_per_sr > 0.0, *c_sigma, "must be a positive uncertainty");
    if (reason.empty())
      set.rows.push_back(m);
    else
      set.bad.push_back({m.line, reason});
  }
  return set;
}

}  // namespace

MeasurementSet read_measurements_csv(const std::string& path) {
  return from_table(io::read_csv(path));
}

MeasurementSet parse_measurements_csv(const std::string& text, const std::string& source) {
  return from_table(io::parse_csv(text, source));
}

std::string describe_bad_rows(const MeasurementSet& set, size_t max_listed) {
  std::string out;
  for (size_t k = 0; k < set.bad.size() && k < max_listed; ++k)
    out += set.source + ":" + std::to_string(set.bad[k].line) + ": " + set.bad[k].reason + "\n";
  if (set.bad.size() > max_listed)
    out += "... and " + std::to_string(set.bad.size() - max_listed) + " more bad row(s)\n";
  return out;
}

void write_measurements_csv(std::ostream& out, const std::vector<Measurement>& rows,
                            bool with_sigma, const std::vector<std::string>& comment) {
  for (const auto& c : comment) out << "# " << c << "\n";
  out << "wavelength_um,theta_i_deg,phi_i_deg,theta_s_deg,phi_s_deg,brdf_per_sr"
      << (with_sigma ? ",sigma_per_sr" : "") << "\n";
  for (const auto& m : rows) {
    out << io::format_double(m.wavelength_um) << "," << io::format_double(m.theta_i_deg) << ","
        << io::format_double(m.phi_i_deg) << "," << io::format_double(m.theta_s_deg) << ","
        << io::format_double(m.phi_s_deg) << "," << io::format_double(m.brdf_per_sr);
    if (with_sigma) out << "," << io::format_double(m.sigma_per_sr);
    out << "\n";
  }
}

std::vector<double> distinct_wavelengths(const std::vector<Measurement>& rows) {
  std::vector<double> w;
  for (const auto& m : rows) w.push_back(m.wavelength_um);
  std::sort(w.begin(), w.end());
  w.erase(std::unique(w.begin(), w.end()), w.end());
  return w;
}

double signed_in_plane_theta_s_deg(const Measurement& m, double tolerance_deg) {
  if (m.theta_s_deg == 0.0) return 0.0;
  // Relative azimuth folded into [0, 360).
  double dphi = std::fmod(m.phi_s_deg - m.phi_i_deg, 360.0);
  if (dphi < 0) dphi += 360.0;
  if (std::fabs(dphi - 180.0) <= tolerance_deg) return m.theta_s_deg;
  if (dphi <= tolerance_deg || 360.0 - dphi <= tolerance_deg) return -m.theta_s_deg;
  return std::numeric_limits<double>::quiet_NaN();
}

double angle_from_specular_deg(const Measurement& m) {
  constexpr double kDeg = 3.14159265358979323846 / 180.0;
  const double ti = m.theta_i_deg * kDeg, pi = m.phi_i_deg * kDeg;
  const double ts = m.theta_s_deg * kDeg, ps = m.phi_s_deg * kDeg;
  // mirror(w_i) = (-sin ti cos pi, -sin ti sin pi, cos ti)
  const double mx = -std::sin(ti) * std::cos(pi), my = -std::sin(ti) * std::sin(pi),
               mz = std::cos(ti);
  const double sx = std::sin(ts) * std::cos(ps), sy = std::sin(ts) * std::sin(ps),
               sz = std::cos(ts);
  const double cx = my * sz - mz * sy, cy = mz * sx - mx * sz, cz = mx * sy - my * sx;
  return std::atan2(std::sqrt(cx * cx + cy * cy + cz * cz), mx * sx + my * sy + mz * sz) / kDeg;
}

std::vector<Measurement> exclude_specular_cone(const std::vector<Measurement>& rows,
                                               double cone_deg, std::size_t* excluded) {
  std::vector<Measurement> keep;
  for (const auto& m : rows)
    if (!(cone_deg > 0.0) || angle_from_specular_deg(m) > cone_deg) keep.push_back(m);
  if (excluded != nullptr) *excluded = rows.size() - keep.size();
  return keep;
}

}  // namespace brdf::fit
