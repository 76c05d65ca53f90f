#include "lut/physics/radiometry.h"

#include <array>
#include <cmath>
#include <limits>
#include <sstream>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"

namespace brdf::phys {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInf = std::numeric_limits<double>::infinity();

// First radiation constant for radiance per micrometre with lambda in micrometres:
// 2 h c^2 [W m^2 sr^-1] * 1e24 (lambda^-5: um^-5 -> m^-5 is 1e30; per m -> per um is 1e-6).
constexpr double kC1_W_um4_m2_sr = 2.0 * kPlanck_J_s * kSpeedOfLight_m_s * kSpeedOfLight_m_s * 1e24;
// Second radiation constant h c / k in um K.
constexpr double kC2_um_K = kPlanck_J_s * kSpeedOfLight_m_s / kBoltzmann_J_K * 1e6;

// Above this exponent x = c2 / (lambda T), exp(-x) is near the subnormal range
// (exp(-708) = 3e-308) and the product c1/lambda^5 * exp(-x) could underflow before the
// prefactor lifts it back; the log-domain form is used there.
constexpr double kLogDomainExponent = 700.0;

bool valid_wavelength(double wavelength_um) {
  return std::isfinite(wavelength_um) && wavelength_um > 0.0;
}

// c1 / lambda^5 and its logarithm (the latter never overflows).
double planck_prefactor(double wavelength_um) {
  return kC1_W_um4_m2_sr / std::pow(wavelength_um, 5);
}
double log_planck_prefactor(double wavelength_um) {
  return std::log(kC1_W_um4_m2_sr) - 5.0 * std::log(wavelength_um);
}

// L_B for a valid wavelength and 0 < T < inf, from x = c2 / (lambda T).
double planck_from_exponent(double wavelength_um, double x) {
  if (x <= 1.0) {
    // eq 23, x small: expm1 keeps full precision where e^x - 1 would cancel.
    return planck_prefactor(wavelength_um) / std::expm1(x);
  }
  // eq 23 rewritten as e^-x / (1 - e^-x); -expm1(-x) is exact to rounding for any x > 1.
  const double denom = -std::expm1(-x);
  if (x < kLogDomainExponent) {
    const double a = planck_prefactor(wavelength_um);
    if (std::isfinite(a)) return a * std::exp(-x) / denom;
  }
  // Guard: very short lambda*T (exp overflow) or a prefactor beyond the double range. The
  // log-domain form underflows gracefully through the subnormals to exactly 0, never NaN.
  return std::exp(log_planck_prefactor(wavelength_um) - x) / denom;
}

// Gauss-Legendre nodes and weights on [-1, 1] (Newton iteration on P_n; |error| ~ 1e-16).
template <int N>
struct GaussLegendre {
  std::array<double, N> x{}, w{};
  GaussLegendre() {
    for (int i = 0; i < (N + 1) / 2; ++i) {
      double z = std::cos(kPi * (i + 0.75) / (N + 0.5));
      double pp = 1.0;
      for (int iter = 0; iter < 100; ++iter) {
        double p1 = 1.0, p2 = 0.0;
        for (int j = 1; j <= N; ++j) {
          const double p3 = p2;
          p2 = p1;
          p1 = ((2.0 * j - 1.0) * z * p2 - (j - 1.0) * p3) / j;
        }
        pp = N * (z * p1 - p2) / (z * z - 1.0);
        const double dz = p1 / pp;
        z -= dz;
        if (std::fabs(dz) < 1e-16) break;
      }
      x[i] = -z;
      x[N - 1 - i] = z;
      w[i] = w[N - 1 - i] = 2.0 / ((1.0 - z * z) * pp * pp);
    }
  }
};

// Band quadrature: nodes as offsets in units of fwhm (t in [-3, 3]) and weights w_k R_k
// normalized to sum 1. The response shape in t is the same for every band, so the normalized
// weights are computed once.
constexpr int kBandNodes = 48;
constexpr double kBandHalfWidthFwhm = 3.0;

struct BandRule {
  std::array<double, kBandNodes> offset_fwhm{}, weight{};
  BandRule() {
    const GaussLegendre<kBandNodes> gl;
    double sum = 0.0;
    for (int k = 0; k < kBandNodes; ++k) {
      const double t = kBandHalfWidthFwhm * gl.x[k];
      offset_fwhm[k] = t;
      weight[k] = gl.w[k] * std::exp(-4.0 * std::log(2.0) * t * t);
      sum += weight[k];
    }
    for (auto& w : weight) w /= sum;
  }
};

const BandRule& band_rule() {
  static const BandRule rule;
  return rule;
}

void validate_band(const SpectralBand& band) {
  std::ostringstream os;
  os.precision(10);
  if (!std::isfinite(band.center_um) || !(band.center_um > 0.0)) {
    os << "spectral band: center_um = " << band.center_um << " must be a positive wavelength";
    throw InputError(os.str());
  }
  if (!std::isfinite(band.fwhm_um) || band.fwhm_um < 0.0) {
    os << "spectral band: fwhm_um = " << band.fwhm_um << " must be >= 0";
    throw InputError(os.str());
  }
  if (!(band.center_um - kBandHalfWidthFwhm * band.fwhm_um > 0.0)) {
    os << "spectral band: fwhm_um = " << band.fwhm_um
       << " is too wide for center_um = " << band.center_um
       << " (the response, truncated at +-3 fwhm, would reach lambda <= 0)";
    throw InputError(os.str());
  }
}

}  // namespace

