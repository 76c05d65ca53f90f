#pragma once
// Complex refractive index n + i*kappa of a material as a function of vacuum wavelength.
//
// Convention: n~ = n + i*kappa with kappa >= 0 for an absorbing medium (time dependence
// exp(-i*omega*t)). Air/vacuum on the incident side (n_i = 1), as the seed assumes.
//
// Either a constant, or data read from a refractiveindex.info YAML file (lut/io/nk_yaml.h):
// tabulated n/k (linear interpolation in wavelength, as the database's own tools do) or a
// dispersion formula 1..9 for n with an optional tabulated k. Outside the data's wavelength
// range at() throws InputError naming the source and its range: no extrapolation.
#include <complex>
#include <string>
#include <vector>

namespace brdf::phys {

struct TabulatedColumn {
  std::vector<double> wavelength_um;  // non-decreasing (repeated wavelengths allowed)
  std::vector<double> value;
};

struct DispersionFormula {
  int type = 0;                      // 1..9, refractiveindex.info numbering
  std::vector<double> coefficients;  // C1, C2, ... (missing trailing ones count as 0)
  double min_wavelength_um = 0, max_wavelength_um = 0;
};

class RefractiveIndex {
 public:
  // A wavelength-independent index.
  static RefractiveIndex constant(double n, double kappa);
  // From parsed data. `source` names the file for error messages. Either n_formula.type != 0
  // or n_table is non-empty; k_table may be empty (kappa = 0, a transparent dielectric).
  static RefractiveIndex from_data(std::string source, TabulatedColumn n_table,
                                   DispersionFormula n_formula, TabulatedColumn k_table);

  std::complex<double> at(double wavelength_um) const;
  double n(double wavelength_um) const { return at(wavelength_um).real(); }
  double kappa(double wavelength_um) const { return at(wavelength_um).imag(); }

  bool is_constant() const { return constant_; }
  // Wavelength range where at() is defined (whole positive axis for a constant).
  double min_wavelength_um() const;
  double max_wavelength_um() const;
  const std::string& source() const { return source_; }

 private:
  bool constant_ = true;
  std::complex<double> value_{1.0, 0.0};
  std::string source_;
  TabulatedColumn n_table_, k_table_;
  DispersionFormula n_formula_;
};

// Evaluate refractiveindex.info dispersion formula `f` (n only) at wavelength_um.
double evaluate_dispersion_formula(const DispersionFormula& f, double wavelength_um);

}  // namespace brdf::phys
