#pragma once
// Laws that give a model parameter as a function of wavelength, for spectral BRDF models fitted
// jointly across wavelengths (seed chapters V and VI).
//
// Conventions: wavelengths in micrometres (vacuum), lengths (sigma_s, l_c) in micrometres,
// slopes dimensionless. A law is an immutable value; at() is const and pure.
//
// The laws and their coefficients (the numbers a fit adjusts, in this order):
//   table             value_k at fixed nodes wavelength_um[k]; linear interpolation between
//                     nodes ("free per wavelength": one coefficient per fitted wavelength).
//                     Outside [first, last] node: an InputError (default) or the end value held.
//   power             value, exponent:  p(lambda) = value (lambda / lambda0_um)^exponent with a
//                     fixed reference wavelength lambda0_um. This is the "constant power of
//                     lambda" scaling the seed tests in chapter V (and rejects, section 5.5).
//   sigma-g-rough     sigma_s_um, lc_um:  p = scale sigma_g with eq 147, sigma_g = sigma_s
//                     sqrt(2) / l_c (very rough limit, g > 800; independent of lambda; only the
//                     ratio sigma_s / l_c is identifiable from data).
//   sigma-g-polished  lc_um:  p = scale sigma_g with eq 153, sigma_g = lambda / (pi l_c sqrt 2)
//                     (polished limit, g < ~0.0125; proportional to lambda).
// `scale` converts the Gaussian slope width sigma_g (eq 44: exp(-tan^2 / (2 sigma_g^2))) into
// the model's width parameter: sqrt(2) for the Beckmann rms slope m of eq 43
// (exp(-tan^2 / m^2), so m = sqrt(2) sigma_g), 1 for sigma_g itself.
//
// DECISION (eq 153): sigma_g,p is used as printed. The seed obtains it by matching the polished
// MBK exponent pi^2 l_c^2 eta_r^2 / lambda^2 against the microfacet exponent tan^2(theta_h) /
// (2 sigma_g^2); since eta_r = tan(theta_h) (cos_i + cos_s) (eq 152), the correlation length of a
// microfacet fit with this law is an effective one, l_c / (cos_i + cos_s) ~ l_c / 2 near normal
// incidence. The wavelength dependence (proportional to lambda), which is what the law is for,
// is exact in the polished limit.
#include <string>
#include <vector>

namespace brdf::phys {

enum class SpectralLawKind { kTable, kPower, kSigmaGRough, kSigmaGPolished };

// Name used in model files ("table", "power", "sigma-g-rough", "sigma-g-polished").
const char* spectral_law_name(SpectralLawKind kind);
// Inverse of spectral_law_name; InputError for an unknown name (the message lists the names).
SpectralLawKind spectral_law_from_name(const std::string& name);

// What a table law does outside its nodes.
enum class TableOutside { kError, kHold };

struct SpectralLaw {
  SpectralLawKind kind = SpectralLawKind::kPower;
  // Coefficients, in the order of spectral_law_coefficient_names().
  std::vector<double> coefficients;
  // table: strictly increasing node wavelengths (one coefficient per node).
  std::vector<double> nodes_um;
  TableOutside outside = TableOutside::kError;
  // power: reference wavelength (> 0).
  double lambda0_um = 10.0;
  // sigma-g laws: parameter = scale * sigma_g (> 0).
  double scale = 1.0;

  // The parameter value at this wavelength. InputError when a table law is asked outside its
  // nodes with outside = kError, or for a non-positive wavelength.
  double at(double wavelength_um) const;
  // Wavelength range where at() is defined ([0, inf) except for a table with kError).
  double min_wavelength_um() const;
  double max_wavelength_um() const;
};

// Coefficient names of a law ("value", "exponent", "sigma_s_um", "lc_um"); a table law has one
// "value" per node.
std::vector<std::string> spectral_law_coefficient_names(const SpectralLaw& law);

// Checks sizes (coefficients vs kind and nodes), strictly increasing finite positive nodes,
// lambda0_um > 0, scale > 0, finite coefficients, sigma_s >= 0 and l_c > 0. Throws InputError
// "<who>: ..." naming the problem.
void validate_spectral_law(const SpectralLaw& law, const std::string& who);

// Power law p0 (lambda / lambda0)^a.
double power_law(double value_at_lambda0, double wavelength_um, double lambda0_um, double exponent);

// Piecewise-linear interpolation through (nodes_um[k], values[k]); nodes strictly increasing.
// Outside the nodes: the end value (callers decide whether that is allowed). One node: constant.
double table_law_linear(const std::vector<double>& nodes_um, const std::vector<double>& values,
                        double wavelength_um);

// Default `scale` for a model parameter of this name: sqrt(2) for "m" (Beckmann rms slope,
// eq 43), 1 for "sigma_g" (eq 44); 0 when the name is not a known slope width (the file must
// then give scale).
double default_sigma_g_scale(const std::string& param_name);

}  // namespace brdf::phys