double planck_radiance(double wavelength_um, double temperature_K) {
  if (!valid_wavelength(wavelength_um) || std::isnan(temperature_K) || temperature_K < 0.0)
    return kNaN;
  // Guard: T = 0 emits nothing (the limit of eq 23); avoids c2 / 0.
  if (temperature_K == 0.0) return 0.0;
  // Guard: T = +inf is the Rayleigh-Jeans limit, infinite radiance.
  if (std::isinf(temperature_K)) return kInf;
  // eq 23
  return planck_from_exponent(wavelength_um, kC2_um_K / (wavelength_um * temperature_K));
}

double planck_radiance_dT(double wavelength_um, double temperature_K) {
  if (!valid_wavelength(wavelength_um) || std::isnan(temperature_K) || temperature_K < 0.0)
    return kNaN;
  // Guard: dL/dT -> 0 as T -> 0 (every power of T is beaten by exp(-c2 / (lambda T))).
  if (temperature_K == 0.0) return 0.0;
  // Guard: T = +inf, the Rayleigh-Jeans slope c1 lambda / (c2 lambda^5).
  if (std::isinf(temperature_K)) return planck_prefactor(wavelength_um) * wavelength_um / kC2_um_K;
  const double x = kC2_um_K / (wavelength_um * temperature_K);
  // d/dT of eq 23: L_B * (x / T) * e^x / (e^x - 1) = L_B * (x / T) / (1 - e^-x).
  return planck_from_exponent(wavelength_um, x) * (x / temperature_K) / (-std::expm1(-x));
}

double brightness_temperature(double wavelength_um, double radiance_W_m2_sr_um) {
  const double L = radiance_W_m2_sr_um;
  // Guard: a negative (or NaN) radiance has no temperature; NaN is returned, not thrown, so
  // that a noisy calibrated pixel flows through a cube as "no value".
  if (!valid_wavelength(wavelength_um) || std::isnan(L) || L < 0.0) return kNaN;
  // Guard: zero radiance is exactly 0 K (limit of eq 5; log1p(inf) would give it too, but
  // the exact value is part of the contract).
  if (L == 0.0) return 0.0;
  // Guard: infinite radiance, infinite temperature.
  if (std::isinf(L)) return kInf;
  const double y = planck_prefactor(wavelength_um) / L;
  double log1p_y;
  if (std::isfinite(y)) {
    log1p_y = std::log1p(y);
  } else {
    // Guard: subnormal radiance (c1 / (lambda^5 L) overflows). ln(1 + y) = ln y to double
    // precision for y > 1e308, taken in the log domain.
    log1p_y = log_planck_prefactor(wavelength_um) - std::log(L);
  }
  // eq 5
  return kC2_um_K / (wavelength_um * log1p_y);
}

