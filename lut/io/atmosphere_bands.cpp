#include "lut/io/atmosphere_bands.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "lut/physics/errors.h"

namespace brdf::io {

using phys::InputError;

namespace {

// The response's support, as phys::band_response truncates it.
constexpr double kResponseHalfWidthFwhm = 3.0;
// Largest quadrature piece, in units of the Gaussian's sigma (error bound in the header).
constexpr double kPieceSigma = 1.0 / 3.0;

// 6-point Gauss-Legendre on [-1, 1].
constexpr int kNodes = 6;
constexpr double kGlX[kNodes] = {-0.9324695142031521, -0.6612093864662645, -0.2386191860831969,
                                 0.2386191860831969,  0.6612093864662645,  0.9324695142031521};
constexpr double kGlW[kNodes] = {0.1713244923791704, 0.3607615730481386, 0.4679139345726910,
                                 0.4679139345726910, 0.3607615730481386, 0.1713244923791704};

std::string fmt(double v, int digits = 6) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

std::string range_text(const AtmosphereSpectrum& s, double lo_um, double hi_um) {
  std::string t = fmt(lo_um) + "-" + fmt(hi_um) + " um";
  if (s.axis == SpectralAxis::wavenumber_cm1)
    t += " (" + fmt(1e4 / hi_um) + "-" + fmt(1e4 / lo_um) + " cm^-1)";
  return t;
}

// Linear interpolation of column values v between samples i and i + 1 at fraction u.
double lerp(const std::vector<double>& v, std::size_t i, double u) {
  return v[i] + u * (v[i + 1] - v[i]);
}

void add_node(BandQuadrature& q, const AtmosphereSpectrum& s, std::size_t seg, double x,
              double w_x) {
  const double lambda = s.wavelength_um(x);
  const double u = (x - s.x[seg]) / (s.x[seg + 1] - s.x[seg]);
  // |d lambda / d x|: 1 for a wavelength axis, 1e4 / nu^2 for a wavenumber axis.
  const double jacobian = s.axis == SpectralAxis::wavelength_um ? 1.0 : 1e4 / (x * x);
  q.lambda_um.push_back(lambda);
  q.weight.push_back(w_x * jacobian * phys::band_response(q.band, lambda));
  q.tau.push_back(lerp(s.tau, seg, u));
  // A sun file of [[atmosphere.sun]] may have no path or downwelling columns.
  if (s.path.present()) q.path.push_back(per_um(s.path, lerp(s.path.values, seg, u), lambda));
  if (s.down.present()) q.down.push_back(per_um(s.down, lerp(s.down.values, seg, u), lambda));
  if (s.sun.present()) q.sun.push_back(per_um(s.sun, lerp(s.sun.values, seg, u), lambda));
}

double solar_at(const BandQuadrature& q, std::size_t k, double T_sun_K, double omega_sr) {
  return q.sun.empty() ? omega_sr * phys::planck_radiance(q.lambda_um[k], T_sun_K) : q.sun[k];
}

}  // namespace

BandQuadrature band_quadrature(const AtmosphereSpectrum& s, const phys::SpectralBand& band,
                               std::size_t band_index) {
  phys::band_response(band, band.center_um);  // validates the band
  BandQuadrature q;
  q.band = band;
  const double half = kResponseHalfWidthFwhm * band.fwhm_um;
  const double lo_um = band.center_um - half, hi_um = band.center_um + half;
  if (lo_um < s.lambda_lo_um() || hi_um > s.lambda_hi_um())
    throw InputError(s.source + ": band " + std::to_string(band_index) + " (" +
                     fmt(band.center_um) + " um, FWHM " + fmt(band.fwhm_um) + " um) needs " +
                     range_text(s, lo_um, hi_um) + " (+-3 FWHM); the file covers " +
                     range_text(s, s.lambda_lo_um(), s.lambda_hi_um()));
  if (band.fwhm_um == 0.0) {
    // The monochromatic band: one node of weight 1 at the centre.
    const double x = s.x_of_wavelength(band.center_um);
    std::size_t seg =
        static_cast<std::size_t>(std::upper_bound(s.x.begin(), s.x.end(), x) - s.x.begin());
    seg = std::min(std::max<std::size_t>(seg, 1), s.size() - 1) - 1;
    add_node(q, s, seg, x, 1.0);
    q.weight[0] = 1.0;
    return q;
  }
  const double x_a = std::min(s.x_of_wavelength(lo_um), s.x_of_wavelength(hi_um));
  const double x_b = std::max(s.x_of_wavelength(lo_um), s.x_of_wavelength(hi_um));
  const double sigma_um = band.fwhm_um / (2.0 * std::sqrt(2.0 * std::log(2.0)));
  std::size_t seg =
      static_cast<std::size_t>(std::upper_bound(s.x.begin(), s.x.end(), x_a) - s.x.begin());
  seg = seg == 0 ? 0 : seg - 1;
  for (; seg + 1 < s.size() && s.x[seg] < x_b; ++seg) {
    const double a = std::max(s.x[seg], x_a), b = std::min(s.x[seg + 1], x_b);
    if (!(b > a)) continue;
    const double width_um = std::fabs(s.wavelength_um(b) - s.wavelength_um(a));
    const int pieces =
        std::max(1, static_cast<int>(std::ceil(width_um / (kPieceSigma * sigma_um))));
    const double h = (b - a) / pieces;
    for (int p = 0; p < pieces; ++p) {
      const double mid = a + (p + 0.5) * h;
      for (int k = 0; k < kNodes; ++k)
        add_node(q, s, seg, mid + 0.5 * h * kGlX[k], 0.5 * h * kGlW[k]);
    }
  }
  double norm = 0.0;
  for (const double w : q.weight) norm += w;
  for (double& w : q.weight) w /= norm;
  return q;
}

double BandQuadrature::path_radiance() const {
  double sum = 0.0;
  for (std::size_t k = 0; k < weight.size(); ++k) sum += weight[k] * path[k];
  return sum;
}
double BandQuadrature::tau_downwelling() const {
  double sum = 0.0;
  for (std::size_t k = 0; k < weight.size(); ++k) sum += weight[k] * tau[k] * down[k];
  return sum;
}
double BandQuadrature::tau_solar(double T_sun_K) const {
  const double omega = phys::sun_solid_angle_sr();
  double sum = 0.0;
  for (std::size_t k = 0; k < weight.size(); ++k)
    sum += weight[k] * tau[k] * solar_at(*this, k, T_sun_K, omega);
  return sum;
}
double BandQuadrature::tau_planck(double T_K) const {
  double sum = 0.0;
  for (std::size_t k = 0; k < weight.size(); ++k)
    sum += weight[k] * tau[k] * phys::planck_radiance(lambda_um[k], T_K);
  return sum;
}
double BandQuadrature::tau_planck_dT(double T_K) const {
  double sum = 0.0;
  for (std::size_t k = 0; k < weight.size(); ++k)
    sum += weight[k] * tau[k] * phys::planck_radiance_dT(lambda_um[k], T_K);
  return sum;
}
double BandQuadrature::tau_planck_temperature(double L) const {
  if (std::isnan(L) || L < 0.0) return std::numeric_limits<double>::quiet_NaN();
  if (L == 0.0) return 0.0;
  if (std::isinf(L)) return L;
  // First guess: the plain band temperature of L over the band-mean transmission (within a
  // kelvin for any line structure: B~_b / mean_tau is a weighted band Planck curve).
  double T = phys::band_brightness_temperature(band, L / mean_tau());
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  for (int iter = 0; iter < 400; ++iter) {
    const double Lt = tau_planck(T);
    if (Lt == L) return T;
    (Lt < L ? lo : hi) = T;
    // Newton on ln B~_b(T) - ln L (nearly linear in the Wien regime).
    double next = T - (std::log(Lt) - std::log(L)) * Lt / tau_planck_dT(T);
    if (!(next > lo && next < hi))
      next = std::isinf(hi) ? 2.0 * std::fmax(T, 1.0) : 0.5 * (lo + hi);
    const double tol = std::fmax(1e-10, 8.0 * std::numeric_limits<double>::epsilon() * T);
    if (std::fabs(next - T) <= tol || (std::isfinite(hi) && hi - lo <= tol)) return next;
    T = next;
  }
  return T;
}
double BandQuadrature::mean_tau() const {
  double sum = 0.0;
  for (std::size_t k = 0; k < weight.size(); ++k) sum += weight[k] * tau[k];
  return sum;
}
double BandQuadrature::mean_down() const {
  double sum = 0.0;
  for (std::size_t k = 0; k < weight.size(); ++k) sum += weight[k] * down[k];
  return sum;
}
double BandQuadrature::mean_sun(double T_sun_K) const {
  const double omega = phys::sun_solid_angle_sr();
  double sum = 0.0;
  for (std::size_t k = 0; k < weight.size(); ++k)
    sum += weight[k] * solar_at(*this, k, T_sun_K, omega);
  return sum;
}

namespace {

constexpr int kTemperatureNodes = 33;

// The emission inverted with a constant tau_b at each node T_i of a temperature grid: the band
// temperature whose L_band is L_i = int R tau L_B(T_i) / tau_b, minus T_i. The errors are small
// (below a kelvin), so Newton from T_i converges at once: the first step from the node's own
// L_band and slope, then one correction (its error (delta^2 L''/2L')^2 / ... is below 1e-10 K
// for |delta| < 2 K; tests/atmosphere compares with band_brightness_temperature).
struct EmissionGrid {
  std::vector<double> T, tau_planck, L_band, dL_band;
};

EmissionGrid emission_grid(const BandQuadrature& q, const std::vector<double>& T) {
  EmissionGrid g;
  g.T = T;
  for (const double t : T) {
    g.tau_planck.push_back(q.tau_planck(t));
    g.L_band.push_back(phys::band_radiance(q.band, t));
    g.dL_band.push_back(phys::band_radiance_dT(q.band, t));
  }
  return g;
}

double recovered_minus_T(const phys::SpectralBand& band, const EmissionGrid& g, std::size_t i,
                         double tau_b) {
  const double L = g.tau_planck[i] / tau_b;
  double delta = (L - g.L_band[i]) / g.dL_band[i];
  if (!(std::fabs(delta) < 2.0))  // far from the node: the safeguarded inverse
    return phys::band_brightness_temperature(band, L) - g.T[i];
  const double T1 = g.T[i] + delta;
  delta -= (phys::band_radiance(band, T1) - L) / phys::band_radiance_dT(band, T1);
  return delta;
}

// Signed emission errors T_recovered - T over the grid, extremes only.
void emission_error_range(const BandQuadrature& q, double tau_b, const EmissionGrid& g, double* lo,
                          double* hi) {
  *lo = 0.0;
  *hi = 0.0;
  for (std::size_t i = 0; i < g.T.size(); ++i) {
    const double e = recovered_minus_T(q.band, g, i, tau_b);
    *lo = std::min(*lo, e);
    *hi = std::max(*hi, e);
  }
}

std::vector<double> temperature_grid(double T_lo_K, double T_hi_K) {
  std::vector<double> T(kTemperatureNodes);
  for (int i = 0; i < kTemperatureNodes; ++i)
    T[i] = T_lo_K + (T_hi_K - T_lo_K) * i / (kTemperatureNodes - 1);
  return T;
}

}  // namespace

double emission_error_K(const BandQuadrature& q, double tau_b, double T_lo_K, double T_hi_K) {
  const EmissionGrid g = emission_grid(q, temperature_grid(T_lo_K, T_hi_K));
  double lo, hi;
  emission_error_range(q, tau_b, g, &lo, &hi);
  return std::max(-lo, hi);
}

BandAtmosphere band_atmosphere(const BandQuadrature& q, double T_lo_K, double T_hi_K,
                               double T_sun_K) {
  BandAtmosphere a;
  a.path = q.path_radiance();
  const EmissionGrid grid = emission_grid(q, temperature_grid(T_lo_K, T_hi_K));
  std::vector<double> g;  // int R tau L_B(T) / L_band(T)
  for (std::size_t i = 0; i < grid.T.size(); ++i) g.push_back(grid.tau_planck[i] / grid.L_band[i]);
  const double T_mid = 0.5 * (T_lo_K + T_hi_K);
  a.tau_planck_mid = q.tau_planck(T_mid) / phys::band_radiance(q.band, T_mid);
  if (!(a.tau_planck_mid > 0.0))
    throw InputError("band at " + fmt(q.band.center_um) +
                     " um: the atmosphere is opaque over the whole response (transmission 0)");
  // Minimax: the error at each T decreases with tau_b, so max(error) + min(error) decreases
  // with tau_b; bisect for the tau_b where the extremes balance, inside [min g, max g].
  double t_lo = *std::min_element(g.begin(), g.end());
  double t_hi = *std::max_element(g.begin(), g.end());
  double tau = 0.5 * (t_lo + t_hi);
  for (int it = 0; it < 60 && t_hi - t_lo > 1e-13 * t_hi; ++it) {
    tau = 0.5 * (t_lo + t_hi);
    double lo, hi;
    emission_error_range(q, tau, grid, &lo, &hi);
    (hi + lo > 0.0 ? t_lo : t_hi) = tau;
  }
  a.tau = tau;
  double lo, hi;
  emission_error_range(q, a.tau, grid, &lo, &hi);
  a.emission_error_K = std::max(-lo, hi);
  a.down = q.tau_downwelling() / a.tau;
  a.sun = q.tau_solar(T_sun_K) / a.tau;
  return a;
}

}  // namespace brdf::io
