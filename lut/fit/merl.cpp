#include "lut/fit/merl.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <limits>

#include "lut/physics/constants.h"
#include "lut/util/input_error.h"
#include "lut/physics/geometry.h"

namespace brdf::fit {

using phys::kPi;
using phys::Vec3;

namespace {

// Largest grid accepted from a file header (a guard against absurd allocations from a corrupt
// header; MERL's is 90 x 90 x 180).
constexpr int kMaxMerlDim = 4096;

std::int32_t read_le_i32(const unsigned char* p) {
  const std::uint32_t u = std::uint32_t(p[0]) | (std::uint32_t(p[1]) << 8) |
                          (std::uint32_t(p[2]) << 16) | (std::uint32_t(p[3]) << 24);
  std::int32_t v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

double read_le_f64(const unsigned char* p) {
  std::uint64_t u = 0;
  for (int k = 7; k >= 0; --k) u = (u << 8) | p[k];
  double v;
  std::memcpy(&v, &u, sizeof v);
  return v;
}

void put_le_i32(std::string& out, std::int32_t v) {
  std::uint32_t u;
  std::memcpy(&u, &v, sizeof u);
  for (int k = 0; k < 4; ++k) out.push_back(static_cast<char>((u >> (8 * k)) & 0xFFu));
}

void put_le_f64(std::string& out, double v) {
  std::uint64_t u;
  std::memcpy(&u, &v, sizeof u);
  for (int k = 0; k < 8; ++k) out.push_back(static_cast<char>((u >> (8 * k)) & 0xFFu));
}

Vec3 rotate_z(Vec3 v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x - s * v.y, s * v.x + c * v.y, v.z};
}

// Rotation about the binormal (0, 1, 0), MERL's rotate_vector(v, binormal, angle).
Vec3 rotate_y(Vec3 v, double angle) {
  const double c = std::cos(angle), s = std::sin(angle);
  return {c * v.x + s * v.z, v.y, c * v.z - s * v.x};
}

int clamp_index(double x, int n) {
  if (!(x > 0.0)) return 0;  // also NaN
  const double f = std::floor(x);
  return f >= n - 1 ? n - 1 : static_cast<int>(f);
}

}  // namespace

MerlBrdf read_merl_binary(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open MERL file");
  f.seekg(0, std::ios::end);
  const std::streamoff size = f.tellg();
  f.seekg(0, std::ios::beg);
  std::string bytes(size > 0 ? static_cast<size_t>(size) : size_t{0}, '\0');
  f.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!f) throw InputError(path + ": cannot read MERL file");
  if (bytes.size() < 12)
    throw InputError(path + ": not a MERL BRDF file (" + std::to_string(bytes.size()) +
                     " bytes, the header alone is 12)");
  const auto* p = reinterpret_cast<const unsigned char*>(bytes.data());
  MerlBrdf b;
  for (int k = 0; k < 3; ++k) {
    const std::int32_t d = read_le_i32(p + 4 * k);
    if (d <= 0 || d > kMaxMerlDim)
      throw InputError(path + ": MERL header dimension " + std::to_string(k) + " = " +
                       std::to_string(d) + " is not in 1.." + std::to_string(kMaxMerlDim) +
                       " (MERL files are 90 x 90 x 180)");
    b.dims[static_cast<size_t>(k)] = d;
  }
  const size_t n = 3 * b.channel_size();
  const size_t expected = 12 + 8 * n;
  if (bytes.size() != expected)
    throw InputError(path + ": MERL file is " + std::to_string(bytes.size()) +
                     " bytes; dimensions " + std::to_string(b.dims[0]) + " x " +
                     std::to_string(b.dims[1]) + " x " + std::to_string(b.dims[2]) +
                     " x 3 channels need " + std::to_string(expected) +
                     (bytes.size() < expected ? " (truncated)" : ""));
  b.stored.resize(n);
  for (size_t i = 0; i < n; ++i) b.stored[i] = read_le_f64(p + 12 + 8 * i);
  return b;
}

void write_merl_binary(const MerlBrdf& b, const std::string& path) {
  std::string out;
  out.reserve(12 + 8 * b.stored.size());
  for (int d : b.dims) put_le_i32(out, d);
  for (double v : b.stored) put_le_f64(out, v);
  std::ofstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot write MERL file");
  f.write(out.data(), static_cast<std::streamsize>(out.size()));
  if (!f) throw InputError(path + ": error writing MERL file");
}