double band_response(const SpectralBand& band, double wavelength_um) {
  validate_band(band);
  if (band.fwhm_um == 0.0) return wavelength_um == band.center_um ? 1.0 : 0.0;
  const double t = (wavelength_um - band.center_um) / band.fwhm_um;
  if (!(std::fabs(t) <= kBandHalfWidthFwhm)) return 0.0;
  return std::exp(-4.0 * std::log(2.0) * t * t);
}

double band_radiance(const SpectralBand& band, double temperature_K) {
  validate_band(band);
  if (band.fwhm_um == 0.0) return planck_radiance(band.center_um, temperature_K);
  const BandRule& rule = band_rule();
  double sum = 0.0;
  for (int k = 0; k < kBandNodes; ++k)
    sum += rule.weight[k] *
           planck_radiance(band.center_um + rule.offset_fwhm[k] * band.fwhm_um, temperature_K);
  return sum;
}

double band_radiance_dT(const SpectralBand& band, double temperature_K) {
  validate_band(band);
  if (band.fwhm_um == 0.0) return planck_radiance_dT(band.center_um, temperature_K);
  const BandRule& rule = band_rule();
  double sum = 0.0;
  for (int k = 0; k < kBandNodes; ++k)
    sum += rule.weight[k] *
           planck_radiance_dT(band.center_um + rule.offset_fwhm[k] * band.fwhm_um, temperature_K);
  return sum;
}

double band_brightness_temperature(const SpectralBand& band, double radiance_W_m2_sr_um) {
  validate_band(band);
  const double L = radiance_W_m2_sr_um;
  if (std::isnan(L) || L < 0.0) return kNaN;  // as brightness_temperature
  if (L == 0.0) return 0.0;
  if (std::isinf(L)) return kInf;
  if (band.fwhm_um == 0.0) return brightness_temperature(band.center_um, L);

  // Bracket [lo, hi] with L_band(lo) <= L <= L_band(hi); L_band(0) = 0 < L.
  double T = brightness_temperature(band.center_um, L);  // monochromatic first guess
  double lo = 0.0, hi = kInf;
  const auto tol = [](double t) {
    return std::fmax(1e-10, 8.0 * std::numeric_limits<double>::epsilon() * t);
  };
  for (int iter = 0; iter < 400; ++iter) {
    const double Lt = band_radiance(band, T);
    if (Lt == L) return T;
    if (Lt < L)
      lo = T;
    else
      hi = T;
    // Newton on ln L_band(T) - ln L: nearly linear in the Wien regime, where L_band spans
    // hundreds of orders of magnitude and Newton on L itself would crawl.
    const double dLdT = band_radiance_dT(band, T);
    double next = T - (std::log(Lt) - std::log(L)) * Lt / dLdT;
    if (!(next > lo && next < hi)) {
      // Safeguard: the Newton step left the bracket (or was not finite). Bisect, or expand
      // the bracket upwards while no upper bound is known yet.
      next = std::isinf(hi) ? 2.0 * std::fmax(T, 1.0) : 0.5 * (lo + hi);
    }
    const bool done = std::fabs(next - T) <= tol(T) || (std::isfinite(hi) && hi - lo <= tol(hi));
    T = next;
    if (done) return T;
  }
  return T;  // 400 safeguarded steps bound the bracket far below tol for any double T
}

double sun_solid_angle_sr(double sun_radius_m, double sun_distance_m) {
  if (std::isnan(sun_radius_m) || std::isnan(sun_distance_m) || sun_radius_m < 0.0 ||
      !(sun_distance_m > 0.0) || sun_radius_m > sun_distance_m) {
    std::ostringstream os;
    os.precision(10);
    os << "sun solid angle: need 0 <= sun_radius_m <= sun_distance_m, got radius " << sun_radius_m
       << " m, distance " << sun_distance_m << " m";
    throw InputError(os.str());
  }
  const double s = sun_radius_m / sun_distance_m;  // sin a
  // 2 pi (1 - cos a), with 1 - cos a = s^2 / (1 + cos a) = 2 sin^2(a/2): no cancellation.
  return kTwoPi * s * s / (1.0 + std::sqrt((1.0 - s) * (1.0 + s)));
}

double sun_solid_angle_sr() { return sun_solid_angle_sr(kSunRadius_m, kSunDistance_m); }

}  // namespace brdf::phys
