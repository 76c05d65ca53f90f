#pragma once
// Band integrals of a spectral atmosphere file (atmosphere_csv.h; docs/atmosphere.md).
//
// A band b has the normalized response R_b(lambda) = r_b(lambda) / int r_b, r_b the truncated
// Gaussian of phys::band_response (+-3 FWHM, in wavelength). Every band quantity is
//   X_b = int R_b(lambda) x(lambda) d lambda,
// with x built from the file's piecewise-linear columns converted to per-um values
// (atmosphere_csv.h) and, where needed, Planck's curve.
//
// Quadrature (error bound, DECISION): the integral is taken in the file's own axis, segment by
// segment between consecutive samples, each segment cut at the band's +-3 FWHM ends and into
// pieces no wider than sigma / 3 in wavelength (sigma = FWHM / (2 sqrt(2 ln 2))), with a
// 6-point Gauss-Legendre rule on each piece. Inside a piece the integrand is a polynomial of
// degree <= 2 in x (products of two linear columns) times R, the Jacobian |d lambda / d x| and
// Planck's curve, all smooth. The rule's remainder is h^13 (6!)^4 / (13 (12!)^3) g^(12); with
// |d^k R / d lambda^k| <= 1.09 sqrt(k!) / sigma^k (Cramer's bound on Hermite functions) and
// h <= sigma / 3 it is below 5e-17 of max|x| per unit of int R: far below double rounding of a
// band sum. tests/atmosphere checks it against a trapezoid at ten times the file's resolution.
// The weights are normalized by the same rule's integral of R, so a flat spectrum comes back
// exactly (as phys::band_radiance does).
#include <cstddef>
#include <string>
#include <vector>

#include "lut/io/atmosphere_csv.h"
#include "lut/physics/radiometry.h"

namespace brdf::io {

// One band's quadrature nodes over one file, with the file's columns (per um) at each node.
struct BandQuadrature {
  phys::SpectralBand band;
  std::vector<double> lambda_um;             // node wavelengths
  std::vector<double> weight;                // R_b(lambda) |d lambda/dx| w_k / int R_b: sums to 1
  std::vector<double> tau, path, down, sun;  // per-um values at the nodes (sun: empty if absent)

  // int R_b path, int R_b tau L_down: the path and downwelling terms.
  double path_radiance() const;
  double tau_downwelling() const;
  // int R_b tau E_sun, E_sun from the file's column, or Omega_sun L_B(lambda, T_sun) when the
  // file has none (the direct beam then unattenuated by the sun's own path: see docs).
  double tau_solar(double T_sun_K) const;
  // int R_b tau L_B(lambda, T): the atmosphere-weighted band Planck B~_b(T), and its
  // derivative in T.
  double tau_planck(double T_K) const;
  double tau_planck_dT(double T_K) const;
  // Its inverse: the T with B~_b(T) = L (W m^-2 sr^-1 um^-1). B~_b is increasing in T when the
  // band transmits anywhere; NaN for a negative or NaN L, 0 for L = 0, +inf for +inf.
  // Safeguarded Newton on ln B~_b (as phys::band_brightness_temperature), to 1e-10 K.
  double tau_planck_temperature(double L) const;
  // int R_b tau (plain band average of the transmission), and the same for the others: what a
  // band-averaged atmosphere (one value per band, no weighting) would give.
  double mean_tau() const;
  double mean_down() const;
  double mean_sun(double T_sun_K) const;
};

// Throws phys::InputError when the file does not cover the band's response (+-3 FWHM), naming
// the file, the band (index from 0, centre, FWHM) and both ranges.
BandQuadrature band_quadrature(const AtmosphereSpectrum& spectrum, const phys::SpectralBand& band,
                               std::size_t band_index);

// The per-band constants a one-value-per-band model (the current tables) takes from a file,
// chosen so that the path, downwelling and solar terms are exact for any line structure:
//   L_path,b = int R path,  tau_b (below),  L_down,b = int R tau L_down / tau_b,
//   E_sun,b = int R tau E_sun / tau_b,
// so tau_b L_down,b and tau_b E_sun,b are the exact integrals. The emission term
// tau_b L_band(T) cannot equal int R tau L_B(T) at every T; tau_b is the constant that
// minimizes the worst brightness-temperature error of the emission over [T_lo, T_hi]
// (minimax, DECISION): what remains is `emission_error_K`, the share only a per-band
// B~_b(T) table removes. (It does not depend on the emissivity: forward and inverse both scale
// the emission by eps.)
struct BandAtmosphere {
  double tau = 1, path = 0, down = 0, sun = 0;
  double tau_planck_mid = 1;    // the Planck-weighted transmission at the range's mid T
  double emission_error_K = 0;  // worst |T_recovered - T| of the emission alone, [T_lo, T_hi]
};
BandAtmosphere band_atmosphere(const BandQuadrature& q, double T_lo_K, double T_hi_K,
                               double T_sun_K);

// Worst |T_recovered - T| over [T_lo, T_hi] (temperatures on a 33-node grid) when the emission
// int R tau L_B(T) is inverted with the constant tau_b.
double emission_error_K(const BandQuadrature& q, double tau_b, double T_lo_K, double T_hi_K);

}  // namespace brdf::io
