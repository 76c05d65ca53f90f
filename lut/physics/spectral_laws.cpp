#include "lut/physics/spectral_laws.h"

#include <cmath>
#include <limits>
#include <sstream>

#include "lut/physics/errors.h"
#include "lut/physics/wave_optics.h"

namespace brdf::phys {

namespace {

std::string number_text(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

size_t expected_coefficients(const SpectralLaw& law) {
  switch (law.kind) {
    case SpectralLawKind::kTable: return law.nodes_um.size();
    case SpectralLawKind::kPower:
    case SpectralLawKind::kSigmaGRough: return 2;
    case SpectralLawKind::kSigmaGPolished:
    default: return 1;
  }
}

}  // namespace

const char* spectral_law_name(SpectralLawKind kind) {
  switch (kind) {
    case SpectralLawKind::kTable: return "table";
    case SpectralLawKind::kPower: return "power";
    case SpectralLawKind::kSigmaGRough: return "sigma-g-rough";
    case SpectralLawKind::kSigmaGPolished:
    default: return "sigma-g-polished";
  }
}

SpectralLawKind spectral_law_from_name(const std::string& name) {
  for (auto k : {SpectralLawKind::kTable, SpectralLawKind::kPower, SpectralLawKind::kSigmaGRough,
                 SpectralLawKind::kSigmaGPolished})
    if (name == spectral_law_name(k)) return k;
  throw InputError("unknown spectral law '" + name +
                   "' (known: table, power, sigma-g-rough, sigma-g-polished)");
}

std::vector<std::string> spectral_law_coefficient_names(const SpectralLaw& law) {
  switch (law.kind) {
    case SpectralLawKind::kTable: return std::vector<std::string>(law.nodes_um.size(), "value");
    case SpectralLawKind::kPower: return {"value", "exponent"};
    case SpectralLawKind::kSigmaGRough: return {"sigma_s_um", "lc_um"};
    case SpectralLawKind::kSigmaGPolished:
    default: return {"lc_um"};
  }
}

void validate_spectral_law(const SpectralLaw& law, const std::string& who) {
  const std::string where = who + ": law '" + spectral_law_name(law.kind) + "'";
  if (law.kind == SpectralLawKind::kTable) {
    if (law.nodes_um.empty()) throw InputError(where + " needs at least one wavelength node");
    for (size_t k = 0; k < law.nodes_um.size(); ++k) {
      const double w = law.nodes_um[k];
      if (!(w > 0.0) || std::isinf(w))
        throw InputError(where + ": wavelength_um[" + std::to_string(k) + "] = " + number_text(w) +
                         " must be a positive finite wavelength");
      if (k > 0 && !(w > law.nodes_um[k - 1]))
        throw InputError(where + ": wavelength_um must be strictly increasing (" +
                         number_text(law.nodes_um[k - 1]) + " then " + number_text(w) + ")");
    }
  }
  if (law.coefficients.size() != expected_coefficients(law))
    throw InputError(where + " has " + std::to_string(law.coefficients.size()) +
                     " values, expected " + std::to_string(expected_coefficients(law)));
  const auto names = spectral_law_coefficient_names(law);
  for (size_t k = 0; k < law.coefficients.size(); ++k)
    if (!std::isfinite(law.coefficients[k]))
      throw InputError(where + ": " + names[k] + " = " + number_text(law.coefficients[k]) +
                       " is not finite");
  if (law.kind == SpectralLawKind::kPower &&
      (!(law.lambda0_um > 0.0) || std::isinf(law.lambda0_um)))
    throw InputError(where + ": lambda0_um = " + number_text(law.lambda0_um) +
                     " must be a positive wavelength");
  if (law.kind == SpectralLawKind::kSigmaGRough || law.kind == SpectralLawKind::kSigmaGPolished) {
    if (!(law.scale > 0.0) || std::isinf(law.scale))
      throw InputError(where + ": scale = " + number_text(law.scale) + " must be positive");
    const double lc = law.coefficients.back();
    if (!(lc > 0.0)) throw InputError(where + ": lc_um = " + number_text(lc) + " must be positive");
    if (law.kind == SpectralLawKind::kSigmaGRough && law.coefficients[0] < 0.0)
      throw InputError(where + ": sigma_s_um = " + number_text(law.coefficients[0]) +
                       " must be >= 0");
  }
}

double power_law(double value_at_lambda0, double wavelength_um, double lambda0_um,
                 double exponent) {
  // p(lambda) = p0 (lambda / lambda0)^a  (seed section 5.2: "a constant power of lambda")
  return value_at_lambda0 * std::pow(wavelength_um / lambda0_um, exponent);
}

double table_law_linear(const std::vector<double>& nodes_um, const std::vector<double>& values,
                        double wavelength_um) {
  const size_t n = nodes_um.size();
  if (n == 1 || wavelength_um <= nodes_um.front()) return values.front();
  if (wavelength_um >= nodes_um.back()) return values.back();
  size_t k = 1;
  while (nodes_um[k] < wavelength_um) ++k;
  const double t = (wavelength_um - nodes_um[k - 1]) / (nodes_um[k] - nodes_um[k - 1]);
  // Linear interpolation written so that t = 0 and t = 1 return the node values exactly.
  return (1.0 - t) * values[k - 1] + t * values[k];
}

double default_sigma_g_scale(const std::string& param_name) {
  // eq 43 (exp(-tan^2/m^2)) against eq 44 (exp(-tan^2/(2 sigma_g^2))): m = sqrt(2) sigma_g.
  if (param_name == "m") return std::sqrt(2.0);
  if (param_name == "sigma_g") return 1.0;
  return 0.0;
}

double SpectralLaw::at(double wavelength_um) const {
  if (!(wavelength_um > 0.0))
    throw InputError("spectral law '" + std::string(spectral_law_name(kind)) + "': wavelength " +
                     number_text(wavelength_um) + " um is not positive");
  switch (kind) {
    case SpectralLawKind::kTable:
      if (outside == TableOutside::kError &&
          (wavelength_um < nodes_um.front() || wavelength_um > nodes_um.back()))
        throw InputError("spectral law 'table': wavelength " + number_text(wavelength_um) +
                         " um is outside the fitted range [" + number_text(nodes_um.front()) +
                         ", " + number_text(nodes_um.back()) +
                         "] um (no extrapolation; outside = \"hold\" keeps the end values)");
      return table_law_linear(nodes_um, coefficients, wavelength_um);
    case SpectralLawKind::kPower:
      return power_law(coefficients[0], wavelength_um, lambda0_um, coefficients[1]);
    case SpectralLawKind::kSigmaGRough:
      // eq 147 (very rough limit)
      return scale * sigma_g_very_rough(coefficients[0], coefficients[1]);
    case SpectralLawKind::kSigmaGPolished:
    default:
      // eq 153 (polished limit)
      return scale * sigma_g_polished(wavelength_um, coefficients[0]);
  }
}

double SpectralLaw::min_wavelength_um() const {
  if (kind == SpectralLawKind::kTable && outside == TableOutside::kError) return nodes_um.front();
  return 0.0;
}

double SpectralLaw::max_wavelength_um() const {
  if (kind == SpectralLawKind::kTable && outside == TableOutside::kError) return nodes_um.back();
  return std::numeric_limits<double>::infinity();
}

}  // namespace brdf::phys
