#include "host/synthetic.h"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <optional>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <thread>

#include "firmware/drivers/error_text.h"
#include "firmware/drivers/nav_source.h"
#include "firmware/geometry/solar_ephemeris.h"
#include "host/cube_io.h"
#include "host/flight_inputs.h"
#include "host/validate.h"
#include "lut/physics/constants.h"
#include "lut/util/input_error.h"
#include "lut/physics/geometry.h"

namespace brdf::host {
namespace {

constexpr double kDeg = phys::kDegToRad;

// Nominal navigation of line l (before the record format's rounding).
fw::NavRecord nominal_nav(const SyntheticFlightConfig& c, std::size_t l, std::mt19937_64& rng) {
  std::normal_distribution<double> noise(0.0, c.attitude_noise_deg);
  const double t = static_cast<double>(l) * c.line_period_s;
  const double along = c.speed_m_s * t;
  fw::NavRecord r;
  r.t_utc_s = c.t0_utc_s + t;
  // Along the heading on a sphere of the mean Earth radius (metres to degrees).
  const double R = 6371008.8;
  r.lat_deg = c.lat_deg + along * std::cos(c.yaw_deg * kDeg) / R / kDeg;
  r.lon_deg =
      c.lon_deg + along * std::sin(c.yaw_deg * kDeg) / (R * std::cos(c.lat_deg * kDeg)) / kDeg;
  r.height_m = c.height_m;
  const double phase = 2 * phys::kPi * static_cast<double>(l) /
                       static_cast<double>(std::max<std::size_t>(c.lines, 2));
  r.roll_deg = c.attitude_amplitude_deg * std::sin(phase) + noise(rng);
  r.pitch_deg = 0.5 * c.attitude_amplitude_deg * std::sin(2 * phase + 0.7) + noise(rng);
  r.yaw_deg = c.yaw_deg + 0.3 * c.attitude_amplitude_deg * std::cos(phase) + noise(rng);
  return r;
}

LineNav to_line_nav(const fw::NavRecord& r) {
  return {r.t_utc_s,   r.lat_deg, r.lon_deg, r.height_m, r.roll_deg,
          r.pitch_deg, r.yaw_deg, true,      false};
}

std::uint32_t material_at(const SyntheticFlightConfig& c, std::size_t line, std::size_t x,
                          std::size_t glint_x) {
  const std::size_t L = c.lines, W = c.samples;
  // Polished-metal strips across the swath at four along-track positions.
  for (int k = 0; k < 4; ++k) {
    const std::size_t l0 = L * static_cast<std::size_t>(2 * k + 1) / 9;
    if (line >= l0 && line < l0 + std::max<std::size_t>(4, L / 18)) return c.polished;
  }
  // A polished-metal panel on the specular track.
  if (line > L / 9 && line < 8 * L / 9 && x + W / 32 >= glint_x && x <= glint_x + W / 32 &&
      (line / std::max<std::size_t>(1, L / 12)) % 2 == 0)
    return c.polished;
  // Rough-metal roofs: a checker of rectangles.
  const std::size_t bx = x / std::max<std::size_t>(1, W / 8),
                    by = line / std::max<std::size_t>(1, L / 10);
  if ((bx + 2 * by) % 5 == 1) return c.rough;
  return c.paint;
}

double temperature_at(const SyntheticFlightConfig& c, std::size_t line, std::size_t x,
                      std::uint32_t m) {
  const double u = static_cast<double>(x) / static_cast<double>(c.samples);
  const double v = static_cast<double>(line) / static_cast<double>(c.lines);
  double T = c.T_mean_K + c.T_amplitude_K * std::sin(2 * phys::kPi * (1.3 * u + 0.4 * v)) *
                              std::cos(2 * phys::kPi * 0.8 * v);
  if (m == c.polished)
    T += 4.0;
  else if (m == c.rough)
    T += 2.0;
  return T;
}

}  // namespace

FlightGeometrySummary summarize_flight(const SyntheticFlightConfig& c) {
  FlightGeometrySummary s;
  const fw::SunAngles sun = fw::sun_angles(c.t0_utc_s, c.lat_deg, c.lon_deg, c.height_m);
  s.sun_zenith_deg = sun.zenith_deg;
  s.sun_azimuth_deg = sun.azimuth_deg;
  fw::SensorModelConfig sc;
  sc.pixels = static_cast<std::uint32_t>(c.samples);
  sc.fov_deg = c.fov_deg;
  const NavGeometry geo(sc, -1.0);
  std::vector<double> wi(3 * c.samples), ws(3 * c.samples);
  LineNav n;
  n.t_utc_s = c.t0_utc_s;
  n.lat_deg = c.lat_deg;
  n.lon_deg = c.lon_deg;
  n.height_m = c.height_m;
  n.yaw_deg = c.yaw_deg;
  geo.line(n, nullptr, wi.data(), ws.data());
  double best = 1e9;
  for (std::size_t x = 0; x < c.samples; ++x) {
    // Angle between w_s and the mirror of w_i (the specular direction over flat ground).
    const double d =
        -wi[3 * x] * ws[3 * x] - wi[3 * x + 1] * ws[3 * x + 1] + wi[3 * x + 2] * ws[3 * x + 2];
    const double ang = std::acos(std::clamp(d, -1.0, 1.0));
    if (ang < best) {
      best = ang;
      s.glint_sample = x;
    }
  }
  s.view_zenith_max_deg = 0.5 * c.fov_deg + c.attitude_amplitude_deg + 4 * c.attitude_noise_deg;
  return s;
}

namespace {

// The flight's steps: the navigation records, the bands' noise, the reference's rho_H, the cube
// rendered line by line on the worker threads, the three rasters.

// Navigation: written in the record format, then read back so that the geometry is computed
// from exactly what a replay will read.
std::vector<LineNav> write_nav_records(const std::string& path, const SyntheticFlightConfig& c) {
  std::vector<LineNav> nav;
  std::mt19937_64 rng(c.seed);
  std::ofstream f(path);
  if (!f) throw InputError(path + ": cannot write");
  f << "# synthetic flight: t_utc_s,lat_deg,lon_deg,height_m,roll_deg,pitch_deg,yaw_deg\n";
  char buf[256];
  fw::ErrorText why;
  for (std::size_t l = 0; l < c.lines; ++l) {
    const fw::NavRecord r = nominal_nav(c, l, rng);
    const std::size_t n = fw::format_nav_record(r, buf, sizeof buf);
    std::string line(buf, n);
    while (!line.empty() && (line.back() == '\n' || line.back() == '\r')) line.pop_back();
    fw::NavRecord back;
    if (fw::parse_nav_record(line, back, why) != fw::Status::kOk)
      throw std::logic_error(std::string("synthetic nav record does not parse: ") + why.c_str());
    f << line << "\n";
    nav.push_back(to_line_nav(back));
  }
  return nav;
}

// Per band: centre, FWHM, and the radiance noise of the NEdT at the mean temperature
// (emissivity 1).
struct BandNoise {
  std::vector<double> wavelength_um, fwhm_um, sigma_W_m2_sr_um;
};
BandNoise band_noise(const bake::Reference& ref, const SyntheticFlightConfig& c) {
  BandNoise n;
  for (std::size_t b = 0; b < ref.bands(); ++b) {
    const auto& band = ref.band(b).band;
    n.wavelength_um.push_back(band.center_um);
    n.fwhm_um.push_back(band.fwhm_um);
    n.sigma_W_m2_sr_um.push_back(c.nedt_K * ref.band_radiance_dT(b, c.T_mean_K));
  }
  return n;
}

// The caller's rho_H interpolant when it covers the range and the flight's materials;
// otherwise one built here into *own.
const ReferenceRho& flight_rho(const bake::Reference& ref, const SyntheticFlightConfig& c,
                               double theta_s_lo, double theta_s_hi, unsigned threads,
                               const ReferenceRho* given_rho, std::optional<ReferenceRho>* own) {
  std::vector<bool> used(ref.scene().materials.size(), false);
  for (std::uint32_t m : {c.polished, c.rough, c.paint})
    if (m < used.size()) used[m] = true;
  bool reuse = given_rho != nullptr && given_rho->covers(theta_s_lo, theta_s_hi);
  for (std::size_t m = 0; reuse && m < used.size(); ++m) reuse = !used[m] || given_rho->has(m);
  if (reuse) return *given_rho;
  own->emplace(ref, theta_s_lo, theta_s_hi, used, 1e-8, threads);
  return **own;
}

// The cube (lines x samples x bands, BIP order in memory), the true temperatures and the
// materials, rendered with the reference chain; lines shared out to `threads` workers, one noise
// stream per line so that the cube does not depend on the thread count.
struct RenderedFlight {
  std::vector<float> cube, truth;
  std::vector<std::uint8_t> materials;
};
RenderedFlight render_flight(const SyntheticFlightConfig& c, const bake::Reference& ref,
                             const std::vector<LineNav>& nav, const BandNoise& noise,
                             const ReferenceRho& rho, std::size_t glint_sample, unsigned threads) {
  const std::size_t nb = ref.bands(), ns = c.samples, nl = c.lines;
  fw::SensorModelConfig sc;
  sc.pixels = static_cast<std::uint32_t>(ns);
  sc.fov_deg = c.fov_deg;
  const NavGeometry geo(sc, -1.0);
  RenderedFlight out;
  out.cube.resize(nl * ns * nb);
  out.truth.resize(nl * ns);
  out.materials.resize(nl * ns);
  std::atomic<std::size_t> next{0};
  auto work = [&] {
    std::vector<double> wi(3 * ns), ws(3 * ns);
    for (std::size_t l; (l = next.fetch_add(1)) < nl;) {
      std::mt19937_64 rng(c.seed * 1000003u + l);
      std::normal_distribution<double> gauss(0.0, 1.0);
      geo.line(nav[l], nullptr, wi.data(), ws.data());
      for (std::size_t x = 0; x < ns; ++x) {
        const std::uint32_t m = material_at(c, l, x, glint_sample);
        const double T = temperature_at(c, l, x, m);
        out.materials[l * ns + x] = static_cast<std::uint8_t>(m);
        out.truth[l * ns + x] = static_cast<float>(T);
        const phys::Vec3 vi{wi[3 * x], wi[3 * x + 1], std::max(0.0, wi[3 * x + 2])};
        const phys::Vec3 vs{ws[3 * x], ws[3 * x + 1], ws[3 * x + 2]};
        const phys::ScatterGeometry g = phys::make_scatter_geometry(vi, vs);
        const double theta_s = std::atan2(g.sin_theta_s, g.cos_theta_s);
        for (std::size_t b = 0; b < nb; ++b) {
          const double ls = wi[3 * x + 2] > 0 ? ref.solar(m, b, g) : 0.0;
          const double L =
              ref.forward(b, ls, rho(m, b, theta_s), T) + noise.sigma_W_m2_sr_um[b] * gauss(rng);
          out.cube[(l * ns + x) * nb + b] = static_cast<float>(L);
        }
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned i = 0; i < std::max(1u, threads); ++i) pool.emplace_back(work);
  for (auto& t : pool) t.join();
  return out;
}

template <class T>
void write_raster(const RasterSpec& s, const std::vector<T>& values) {
  RasterWriter w(s);
  w.write_lines(0, s.lines, std::span<const T>(values));
  w.close();
}

// BASE radiance.bil (f32, BIL), materials.bil (u8), truth_temperature.bil (f32).
void write_flight_rasters(const std::string& base, const SyntheticFlightConfig& c,
                          const BandNoise& noise, const RenderedFlight& r, SyntheticFlight* out) {
  const std::string when = "{synthetic flight line, seed " + std::to_string(c.seed) + "}";
  RasterSpec s;
  s.path = base + "radiance.bil";
  s.interleave = Interleave::kBil;
  s.samples = c.samples;
  s.lines = c.lines;
  s.bands = noise.wavelength_um.size();
  s.type = EnviDataType::kF32;
  s.description = "at-sensor radiance, synthetic flight line (brdf demo)";
  s.units = "W m-2 sr-1 um-1";
  s.wavelength_um = noise.wavelength_um;
  s.fwhm_um = noise.fwhm_um;
  s.extra = {{"source", when}};
  write_raster(s, r.cube);
  out->cube = s.path;
  RasterSpec m = s;
  m.path = base + "materials.bil";
  m.bands = 1;
  m.type = EnviDataType::kU8;
  m.description = "material index per pixel (scene order)";
  m.units = "index";
  m.wavelength_um.clear();
  m.fwhm_um.clear();
  m.band_names = {"material"};
  write_raster(m, r.materials);
  out->materials = m.path;
  RasterSpec t = m;
  t.path = base + "truth_temperature.bil";
  t.type = EnviDataType::kF32;
  t.description = "true surface temperature of the synthetic scene";
  t.units = "K";
  t.band_names = {"temperature"};
  write_raster(t, r.truth);
  out->truth = t.path;
}

}  // namespace

SyntheticFlight write_synthetic_flight(const std::string& dir, const std::string& prefix,
                                       const SyntheticFlightConfig& c, const bake::Reference& ref,
                                       double theta_s_lo, double theta_s_hi, unsigned threads,
                                       const ReferenceRho* given_rho) {
  const auto t0 = std::chrono::steady_clock::now();
  std::filesystem::create_directories(dir);
  SyntheticFlight out;
  const FlightGeometrySummary sum = summarize_flight(c);
  out.sun_zenith_deg = sum.sun_zenith_deg;
  out.sun_azimuth_deg = sum.sun_azimuth_deg;
  out.glint_sample = sum.glint_sample;
  out.view_zenith_max_deg = sum.view_zenith_max_deg;
  const std::string base = (std::filesystem::path(dir) / prefix).string() + "_";
  out.nav = base + "nav.csv";
  const std::vector<LineNav> nav = write_nav_records(out.nav, c);
  const BandNoise noise = band_noise(ref, c);
  std::optional<ReferenceRho> own;
  const ReferenceRho& rho = flight_rho(ref, c, theta_s_lo, theta_s_hi, threads, given_rho, &own);
  const RenderedFlight rendered = render_flight(c, ref, nav, noise, rho, sum.glint_sample, threads);
  write_flight_rasters(base, c, noise, rendered, &out);
  out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return out;
}

}  // namespace brdf::host
