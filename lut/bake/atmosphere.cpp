#include "lut/bake/atmosphere.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "lut/physics/errors.h"
#include "lut/physics/geometry.h"
#include "lut/physics/radiometry.h"
#include "lut/physics/reflectance.h"

namespace brdf::bake {

using phys::InputError;

namespace {

std::string num(double v, int digits = 4) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

// The band solar integrals int R tau_view E_sun(z) of the sun table at zenith z, linear in z
// between the nodes (linear interpolation of the spectra commutes with the integral).
double sun_table_solar(const std::vector<double>& zenith, const std::vector<double>& value,
                       double z) {
  if (zenith.size() == 1) return value[0];
  std::size_t i = 1;
  while (i + 1 < zenith.size() && zenith[i] < z) ++i;
  const double u = (z - zenith[i - 1]) / (zenith[i] - zenith[i - 1]);
  return value[i - 1] + u * (value[i] - value[i - 1]);
}

// int R tau_view E_sun for a sun file: the view path's tau from the main file's quadrature
// nodes, E_sun from the sun file interpolated at the same wavelengths.
double tau_solar_from(const io::BandQuadrature& view, const io::AtmosphereSpectrum& sun,
                      std::size_t b) {
  io::band_quadrature(sun, view.band, b);  // throws when the sun file does not cover the band
  // The product tau_view E_sun at the view file's nodes (the sun file's piecewise-linear column
  // evaluated there): exact when both files share the grid, a linear interpolation otherwise.
  double sum = 0.0;
  for (std::size_t k = 0; k < view.weight.size(); ++k) {
    const double lambda = view.lambda_um[k];
    const double x = sun.x_of_wavelength(lambda);
    std::size_t i =
        static_cast<std::size_t>(std::upper_bound(sun.x.begin(), sun.x.end(), x) - sun.x.begin());
    i = std::min(std::max<std::size_t>(i, 1), sun.size() - 1);
    const double u = (x - sun.x[i - 1]) / (sun.x[i] - sun.x[i - 1]);
    const double v = sun.sun.values[i - 1] + u * (sun.sun.values[i] - sun.sun.values[i - 1]);
    sum += view.weight[k] * view.tau[k] * io::per_um(sun.sun, v, lambda);
  }
  return sum;
}

}  // namespace

void apply_atmosphere(Scene& s, double z_lo, double z_hi) {
  const std::size_t nb = s.bands.size();
  s.transmission.assign(nb, 1.0);
  s.path_radiance.assign(nb, 0.0);
  s.downwelling.assign(nb, 0.0);
  s.solar_irradiance.assign(nb, 0.0);
  s.atmosphere_bands.clear();
  std::vector<double> zen;
  for (const auto& n : s.atmosphere_sun) zen.push_back(n.zenith_deg);
  if (!zen.empty() && (z_lo < zen.front() - 1e-9 || z_hi > zen.back() + 1e-9))
    throw InputError("[[atmosphere.sun]] zeniths " + num(zen.front()) + ".." + num(zen.back()) +
                     " deg do not cover the scene's sun zenith range " + num(z_lo) + ".." +
                     num(z_hi) + " deg");
  const double z_mid = 0.5 * (z_lo + z_hi);
  s.atmosphere_sun_zenith_deg = z_mid;
  s.atmosphere_solar_spread = 0.0;
  for (std::size_t b = 0; b < nb; ++b) {
    const io::BandQuadrature q = io::band_quadrature(*s.atmosphere, s.bands[b], b);
    io::BandAtmosphere a;
    try {
      a = io::band_atmosphere(q, s.object_T_lo_K, s.object_T_hi_K, s.sun.temperature_K);
    } catch (const InputError& e) {
      throw InputError(s.atmosphere_file + ": band " + std::to_string(b) + ": " + e.what());
    }
    if (!zen.empty()) {
      std::vector<double> v;
      for (const auto& n : s.atmosphere_sun) v.push_back(tau_solar_from(q, *n.spectrum, b));
      const double mid = sun_table_solar(zen, v, z_mid);
      a.sun = mid / a.tau;
      // The spread over the range: the ends and every node inside.
      std::vector<double> probe = {z_lo, z_hi};
      for (const double z : zen)
        if (z > z_lo && z < z_hi) probe.push_back(z);
      if (mid > 0)
        for (const double z : probe)
          s.atmosphere_solar_spread =
              std::max(s.atmosphere_solar_spread, std::abs(sun_table_solar(zen, v, z) / mid - 1.0));
    }
    s.transmission[b] = a.tau;
    s.path_radiance[b] = a.path;
    s.downwelling[b] = a.down;
    s.solar_irradiance[b] = a.sun;
    s.atmosphere_bands.push_back(a);
  }
}

std::string describe_atmosphere(const Scene& s) {
  if (!s.atmosphere) return "";
  std::ostringstream os;
  double worst = 0, tau_lo = 1, tau_hi = 0;
  std::size_t worst_b = 0;
  for (std::size_t b = 0; b < s.atmosphere_bands.size(); ++b) {
    const auto& a = s.atmosphere_bands[b];
    if (a.emission_error_K > worst) {
      worst = a.emission_error_K;
      worst_b = b;
    }
    tau_lo = std::min(tau_lo, a.tau);
    tau_hi = std::max(tau_hi, a.tau);
  }
  os << "atmosphere: " << s.atmosphere_file << " (" << s.atmosphere->size()
     << " spectral samples): band transmission " << num(tau_lo, 3) << ".." << num(tau_hi, 3)
     << "; path, downwelling and solar terms integrated exactly over each band; the emission "
        "inverted through the atmosphere-weighted band Planck table B~_b(T) / tau_b (exact at "
        "every temperature; the plain band Planck with the minimax tau_b over "
     << s.object_T_lo_K << ".." << s.object_T_hi_K << " K would leave up to " << num(worst, 3)
     << " K, band " << worst_b << ", " << num(s.bands[worst_b].center_um, 5) << " um)\n";
  if (!s.atmosphere_sun.empty())
    os << "  sun: " << s.atmosphere_sun.size() << " solar irradiance files, read at sun zenith "
       << num(s.atmosphere_sun_zenith_deg) << " deg; over the scene's range a band's solar term "
       << "changes by up to " << num(100 * s.atmosphere_solar_spread, 3) << " %\n";
  else if (!s.atmosphere->sun.present())
    os << "  sun: blackbody at " << s.sun.temperature_K
       << " K, unattenuated to the ground (the file has no solar_irradiance)\n";
  return os.str();
}

namespace {

// The parabola through (-1, y_minus), (0, y_0), (1, y_plus) at x.
double parabola(double y_minus, double y_0, double y_plus, double x) {
  return y_0 + 0.5 * (y_plus - y_minus) * x + 0.5 * (y_plus + y_minus - 2.0 * y_0) * x * x;
}

}  // namespace

InBandVariation in_band_variation(const Reference& ref, std::size_t m, double theta_s) {
  InBandVariation out;
  const Scene& s = ref.scene();
  const phys::BrdfModel& model = *s.materials[m].model;
  const phys::Vec3 wi{std::sin(theta_s), 0.0, std::cos(theta_s)};
  const phys::Vec3 ws{-std::sin(theta_s), 0.0, std::cos(theta_s)};
  const phys::ScatterGeometry g = phys::make_scatter_geometry(wi, ws);
  const double omega = phys::sun_solid_angle_sr();
  for (std::size_t b = 0; b < ref.bands(); ++b) {
    const io::BandQuadrature& q = ref.emission_quadrature(b);
    const double lc = q.band.center_um, w = q.band.fwhm_um;
    double eps[3], f[3];
    for (int k = 0; k < 3; ++k) {
      const double lambda = lc + (k - 1) * w;
      eps[k] = 1.0 - phys::hdr(model, theta_s, 0.0, lambda).value;
      f[k] = model.eval(g, lambda);
    }
    for (const double T : {s.object_T_lo_K, s.object_T_hi_K}) {
      double d_emission = 0.0, d_solar = 0.0, slope = 0.0;
      for (std::size_t k = 0; k < q.weight.size(); ++k) {
        const double x = w > 0 ? (q.lambda_um[k] - lc) / w : 0.0;
        const double wt = q.weight[k] * q.tau[k];
        const double sun = q.sun.empty()
                               ? omega * phys::planck_radiance(q.lambda_um[k], s.sun.temperature_K)
                               : q.sun[k];
        d_emission += wt * (parabola(eps[0], eps[1], eps[2], x) - eps[1]) *
                      (phys::planck_radiance(q.lambda_um[k], T) - q.down[k]);
        d_solar += wt * sun * g.cos_theta_i * (parabola(f[0], f[1], f[2], x) - f[1]);
        slope += wt * phys::planck_radiance_dT(q.lambda_um[k], T);
      }
      const double scale = 1.0 / (eps[1] * slope);
      if (std::abs(d_emission) * scale > out.emissivity_K) {
        out.emissivity_K = std::abs(d_emission) * scale;
        out.emissivity_band = b;
      }
      if (std::abs(d_solar) * scale > out.brdf_K) {
        out.brdf_K = std::abs(d_solar) * scale;
        out.brdf_band = b;
      }
    }
  }
  return out;
}

AtmosphereTruth::AtmosphereTruth(std::shared_ptr<const io::AtmosphereSpectrum> spectrum,
                                 const Scene& s)
    : spectrum_(std::move(spectrum)) {
  std::vector<double> zen;
  for (const auto& n : s.atmosphere_sun) zen.push_back(n.zenith_deg);
  const bool sun_table = !spectrum_->sun.present() && !zen.empty();
  for (std::size_t b = 0; b < s.bands.size(); ++b) {
    q_.push_back(io::band_quadrature(*spectrum_, s.bands[b], b));
    path_.push_back(q_.back().path_radiance());
    tau_down_.push_back(q_.back().tau_downwelling());
    if (sun_table) {
      // The scene's sun table, at the zenith the table was baked for, through this file's tau.
      std::vector<double> v;
      for (const auto& n : s.atmosphere_sun) v.push_back(tau_solar_from(q_.back(), *n.spectrum, b));
      tau_sun_.push_back(sun_table_solar(zen, v, s.atmosphere_sun_zenith_deg));
    } else {
      tau_sun_.push_back(q_.back().tau_solar(s.sun.temperature_K));
    }
  }
}

double AtmosphereTruth::radiance(std::size_t b, double cos_f, double rho_H, double T_K) const {
  // At-sensor band radiance, every atmospheric term at full resolution (eqs 2-3 inside the band).
  return tau_sun_[b] * cos_f + (1.0 - rho_H) * q_[b].tau_planck(T_K) + rho_H * tau_down_[b] +
         path_[b];
}

}  // namespace brdf::bake
