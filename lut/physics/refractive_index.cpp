#include "lut/physics/refractive_index.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "lut/physics/errors.h"

namespace brdf::phys {

namespace {

double coeff(const DispersionFormula& f, int i) {  // C_i, 1-based; missing ones are 0
  return (i >= 1 && static_cast<size_t>(i) <= f.coefficients.size()) ? f.coefficients[i - 1] : 0.0;
}

// Linear interpolation in wavelength; repeated wavelengths take the later row.
double interpolate(const TabulatedColumn& t, double wl) {
  const auto& x = t.wavelength_um;
  if (x.size() == 1) return t.value[0];
  auto it = std::upper_bound(x.begin(), x.end(), wl);
  size_t hi = static_cast<size_t>(it - x.begin());
  if (hi == 0) hi = 1;
  if (hi >= x.size()) hi = x.size() - 1;
  const size_t lo = hi - 1;
  const double dx = x[hi] - x[lo];
  if (dx <= 0.0) return t.value[hi];
  const double u = (wl - x[lo]) / dx;
  return t.value[lo] + u * (t.value[hi] - t.value[lo]);
}

std::string range_message(const std::string& source, double wl, double lo, double hi) {
  std::ostringstream os;
  os << source << ": wavelength " << wl << " um is outside the data range [" << lo << ", " << hi
     << "] um (no extrapolation)";
  return os.str();
}

}  // namespace

double evaluate_dispersion_formula(const DispersionFormula& f, double wl) {
  const double l2 = wl * wl;
  auto C = [&](int i) { return coeff(f, i); };
  switch (f.type) {
    case 1: {  // Sellmeier: n^2 - 1 = C1 + sum C_i l^2 / (l^2 - C_{i+1}^2)
      double s = C(1);
      for (int i = 2; i <= 16; i += 2) s += C(i) * l2 / (l2 - C(i + 1) * C(i + 1));
      return std::sqrt(1.0 + s);
    }
    case 2: {  // Sellmeier-2: n^2 - 1 = C1 + sum C_i l^2 / (l^2 - C_{i+1})
      double s = C(1);
      for (int i = 2; i <= 16; i += 2) s += C(i) * l2 / (l2 - C(i + 1));
      return std::sqrt(1.0 + s);
    }
    case 3: {  // Polynomial: n^2 = C1 + sum C_i l^C_{i+1}
      double s = C(1);
      for (int i = 2; i <= 16; i += 2) s += C(i) * std::pow(wl, C(i + 1));
      return std::sqrt(s);
    }
    case 4: {  // RefractiveIndex.INFO
      double s = C(1) + C(2) * std::pow(wl, C(3)) / (l2 - std::pow(C(4), C(5))) +
                 C(6) * std::pow(wl, C(7)) / (l2 - std::pow(C(8), C(9)));
      for (int i = 10; i <= 16; i += 2) s += C(i) * std::pow(wl, C(i + 1));
      return std::sqrt(s);
    }
    case 5: {  // Cauchy: n = C1 + sum C_i l^C_{i+1}
      double n = C(1);
      for (int i = 2; i <= 10; i += 2) n += C(i) * std::pow(wl, C(i + 1));
      return n;
    }
    case 6: {  // Gases: n - 1 = C1 + sum C_i / (C_{i+1} - l^-2)
      double s = C(1);
      for (int i = 2; i <= 10; i += 2) s += C(i) / (C(i + 1) - 1.0 / l2);
      return 1.0 + s;
    }
    case 7: {  // Herzberger
      const double L = 1.0 / (l2 - 0.028);
      return C(1) + C(2) * L + C(3) * L * L + C(4) * l2 + C(5) * l2 * l2 + C(6) * l2 * l2 * l2;
    }
    case 8: {  // Retro: (n^2-1)/(n^2+2) = C1 + C2 l^2/(l^2 - C3) + C4 l^2
      const double r = C(1) + C(2) * l2 / (l2 - C(3)) + C(4) * l2;
      return std::sqrt((1.0 + 2.0 * r) / (1.0 - r));
    }
    case 9: {  // Exotic
      const double d = wl - C(5);
      return std::sqrt(C(1) + C(2) / (l2 - C(3)) + C(4) * d / (d * d + C(6)));
    }
    default: throw InputError("unsupported dispersion formula type " + std::to_string(f.type));
  }
}

RefractiveIndex RefractiveIndex::constant(double n, double kappa) {
  RefractiveIndex r;
  r.constant_ = true;
  r.value_ = {n, kappa};
  r.source_ = "constant index";
  return r;
}

RefractiveIndex RefractiveIndex::from_data(std::string source, TabulatedColumn n_table,
                                           DispersionFormula n_formula, TabulatedColumn k_table) {
  if (n_formula.type == 0 && n_table.wavelength_um.empty())
    throw InputError(source + ": no n data (neither a tabulated n column nor a formula)");
  RefractiveIndex r;
  r.constant_ = false;
  r.source_ = std::move(source);
  r.n_table_ = std::move(n_table);
  r.k_table_ = std::move(k_table);
  r.n_formula_ = std::move(n_formula);
  return r;
}

double RefractiveIndex::min_wavelength_um() const {
  if (constant_) return 0.0;
  double lo = n_formula_.type != 0 ? n_formula_.min_wavelength_um : n_table_.wavelength_um.front();
  if (!k_table_.wavelength_um.empty()) lo = std::max(lo, k_table_.wavelength_um.front());
  return lo;
}

double RefractiveIndex::max_wavelength_um() const {
  if (constant_) return std::numeric_limits<double>::infinity();
  double hi = n_formula_.type != 0 ? n_formula_.max_wavelength_um : n_table_.wavelength_um.back();
  if (!k_table_.wavelength_um.empty()) hi = std::min(hi, k_table_.wavelength_um.back());
  return hi;
}

std::complex<double> RefractiveIndex::at(double wl) const {
  if (constant_) return value_;
  if (!(wl > 0.0) || std::isnan(wl))
    throw InputError(source_ + ": wavelength must be a positive number of um");
  const double lo = min_wavelength_um(), hi = max_wavelength_um();
  if (wl < lo || wl > hi) throw InputError(range_message(source_, wl, lo, hi));
  const double n = n_formula_.type != 0 ? evaluate_dispersion_formula(n_formula_, wl)
                                        : interpolate(n_table_, wl);
  // A dispersion formula can have poles or n^2 < 0 inside a badly chosen range: refuse a
  // non-physical n here rather than pass NaN on to the Fresnel code.
  if (!(std::isfinite(n) && n > 0.0)) {
    std::ostringstream os;
    os << source_ << ": dispersion formula gives no real positive n at " << wl << " um";
    throw InputError(os.str());
  }
  const double k = k_table_.wavelength_um.empty() ? 0.0 : interpolate(k_table_, wl);
  return {n, std::max(0.0, k)};
}

}  // namespace brdf::phys
