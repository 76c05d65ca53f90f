#include "lut/bake/reference.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/reflectance.h"
#include "lut/runtime/coherent_glint.h"

namespace brdf::bake {

namespace {

phys::Vec3 mirror_about(const phys::Vec3& wi, double p, double q) {
  const double n = std::sqrt(1.0 + p * p + q * q);
  const phys::Vec3 h{p / n, q / n, 1.0 / n};
  const double d = 2.0 * phys::dot(wi, h);
  return {d * h.x - wi.x, d * h.y - wi.y, d * h.z - wi.z};
}

}  // namespace

void table_directions(double theta_i_rad, double p, double q, phys::Vec3* wi, phys::Vec3* ws,
                      bool* clamped) {
  *wi = {std::sin(theta_i_rad), 0.0, std::cos(theta_i_rad)};
  const double z_min = std::sin(0.1 * phys::kDegToRad);
  phys::Vec3 w = mirror_about(*wi, p, q);
  bool c = false;
  if (w.z < z_min) {
    // Guard: shorten the slope (bisection on its length) until w_s is just above the horizon.
    double lo = 0.0, hi = 1.0;
    for (int it = 0; it < 80; ++it) {
      const double mid = 0.5 * (lo + hi);
      (mirror_about(*wi, p * mid, q * mid).z >= z_min ? lo : hi) = mid;
    }
    w = mirror_about(*wi, p * lo, q * lo);
    c = true;
  }
  *ws = phys::normalized(w);
  if (clamped != nullptr) *clamped = c;
}

Reference::Reference(const Scene& s) : scene_(s) {
  const double omega = phys::sun_solid_angle_sr();
  for (std::size_t b = 0; b < s.bands.size(); ++b) {
    BandConstants c;
    c.band = s.bands[b];
    c.tau = s.transmission[b];
    c.path = s.path_radiance[b];
    c.down = s.downwelling.empty() ? phys::band_radiance(c.band, s.T_atm_K) : s.downwelling[b];
    c.sun = s.solar_irradiance.empty() ? omega * phys::band_radiance(c.band, s.sun.temperature_K)
                                       : s.solar_irradiance[b];
    c.sat = s.saturation_radiance ? *s.saturation_radiance
                                  : phys::band_radiance(c.band, *s.saturation_K);
    if (!(c.sat > c.path))
      throw phys::InputError(s.source + ": band " + std::to_string(b) +
                             ": saturation radiance is not above the path radiance");
    bands_.push_back(c);
    if (s.atmosphere) weighted_.push_back(io::band_quadrature(*s.atmosphere, c.band, b));
  }
  for (const SceneMaterial& sm : s.materials) {
    bool any = false;
    for (std::size_t b = 0; b < bands_.size() && !any; ++b)
      for (const double ti : {0.0, 60.0 * phys::kDegToRad})
        any = any || sm.model->coherent_reflectance(ti, bands_[b].band.center_um) > 0;
    has_coherent_.push_back(any);
  }
}

double Reference::band_radiance(std::size_t b, double T) const {
  return phys::band_radiance(bands_[b].band, T);
}
double Reference::band_radiance_dT(std::size_t b, double T) const {
  return phys::band_radiance_dT(bands_[b].band, T);
}
double Reference::band_bt(std::size_t b, double L) const {
  return phys::band_brightness_temperature(bands_[b].band, L);
}

double Reference::emission_radiance(std::size_t b, double T) const {
  if (weighted_.empty()) return band_radiance(b, T);
  return weighted_[b].tau_planck(T) / bands_[b].tau;
}
double Reference::emission_radiance_dT(std::size_t b, double T) const {
  if (weighted_.empty()) return band_radiance_dT(b, T);
  return weighted_[b].tau_planck_dT(T) / bands_[b].tau;
}
double Reference::emission_bt(std::size_t b, double L) const {
  if (weighted_.empty()) return band_bt(b, L);
  return weighted_[b].tau_planck_temperature(L * bands_[b].tau);
}

double Reference::solar(std::size_t m, std::size_t b, const phys::ScatterGeometry& g) const {
  if (!(g.cos_theta_i > 0)) return 0.0;
  const double f = scene_.materials[m].model->eval(g, bands_[b].band.center_um);
  return bands_[b].sun * g.cos_theta_i * f;
}

double Reference::coherent(std::size_t m, std::size_t b, double theta_i) const {
  const phys::BrdfModel& model = *scene_.materials[m].model;
  const phys::SpectralBand& band = bands_[b].band;
  if (!(band.fwhm_um > 0)) return model.coherent_reflectance(theta_i, band.center_um);
  // 16-point Gauss-Legendre on [centre - 3 fwhm, centre + 3 fwhm] with the response as weight
  // (C is smooth in lambda: g_s ~ 1 / lambda^2 and F vary by a fraction across a band).
  static constexpr double x[8] = {0.0950125098376374, 0.2816035507792589, 0.4580167776572274,
                                  0.6178762444026438, 0.7554044083550030, 0.8656312023878318,
                                  0.9445750230732326, 0.9894009349916499};
  static constexpr double w[8] = {0.1894506104550685, 0.1826034150449236, 0.1691565193950025,
                                  0.1495959888165767, 0.1246289712555339, 0.0951585116824928,
                                  0.0622535239386479, 0.0271524594117541};
  const double half = 3.0 * band.fwhm_um;
  double num = 0, den = 0;
  for (int k = 0; k < 8; ++k)
    for (const double sign : {-1.0, 1.0}) {
      const double l = band.center_um + sign * half * x[k];
      const double r = w[k] * phys::band_response(band, l);
      num += r * model.coherent_reflectance(theta_i, l);
      den += r;
    }
  return num / den;
}

bool Reference::has_coherent(std::size_t m) const {
  return m < has_coherent_.size() && has_coherent_[m];
}

double Reference::sun_at_sensor(std::size_t b) const {
  return bands_[b].tau * bands_[b].sun / phys::sun_solid_angle_sr();
}

double Reference::sun_radius_rad() const {
  // Omega = 2 pi (1 - cos r) = 4 pi sin^2(r / 2).
  return 2.0 * std::asin(std::sqrt(phys::sun_solid_angle_sr() / (4.0 * phys::kPi)));
}

double Reference::image_radius_rad() const {
  return sun_radius_rad() + 2.0 * scene_.normal_margin_deg * phys::kDegToRad;
}

double Reference::coherent_fraction(const phys::ScatterGeometry& g) const {
  if (!(g.cos_theta_i > 0)) return 0.0;
  // The view direction in the frame where the sun's azimuth is 0.
  const double vx = g.sin_theta_s * g.cos_dphi, vy = std::abs(g.sin_theta_s * g.sin_dphi);
  const double angle = rt::mirror_angle_rad(g.cos_theta_i, g.sin_theta_i, g.cos_theta_s, vx, vy);
  return rt::coherent_glint_fraction(angle, pixel_radius_rad(), image_radius_rad());
}

double Reference::coherent_signal(std::size_t m, std::size_t b,
                                  const phys::ScatterGeometry& g) const {
  const double f = coherent_fraction(g);
  if (!(f > 0)) return 0.0;
  return sun_at_sensor(b) * coherent(m, b, std::atan2(g.sin_theta_i, g.cos_theta_i)) * f;
}

bool Reference::coherent_saturates(std::size_t m, std::size_t b,
                                   const phys::ScatterGeometry& g) const {
  if (!has_coherent(m)) return false;
  return coherent_signal(m, b, g) + bands_[b].path >= bands_[b].sat;
}

double Reference::rho_h(std::size_t m, std::size_t b, double theta_s) const {
  const auto key = std::make_tuple(m, b, theta_s);
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = rho_cache_.find(key); it != rho_cache_.end()) return it->second;
  }
  const phys::ReflectanceResult r =
      phys::hdr(*scene_.materials[m].model, theta_s, 0.0, bands_[b].band.center_um);
  std::lock_guard<std::mutex> lock(mutex_);
  rho_cache_[key] = r.value;
  return r.value;
}

Reference::Inverse Reference::invert(std::size_t b, double lp, double ls, double rho,
                                     double cos_i) const {
  const BandConstants& c = bands_[b];
  Inverse out;
  const double lq = (lp - c.path) / c.tau;
  const double eps = 1.0 - rho;
  // eq 3 inverted
  out.emission = lq - ls - rho * c.down;
  const double lb = out.emission / eps;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  out.temperature_K = out.emission > 0 ? emission_bt(b, lb) : nan;
  out.glint = lp > 0 ? c.tau * ls / lp : 0.0;
  const double ls_lamb = cos_i > 0 ? c.sun * cos_i * rho / phys::kPi : 0.0;
  const double lb_lamb = lb + (ls - ls_lamb) / eps;
  out.lambertian_delta_K =
      (lb_lamb > 0 && out.emission > 0) ? emission_bt(b, lb_lamb) - out.temperature_K : nan;
  return out;
}

double Reference::forward(std::size_t b, double ls, double rho, double T) const {
  const BandConstants& c = bands_[b];
  // eqs 2-3
  return c.tau * (ls + (1.0 - rho) * emission_radiance(b, T) + rho * c.down) + c.path;
}

}  // namespace brdf::bake