int merl_channel(const std::string& name) {
  if (name == "red") return 0;
  if (name == "green") return 1;
  if (name == "blue") return 2;
  throw InputError("MERL channel '" + name + "' is not one of: red, green, blue");
}

MerlIndex merl_index(Vec3 wi, Vec3 ws, const std::array<int, 3>& dims) {
  const Vec3 h = wi + ws;
  const double h_xy = std::hypot(h.x, h.y);
  const double theta_h = std::atan2(h_xy, h.z);
  const double phi_h = std::atan2(h.y, h.x);
  const Vec3 d = rotate_y(rotate_z(wi, -phi_h), -theta_h);
  const double theta_d = std::atan2(std::hypot(d.x, d.y), d.z);
  double phi_d = std::atan2(d.y, d.x);
  // Isotropy and reciprocity: phi_d and phi_d + pi are the same sample.
  if (phi_d < 0.0) phi_d += kPi;
  MerlIndex b;
  b.theta_h = clamp_index(std::sqrt(theta_h / (kPi / 2)) * dims[0], dims[0]);
  b.theta_d = clamp_index(theta_d / (kPi / 2) * dims[1], dims[1]);
  b.phi_d = clamp_index(phi_d / kPi * dims[2], dims[2]);
  return b;
}

std::array<Vec3, 2> merl_bin_directions(const MerlIndex& bin, const std::array<int, 3>& dims) {
  const double u = (bin.theta_h + 0.5) / dims[0];
  const double theta_h = u * u * (kPi / 2);
  const double theta_d = (bin.theta_d + 0.5) / dims[1] * (kPi / 2);
  const double phi_d = (bin.phi_d + 0.5) / dims[2] * kPi;
  const Vec3 d{std::sin(theta_d) * std::cos(phi_d), std::sin(theta_d) * std::sin(phi_d),
               std::cos(theta_d)};
  const Vec3 wi = rotate_y(d, theta_h);  // phi_h = 0
  const Vec3 h{std::sin(theta_h), 0.0, std::cos(theta_h)};
  const Vec3 ws = 2.0 * dot(wi, h) * h - wi;
  return {wi, ws};
}

size_t merl_offset(const MerlIndex& bin, const std::array<int, 3>& dims) {
  return size_t(bin.phi_d) +
         size_t(dims[2]) * (size_t(bin.theta_d) + size_t(dims[1]) * size_t(bin.theta_h));
}

double merl_lookup(const MerlBrdf& b, int channel, Vec3 wi, Vec3 ws) {
  const size_t i =
      merl_offset(merl_index(wi, ws, b.dims), b.dims) + size_t(channel) * b.channel_size();
  const double v = b.stored[i];
  if (v < 0.0) return std::numeric_limits<double>::quiet_NaN();  // not measured
  return v * kMerlScale[static_cast<size_t>(channel)];
}

std::vector<Measurement> merl_in_plane_samples(const MerlBrdf& b, int channel, double wavelength_um,
                                               const std::vector<double>& theta_i_deg,
                                               double theta_s_step_deg, double theta_s_max_deg) {
  std::vector<Measurement> out;
  const int steps = static_cast<int>(std::floor(theta_s_max_deg / theta_s_step_deg + 1e-9));
  for (double ti : theta_i_deg) {
    for (int side = -1; side <= 1; side += 2) {
      for (int k = (side < 0 ? 1 : 0); k <= steps; ++k) {
        Measurement m;
        m.wavelength_um = wavelength_um;
        m.theta_i_deg = ti;
        m.theta_s_deg = k * theta_s_step_deg;
        m.phi_s_deg = side > 0 ? 180.0 : 0.0;
        const double f = merl_lookup(b, channel, phys::direction_from_deg(ti, 0.0),
                                     phys::direction_from_deg(m.theta_s_deg, m.phi_s_deg));
        if (std::isnan(f)) continue;
        m.brdf_per_sr = f;
        out.push_back(m);
      }
    }
  }
  return out;
}

}  // namespace brdf::fit
