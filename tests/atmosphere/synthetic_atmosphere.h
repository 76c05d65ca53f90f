#pragma once
// A synthetic line-by-line atmosphere written by the tests: a weak continuum plus many narrow
// Lorentz lines (fixed seed), some strong lines placed on band flanks so that bands straddle
// them; transmission exp(-od), path radiance (1 - tau) L_B(T_air), downwelling (1 - tau_sky)
// L_B(T_sky) with tau_sky = exp(-2 od), direct solar irradiance Omega L_B(T_sun) exp(-1.4 od).
// Written as a CSV in the documented layout, wavenumber axis, uW cm^-2 sr^-1 / cm^-1 units.
// Also the same spectra evaluated directly (for the tests' own integrals).
#include <cmath>
#include <cstdio>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "lut/physics/radiometry.h"

namespace brdf::testing {

struct SyntheticAtmosphere {
  double nu_lo_cm1 = 780.0, nu_hi_cm1 = 1350.0, step_cm1 = 0.25;
  double T_air_K = 288.0, T_sky_K = 268.0, T_sun_K = 5800.0;
  std::vector<double> line_nu, line_strength, line_hwhm;

  explicit SyntheticAtmosphere(std::uint64_t seed = 7, int lines = 900) {
    std::mt19937_64 rng(seed);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    for (int i = 0; i < lines; ++i) {
      line_nu.push_back(nu_lo_cm1 + (nu_hi_cm1 - nu_lo_cm1) * u(rng));
      line_strength.push_back(0.02 * std::pow(10.0, 2.0 * u(rng)));  // od at centre 0.02-2
      line_hwhm.push_back(0.1 + 0.3 * u(rng));
    }
    // Strong lines (od 3-6 at centre) on the flanks of typical 0.05-0.1 um bands.
    for (const double nu : {1162.8, 1123.1, 1030.0, 961.5, 925.9, 892.9, 862.1, 833.3})
      for (const double off : {-1.7, 2.9}) {
        line_nu.push_back(nu + off);
        line_strength.push_back(3.0 + 3.0 * u(rng));
        line_hwhm.push_back(0.25);
      }
  }
  double optical_depth(double nu) const {
    double od = 0.08 + 0.12 * (nu - nu_lo_cm1) / (nu_hi_cm1 - nu_lo_cm1);
    for (std::size_t i = 0; i < line_nu.size(); ++i) {
      const double d = (nu - line_nu[i]) / line_hwhm[i];
      od += line_strength[i] / (1.0 + d * d);
    }
    return od;
  }
  // Per-um values at wavenumber nu.
  double tau(double nu) const { return std::exp(-optical_depth(nu)); }
  double path_um(double nu) const {
    return (1.0 - tau(nu)) * phys::planck_radiance(1e4 / nu, T_air_K);
  }
  double down_um(double nu) const {
    return (1.0 - std::exp(-2.0 * optical_depth(nu))) * phys::planck_radiance(1e4 / nu, T_sky_K);
  }
  double sun_um(double nu) const {
    return phys::sun_solid_angle_sr() * phys::planck_radiance(1e4 / nu, T_sun_K) *
           std::exp(-1.4 * optical_depth(nu));
  }
  // The CSV text. Per um -> uW cm^-2 (sr^-1) per cm^-1: x lambda^2 / 1e4 x 100.
  std::string csv(bool with_sun = true, bool decreasing = false) const {
    std::string out =
        "# synthetic line-by-line atmosphere (tests)\nwavenumber_cm-1,transmission,"
        "path_radiance_uW_cm2_sr_cm-1,downwelling_uW_cm2_sr_cm-1";
    out += with_sun ? ",solar_irradiance_uW_cm2_cm-1\n" : "\n";
    const int n = static_cast<int>(std::lround((nu_hi_cm1 - nu_lo_cm1) / step_cm1));
    char buf[200];
    for (int j = 0; j <= n; ++j) {
      const int i = decreasing ? n - j : j;
      const double nu = nu_lo_cm1 + step_cm1 * i;
      const double lam = 1e4 / nu, to_cm1 = lam * lam / 1e4 * 100.0;
      std::snprintf(buf, sizeof buf, "%.17g,%.17g,%.17g,%.17g", nu, tau(nu), path_um(nu) * to_cm1,
                    down_um(nu) * to_cm1);
      out += buf;
      if (with_sun) {
        std::snprintf(buf, sizeof buf, ",%.17g", sun_um(nu) * to_cm1);
        out += buf;
      }
      out += "\n";
    }
    return out;
  }
};

// The test's own integral: composite Simpson at `sub` intervals per file interval, in
// wavenumber, of R(lambda) x(nu) |d lambda / d nu| with x the file's values interpolated
// linearly in nu (in the file's per-cm^-1 unit) and then converted to per um.
struct FileSamples {
  std::vector<double> nu, tau, path, down, sun;  // per cm^-1 values, W m^-2 (sr^-1) / cm^-1
};

inline FileSamples samples_of(const testing::SyntheticAtmosphere& atm) {
  FileSamples f;
  const int n = static_cast<int>(std::lround((atm.nu_hi_cm1 - atm.nu_lo_cm1) / atm.step_cm1));
  for (int i = 0; i <= n; ++i) {
    const double nu = atm.nu_lo_cm1 + atm.step_cm1 * i, lam = 1e4 / nu;
    const double to_cm1 = lam * lam / 1e4;
    f.nu.push_back(nu);
    f.tau.push_back(atm.tau(nu));
    f.path.push_back(atm.path_um(nu) * to_cm1);
    f.down.push_back(atm.down_um(nu) * to_cm1);
    f.sun.push_back(atm.sun_um(nu) * to_cm1);
  }
  return f;
}

using Integrand =
    std::function<double(double nu, double tau, double path_cm1, double down_cm1, double sun_cm1)>;

inline double simpson_band(const FileSamples& f, const phys::SpectralBand& b, const Integrand& g,
                           int sub = 40) {
  double num = 0, den = 0;
  const double nu_a = 1e4 / (b.center_um + 3 * b.fwhm_um),
               nu_b = 1e4 / (b.center_um - 3 * b.fwhm_um);
  for (std::size_t i = 0; i + 1 < f.nu.size(); ++i) {
    if (f.nu[i + 1] < nu_a || f.nu[i] > nu_b) continue;
    const double h = (f.nu[i + 1] - f.nu[i]) / sub;
    for (int j = 0; j <= sub; ++j) {
      const double u = static_cast<double>(j) / sub, nu = f.nu[i] + u * (f.nu[i + 1] - f.nu[i]);
      const double lerp_tau = f.tau[i] + u * (f.tau[i + 1] - f.tau[i]);
      const double lp = f.path[i] + u * (f.path[i + 1] - f.path[i]);
      const double ld = f.down[i] + u * (f.down[i + 1] - f.down[i]);
      const double ls = f.sun[i] + u * (f.sun[i + 1] - f.sun[i]);
      const double wj = (j == 0 || j == sub) ? 1.0 : (j % 2 ? 4.0 : 2.0);
      // R(lambda) d lambda = R (1e4 / nu^2) d nu
      const double r = phys::band_response(b, 1e4 / nu) * 1e4 / (nu * nu) * wj * h / 3.0;
      num += r * g(nu, lerp_tau, lp, ld, ls);
      den += r;
    }
  }
  return num / den;
}

}  // namespace brdf::testing
