#pragma once
// Test support for the firmware: a correction table built directly with the lut/runtime types
// (so the firmware tests do not depend on the physics library or the baker), temporary
// directories, and a minimal ENVI reader.
//
// The table: `bands` bands evenly spread over 7.6-12.3 um (monochromatic Planck at the band
// centre, computed here in long double from eq. 23), brightness tables over 150-450 K, an
// atmosphere tau = 0.9, L_path = 0.5, L_down = 3.0, and two materials:
//   "paint": Lambertian, rho_H = 0.05 (eps = 0.95), solar term c_b = E_sun,b rho_H / pi;
//   "metal": a glossy lobe centred on the specular direction, log2 L_S = log2(5) - (p^2 + q^2)
//            / (2 * 0.03^2) / ln 2 in the table's half-vector slopes (p, q), and
//            eps(theta_s) = 0.05 + 0.05 theta_s.
// Domain: theta_i in [0, 60] deg, theta_s in [0, 40] deg; glint threshold 0.1.
#include <unistd.h>

#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include "lut/runtime/correction_table.h"

namespace brdf::fw::fwtest {

inline double planck_ld(double lambda_um, double T) {
  // eq. 23: L_B = 2 h c^2 / lambda^5 / (exp(h c / (lambda k T)) - 1), W m^-2 sr^-1 um^-1.
  const long double h = 6.62607015e-34L, c = 299792458.0L, k = 1.380649e-23L;
  const long double l = lambda_um * 1e-6L;
  return static_cast<double>(2 * h * c * c / (l * l * l * l * l) /
                             std::expm1(h * c / (l * k * static_cast<long double>(T))) * 1e-6L);
}

inline double brightness_temperature_ld(double lambda_um, double L) {
  // eq. 5, the inverse of eq. 23.
  const long double h = 6.62607015e-34L, c = 299792458.0L, k = 1.380649e-23L;
  const long double l = lambda_um * 1e-6L;
  const long double c1 = 2 * h * c * c / (l * l * l * l * l) * 1e-6L;
  return static_cast<double>(h * c / (k * l) / std::log1p(c1 / static_cast<long double>(L)));
}

inline rt::CorrectionTable make_table(std::uint32_t bands) {
  constexpr double kPi = 3.14159265358979323846, kDeg = kPi / 180.0;
  rt::CorrectionTable t;
  for (std::uint32_t b = 0; b < bands; ++b) {
    t.center_um.push_back(7.6 + (12.3 - 7.6) * b / (bands > 1 ? bands - 1 : 1));
    t.fwhm_um.push_back(0.05);
  }
  t.theta_i_lo = 0;
  t.theta_i_hi = 60 * kDeg;
  t.theta_s_lo = 0;
  t.theta_s_hi = 40 * kDeg;
  t.glint_threshold = 0.1;
  // Sun: a 5800 K blackbody through the sun's solid angle (6.8e-5 sr).
  std::vector<double> atm, lam, eps_paint;
  for (std::uint32_t b = 0; b < bands; ++b) {
    const double e_sun = 6.8e-5 * planck_ld(t.center_um[b], 5800.0);
    atm.insert(atm.end(), {0.9, 0.5, 3.0, e_sun, 1000.0});
    lam.push_back(e_sun * 0.05 / kPi);
    eps_paint.push_back(0.95);
  }
  t.atmosphere = rt::ScaledColumns::encode(bands, rt::kAtmosphereColumns, atm);
  t.bt.segment_shift = 17;
  t.bt.t_lo_K = 150;
  t.bt.t_hi_K = 450;
  for (std::uint32_t b = 0; b < bands; ++b) {
    std::uint32_t first = 0, count = 0;
    rt::bt_node_range(static_cast<float>(planck_ld(t.center_um[b], 150)),
                      static_cast<float>(planck_ld(t.center_um[b], 450)), t.bt.segment_shift,
                      &first, &count);
    t.bt.first.push_back(first);
    t.bt.count.push_back(count);
    t.bt.offset.push_back(static_cast<std::uint32_t>(t.bt.values.size()));
    for (std::uint32_t j = 0; j < count; ++j) {
      const double L = rt::bt_node_radiance(t.bt, b, j);
      t.bt.values.push_back(static_cast<std::uint32_t>(
          std::llround(brightness_temperature_ld(t.center_um[b], L) * 65536.0)));
    }
  }
  rt::MaterialTable paint;
  paint.name = "paint";
  paint.solar = rt::SolarKind::kLambertian;
  paint.lambertian = rt::ScaledColumns::encode(1, bands, lam);
  paint.eps = rt::ScaledColumns::encode(1, bands, eps_paint);
  t.materials.push_back(paint);

  rt::MaterialTable metal;
  metal.name = "metal";
  metal.solar = rt::SolarKind::kTable;
  // Solar-table axes: the half vector's slopes (p, q) = (h_x, |h_y|) / h_z over the domain.
  metal.axis_theta_i = {t.theta_i_lo, t.theta_i_hi, 13};
  metal.axis_p = {std::tan((t.theta_i_lo - t.theta_s_hi) / 2),
                  std::tan((t.theta_i_hi + t.theta_s_hi) / 2), 61};
  metal.axis_q = {0, std::sin(t.theta_s_hi) / (std::cos(t.theta_i_hi) + std::cos(t.theta_s_hi)),
                  21};
  std::vector<double> basis;
  for (std::uint32_t i = 0; i < 13; ++i)
    for (std::uint32_t j = 0; j < 61; ++j)
      for (std::uint32_t k = 0; k < 21; ++k) {
        const double p = metal.axis_p.node(j), q = metal.axis_q.node(k);
        basis.push_back(-(p * p + q * q) / (2 * 0.03 * 0.03) / std::log(2.0));
      }
  metal.basis = rt::ScaledColumns::encode(13 * 61 * 21, 1, basis);
  metal.weights = rt::ScaledColumns::encode(1, bands, std::vector<double>(bands, 1.0));
  metal.offset = rt::ScaledColumns::encode(1, bands, std::vector<double>(bands, std::log2(5.0)));
  metal.floor_radiance = 1e-6;
  metal.emissivity = rt::EmissivityKind::kTable;
  metal.axis_theta_s = {0, t.theta_s_hi, 9};
  std::vector<double> me;
  for (std::uint32_t j = 0; j < 9; ++j)
    for (std::uint32_t b = 0; b < bands; ++b)
      me.push_back(0.05 + 0.05 * metal.axis_theta_s.node(j));
  metal.eps = rt::ScaledColumns::encode(9, bands, me);
  t.materials.push_back(metal);
  return t;
}

// A fresh directory under the test temp dir, removed by the destructor.
class TempDir {
 public:
  TempDir() {
    std::string tmpl = (std::filesystem::temp_directory_path() / "brdf-fw-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  const std::string& path() const { return path_; }
  std::string file(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// Writes the table and returns its path.
inline std::string write_table(const TempDir& dir, std::uint32_t bands,
                               const std::string& name = "scene.lut") {
  const std::string path = dir.file(name);
  rt::table_writer(make_table(bands)).write(path);
  return path;
}

// An ENVI header as key -> raw value (braces removed, whitespace collapsed).
inline std::map<std::string, std::string> read_envi_header(const std::string& path) {
  std::ifstream in(path);
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string text = ss.str();
  std::map<std::string, std::string> out;
  std::size_t pos = text.find('\n');  // skip "ENVI"
  while (pos != std::string::npos && pos + 1 < text.size()) {
    const std::size_t start = pos + 1;
    const std::size_t eq = text.find(" = ", start);
    if (eq == std::string::npos) break;
    const std::string key = text.substr(start, eq - start);
    std::size_t value_start = eq + 3, end;
    std::string value;
    if (text[value_start] == '{') {
      end = text.find('}', value_start);
      value = text.substr(value_start + 1, end - value_start - 1);
      pos = text.find('\n', end);
    } else {
      end = text.find('\n', value_start);
      value = text.substr(value_start, end - value_start);
      pos = end;
    }
    std::string collapsed;
    for (const char c : value) {
      if (c == '\n') continue;
      if (c == ' ' && (collapsed.empty() || collapsed.back() == ' ' || collapsed.back() == ','))
        continue;
      collapsed += c;
    }
    out[key] = collapsed;
  }
  return out;
}

// Comma-separated numbers of a header list value.
inline std::vector<double> header_numbers(const std::string& value) {
  std::vector<double> v;
  std::stringstream ss(value);
  std::string item;
  while (std::getline(ss, item, ','))
    if (!item.empty()) v.push_back(std::strtod(item.c_str(), nullptr));
  return v;
}

template <class T>
std::vector<T> read_raw(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::vector<char> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<T> v(bytes.size() / sizeof(T));
  std::memcpy(v.data(), bytes.data(), v.size() * sizeof(T));
  return v;
}

// Lines of a text file.
inline std::vector<std::string> read_lines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> v;
  for (std::string line; std::getline(in, line);) v.push_back(line);
  return v;
}

}  // namespace brdf::fw::fwtest
