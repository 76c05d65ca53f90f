// Lambertian and the microfacet family: eq 38 compositions and the named presets of
// Table 3.1 (seed sections 3.5-3.6), plus eq 75 and eq 138.
//
//     f_r = rho_s * P * sigma * D * F * G  +  rho_v * V  +  rho_d / pi        (eq 38)
//
// Every preset except Phong, the original Torrance-Sparrow ratio form and Sandford-Robertson
// is a Composition of the parts in lut/physics/microfacet.h evaluated by one class; those
// three have forms that are not products of parts and get their own classes.
//
// Conventions: see geometry.h (z = macro normal, phi_i = 0, forward scatter phi_s = 180 deg,
// n + i kappa with kappa >= 0, angles in radians). Horizon behaviour follows model.h: every
// surface term whose sigma (or 1/cos) factor diverges returns 0 on the horizon
// (cos < kHorizonCosine), and is finite just above it.
#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>

#include "lut/physics/constants.h"
#include "lut/physics/errors.h"
#include "lut/physics/fresnel.h"
#include "lut/physics/microfacet.h"
#include "lut/physics/model.h"

namespace brdf::phys {

namespace {

// eq 31 / eq 4: f = rho_d / pi.
class Lambertian final : public BrdfModel {
 public:
  Lambertian(const ModelInfo& info, double rho_d) : info_(info), rho_d_(rho_d) {}
  double eval(const ScatterGeometry&, double) const override { return rho_d_ / kPi; }
  const ModelInfo& info() const override { return info_; }
  double lobe_width_rad(double, double) const override { return 0.0; }

 private:
  const ModelInfo& info_;
  double rho_d_;
};

// ---------------------------------------------------------------------------------------
// The composition of eq 38
// ---------------------------------------------------------------------------------------

enum class Distribution {
  kBeckmann,               // eq 43, m
  kGaussian,               // eq 44, sigma_g
  kCosineLobe,             // eq 42, k
  kHyperCauchy,            // eq 45, s, q
  kTrowbridgeReitz,        // squared eq 48 normalized by eq 41, c
  kModifiedCauchy,         // eq 46 (unnormalized), B, s
  kBeckmannAnisotropic,    // eq 49, m_x, m_y
  kCosineLobeAnisotropic,  // eq 50, k_x, k_y
  kTorranceSparrow,        // exp(-c^2 theta_h^2) (unnormalized), c in 1/rad
};
enum class FresnelTerm { kNone, kExact, kSchlick, kSandfordRobertson };
enum class GeometryTerm { kNone, kCookTorrance, kTorranceSparrow, kBeardMaxwell };
enum class VolumetricTerm { kNone, kBeardMaxwell, kSandfordRobertson };
enum class Prefactor { kOne, kFour, kWardDuer, kAshikhminShirley };

struct Composition {
  Distribution distribution = Distribution::kBeckmann;
  FresnelTerm fresnel = FresnelTerm::kExact;
  GeometryTerm geometry = GeometryTerm::kCookTorrance;
  VolumetricTerm volumetric = VolumetricTerm::kNone;
  Prefactor prefactor = Prefactor::kOne;
  bool sigma = true;            // include eq 37
  bool diffuse_over_pi = true;  // rho_d / pi (false: "+ rho_d" in 1/sr, eq 74)
};

// Every parameter a composition may read; a model's table lists the ones it uses, the others
// stay 0 and are never read by its composition.
struct PartParams {
  double rho_s = 0, rho_v = 0, rho_d = 0;
  double m = 0, sigma_g = 0, k = 0, s = 0, q = 0, c = 0, B = 0;
  double m_x = 0, m_y = 0, k_x = 0, k_y = 0;
  double omega = 0, tau = 0, R0 = 0, b = 0;
};

double param_or_zero(const ResolvedSpec& r, const char* name) {
  auto it = r.params.find(name);
  return it == r.params.end() ? 0.0 : it->second;
}

PartParams read_part_params(const ResolvedSpec& r) {
  PartParams p;
  p.rho_s = param_or_zero(r, "rho_s");
  p.rho_v = param_or_zero(r, "rho_v");
  p.rho_d = param_or_zero(r, "rho_d");
  p.m = param_or_zero(r, "m");
  p.sigma_g = param_or_zero(r, "sigma_g");
  p.k = param_or_zero(r, "k");
  p.s = param_or_zero(r, "s");
  p.q = param_or_zero(r, "q");
  p.c = param_or_zero(r, "c");
  p.B = param_or_zero(r, "B");
  p.m_x = param_or_zero(r, "m_x");
  p.m_y = param_or_zero(r, "m_y");
  p.k_x = param_or_zero(r, "k_x");
  p.k_y = param_or_zero(r, "k_y");
  p.omega = param_or_zero(r, "omega");
  p.tau = param_or_zero(r, "tau");
  p.R0 = param_or_zero(r, "R0");
  p.b = param_or_zero(r, "b");
  return p;
}

// Half width (rad of theta_h) of a cosine-type lobe cos^k ~ exp(-k theta^2 / 2): 1/e at
// theta = sqrt(2/k); k + 2 keeps k = 0 finite.
double cosine_lobe_width(double k) { return std::sqrt(2.0 / (k + 2.0)); }

double clamp_width(double w) { return std::min(w, kPi / 2); }

class CompositeMicrofacet final : public BrdfModel {
 public:
  CompositeMicrofacet(const ModelInfo& info, Composition comp, PartParams p, RefractiveIndex index)
      : info_(info), comp_(comp), p_(p), index_(std::move(index)) {}

  double eval(const ScatterGeometry& g, double wavelength_um) const override {
    double f = comp_.diffuse_over_pi ? p_.rho_d / kPi : p_.rho_d;
    if (comp_.volumetric != VolumetricTerm::kNone && p_.rho_v != 0.0) f += p_.rho_v * V(g);
    if (p_.rho_s != 0.0) f += p_.rho_s * surface(g, wavelength_um);
    return f;
  }
  const ModelInfo& info() const override { return info_; }
  double lobe_width_rad(double, double) const override {
    switch (comp_.distribution) {
      case Distribution::kBeckmann: return clamp_width(p_.m);
      case Distribution::kGaussian: return clamp_width(p_.sigma_g * std::sqrt(2.0));
      case Distribution::kCosineLobe: return clamp_width(cosine_lobe_width(p_.k));
      case Distribution::kHyperCauchy:
        // half width at half maximum in tan(theta_h): s sqrt(2) sqrt(2^(1/q) - 1)
        return clamp_width(p_.s * std::sqrt(2.0 * std::expm1(std::log(2.0) / p_.q)));
      case Distribution::kTrowbridgeReitz:
        return clamp_width(p_.c * std::sqrt(std::sqrt(2.0) - 1.0));  // HWHM of the square
      case Distribution::kModifiedCauchy: return clamp_width(p_.s);
      case Distribution::kBeckmannAnisotropic: return clamp_width(std::min(p_.m_x, p_.m_y));
      case Distribution::kCosineLobeAnisotropic:
        return clamp_width(cosine_lobe_width(std::max(p_.k_x, p_.k_y)));
      case Distribution::kTorranceSparrow: return p_.c > 0.0 ? clamp_width(1.0 / p_.c) : kPi / 2;
    }
    return kPi / 2;
  }

 private:
  double surface(const ScatterGeometry& g, double wavelength_um) const {
    const double sg = sigma_and_geometry(g);
    if (sg == 0.0) return 0.0;
    const double P = prefactor(g);
    if (P == 0.0) return 0.0;
    const double Dv = D(g);
    if (Dv == 0.0) return 0.0;
    return P * sg * Dv * F(g, wavelength_um);
  }

  double D(const ScatterGeometry& g) const {
    const double ch = g.cos_theta_h, sh = g.sin_theta_h;
    switch (comp_.distribution) {
      case Distribution::kBeckmann: return beckmann_D(ch, sh, p_.m);
      case Distribution::kGaussian: return gaussian_D(ch, sh, p_.sigma_g);
      case Distribution::kCosineLobe: return cosine_lobe_D(ch, sh, p_.k);
      case Distribution::kHyperCauchy: return hyper_cauchy_D(ch, sh, p_.s, p_.q);
      case Distribution::kTrowbridgeReitz: return trowbridge_reitz_D(ch, sh, p_.c);
      case Distribution::kModifiedCauchy: return modified_cauchy_D(ch, sh, p_.B, p_.s);
      case Distribution::kBeckmannAnisotropic:
        return beckmann_anisotropic_D(ch, sh, g.phi_h_rad, p_.m_x, p_.m_y);
      case Distribution::kCosineLobeAnisotropic:
        return cosine_lobe_anisotropic_D(ch, sh, g.phi_h_rad, p_.k_x, p_.k_y);
      case Distribution::kTorranceSparrow:
        return torrance_sparrow_D_unnormalized(g.theta_h_rad, p_.c);
    }
    return 0.0;
  }

  double F(const ScatterGeometry& g, double wavelength_um) const {
    switch (comp_.fresnel) {
      case FresnelTerm::kNone: return 1.0;
      case FresnelTerm::kExact: return fresnel_unpolarized(g.cos_theta_d, index_.at(wavelength_um));
      case FresnelTerm::kSchlick: return fresnel_schlick(g.cos_theta_d, p_.R0);
      case FresnelTerm::kSandfordRobertson:
        return fresnel_sandford_robertson(g.cos_theta_d, p_.b,
                                          SandfordRobertsonNormalization::kEnergyConserving);
    }
    return 1.0;
  }

  // sigma * G (or G alone), with the horizon divergence of sigma cancelled analytically where
  // G vanishes there (G_c and G_T, which are the same function).
  double sigma_and_geometry(const ScatterGeometry& g) const {
    const double ci = g.cos_theta_i, cs = g.cos_theta_s;
    if (comp_.sigma) {
      switch (comp_.geometry) {
        case GeometryTerm::kNone: return cross_section_conversion(ci, cs);
        case GeometryTerm::kCookTorrance:
        case GeometryTerm::kTorranceSparrow: return sigma_times_cook_torrance_G(g);
        case GeometryTerm::kBeardMaxwell:
          return cross_section_conversion(ci, cs) *
                 beard_maxwell_G(g.theta_h_rad, g.theta_d_rad, p_.omega, p_.tau);
      }
      return 0.0;
    }
    switch (comp_.geometry) {
      case GeometryTerm::kNone: return 1.0;
      case GeometryTerm::kCookTorrance: return cook_torrance_G(g);
      case GeometryTerm::kTorranceSparrow: return torrance_sparrow_G(g);
      case GeometryTerm::kBeardMaxwell:
        return beard_maxwell_G(g.theta_h_rad, g.theta_d_rad, p_.omega, p_.tau);
    }
    return 0.0;
  }

  double prefactor(const ScatterGeometry& g) const {
    switch (comp_.prefactor) {
      case Prefactor::kOne: return 1.0;
      case Prefactor::kFour: return 4.0;
      case Prefactor::kWardDuer: return ward_duer_P(g.cos_theta_h);
      case Prefactor::kAshikhminShirley: return ashikhmin_shirley_P(g, p_.k);
    }
    return 1.0;
  }

  double V(const ScatterGeometry& g) const {
    switch (comp_.volumetric) {
      case VolumetricTerm::kNone: return 0.0;
      case VolumetricTerm::kBeardMaxwell: return beard_maxwell_V(g.cos_theta_i, g.cos_theta_s);
      case VolumetricTerm::kSandfordRobertson:
        return sandford_robertson_V(g.cos_theta_i, g.cos_theta_s, p_.b,
                                    SandfordRobertsonNormalization::kEnergyConserving);
    }
    return 0.0;
  }

  const ModelInfo& info_;
  Composition comp_;
  PartParams p_;
  RefractiveIndex index_;
};

// ---------------------------------------------------------------------------------------
// Forms that are not a product of parts
// ---------------------------------------------------------------------------------------

// eq 64 with the lobe around the mirror direction: the seed's (w_i . w_s)^k peaks at
// backscatter with this project's convention (both vectors point away from the surface).
class Phong final : public BrdfModel {
 public:
  Phong(const ModelInfo& info, double rho_s, double k, double rho_d)
      : info_(info), rho_s_(rho_s), k_(k), rho_d_(rho_d) {}
  double eval(const ScatterGeometry& g, double) const override {
    // 1 - mirror(w_i) . w_s = |mirror(w_i) - w_s|^2 / 2, exact near the peak where the dot
    // product itself carries no information beyond rounding.
    const Vec3 d = mirror_direction(g.wi) - g.ws;
    const double one_minus_cos = 0.5 * dot(d, d);
    double lobe;
    if (k_ == 0.0) {
      lobe = 1.0;  // uniform lobe; avoids 0 * log(0)
    } else if (one_minus_cos >= 1.0) {
      lobe = 0.0;  // clamp at 0: a negative base with non-integer k would be NaN
    } else {
      lobe = std::exp(k_ * std::log1p(-one_minus_cos));
    }
    // eq 64 (mirror-direction form)
    return rho_s_ * (k_ + 2.0) / (2.0 * kPi) * lobe + rho_d_ / kPi;
  }
  const ModelInfo& info() const override { return info_; }
  double lobe_width_rad(double, double) const override {
    // the lobe's angle from the mirror direction is about 2 theta_h
    return clamp_width(0.5 * cosine_lobe_width(k_));
  }

 private:
  const ModelInfo& info_;
  double rho_s_, k_, rho_d_;
};

// eqs 69-70, the original Torrance-Sparrow ratio form, scaled by B = f_r(w_i, w_i'):
//   f = B [rho_s exp(-c^2 theta_h^2) F(theta_d) (G_T / cos_s) cos_i + cos_i^2] /
//         [rho_s F(theta_i) + cos_i^2]
// (eq 69 multiplied through by cos_i). G_T / cos_s = 4 cos_i sigma G_T stays finite as
// theta_s -> 90 deg. Not reciprocal: the denominator depends on theta_i alone.
class TorranceSparrowOriginal final : public BrdfModel {
 public:
  TorranceSparrowOriginal(const ModelInfo& info, double rho_s, double c, double B,
                          RefractiveIndex index)
      : info_(info), rho_s_(rho_s), c_(c), B_(B), index_(std::move(index)) {}
  double eval(const ScatterGeometry& g, double wavelength_um) const override {
    const double ci = g.cos_theta_i;
    const std::complex<double> n = index_.at(wavelength_um);
    const double den = rho_s_ * fresnel_unpolarized(ci, n) + ci * ci;
    // rho_s = 0 at theta_i = 90 deg: the ratio is cos_i^2 / cos_i^2 -> 1.
    if (!(den > 0.0)) return B_;
    double surface = 0.0;
    const double sg = sigma_times_cook_torrance_G(g);  // = sigma G_T; 0 on the horizon
    if (rho_s_ != 0.0 && sg > 0.0) {
      surface = rho_s_ * torrance_sparrow_D_unnormalized(g.theta_h_rad, c_) *
                fresnel_unpolarized(g.cos_theta_d, n) * 4.0 * ci * ci * sg;
    }
    // eq 70 (divided through by cos_s)
    return B_ * (surface + ci * ci) / den;
  }
  const ModelInfo& info() const override { return info_; }
  double lobe_width_rad(double, double) const override {
    return c_ > 0.0 ? clamp_width(1.0 / c_) : kPi / 2;
  }

 private:
  const ModelInfo& info_;
  double rho_s_, c_, B_;
  RefractiveIndex index_;
};

// eq 73 (Sandford-Robertson):
//   f = P_s D(theta_h) + rho_v V_s,  P_s = N_e(theta_i) / (4 pi cos_s) [1 - (rho_v + eps0) F_s(theta_i)].
// normalization = "energy-conserving": D is the squared Trowbridge-Reitz form, which N_e
// (eq 63) normalizes exactly over the upper hemisphere of w_s, and 1/G_s makes the
// hemispherical mean of F_s 1, so that DHR = 1 - epsilon0 F_s(theta_i) (Kirchhoff).
// normalization = "as-printed": D = eq 48 and 1/G_s = eq 40 literally.
class SandfordRobertson final : public BrdfModel {
 public:
  SandfordRobertson(const ModelInfo& info, double rho_v, double epsilon0, double b, double c,
                    SandfordRobertsonNormalization norm)
      : info_(info), rho_v_(rho_v), epsilon0_(epsilon0), b_(b), c_(c), norm_(norm) {}
  double eval(const ScatterGeometry& g, double) const override {
    const double ci = g.cos_theta_i, cs = g.cos_theta_s;
    double f = rho_v_ * sandford_robertson_V(ci, cs, b_, norm_);
    const double P = sandford_robertson_P(ci, cs, c_, b_, rho_v_, epsilon0_, norm_);
    if (P != 0.0) {
      const double D =
          (norm_ == SandfordRobertsonNormalization::kEnergyConserving)
              ? trowbridge_reitz_squared_D_unnormalized(g.cos_theta_h, g.sin_theta_h, c_)
              : trowbridge_reitz_D_unnormalized(g.cos_theta_h, g.sin_theta_h, c_);
      // eq 73
      f += P * D;
    }
    return f;
  }
  const ModelInfo& info() const override { return info_; }
  double lobe_width_rad(double, double) const override {
    const bool squared = norm_ == SandfordRobertsonNormalization::kEnergyConserving;
    return clamp_width(squared ? c_ * std::sqrt(std::sqrt(2.0) - 1.0) : c_);
  }

 private:
  const ModelInfo& info_;
  double rho_v_, epsilon0_, b_, c_;
  SandfordRobertsonNormalization norm_;
};

// ---------------------------------------------------------------------------------------
// Parameter tables
// ---------------------------------------------------------------------------------------

// Smallest accepted lobe width (m, sigma_g, s, c, m_x, m_y): below 1e-6 the peaks exceed
// ~3e11 1/sr, far narrower than any diffraction-limited LWIR lobe, and no integrator here
// resolves them; the bound also keeps every distribution finite (see kHorizonCosine).
constexpr double kMinWidth = 1e-6;

ParamInfo reflectance(const char* name, double def, const char* what) {
  return {name, "1", def, 0.0, 1.0, false, false, what};
}
ParamInfo rho_s_param(double def) {
  return reflectance("rho_s", def, "surface (specular) reflectance scale");
}
ParamInfo rho_d_param(double def = 0.0) {
  return reflectance("rho_d", def, "diffuse reflectance, adds rho_d/pi");
}
ParamInfo rho_v_param(double def = 0.0) {
  return reflectance("rho_v", def, "directional volumetric reflectance scale");
}
ParamInfo slope_param(const char* name, double def, const char* what) {
  return {name, "1", def, kMinWidth, 10.0, false, false, what};
}
ParamInfo m_param(double def = 0.1) {
  return slope_param("m", def, "rms facet slope (Beckmann width)");
}
ParamInfo k_param(double def = 100.0) {
  return {"k", "1", def, 0.0, 1e12, false, false, "cosine-lobe exponent"};
}
ParamInfo s_hc_param(double def = 0.1) {
  return slope_param("s", def, "Hyper-Cauchy width (slope)");
}
ParamInfo q_param(double def = 2.0) {
  return {"q", "1", def, 1.0, 1e3, true, false, "Hyper-Cauchy shape (q = 1.5 is Cauchy)"};
}
ParamInfo c_tr_param(double def = 0.2) {
  return {"c", "1", def, kMinWidth, 1.0, false, true, "Trowbridge-Reitz ellipticity (lobe width)"};
}
ParamInfo n_param() {
  return {"n", "1", 1.5, 0.0, 1e3, true, false, "real part n of the index n + i kappa"};
}
ParamInfo kappa_param() {
  return {"kappa", "1", 0.0, 0.0, 1e3, false, false, "extinction coefficient kappa of n + i kappa"};
}
ParamInfo omega_param() {
  return {"omega", "rad", 0.5, 0.0, 1e6, true, false, "Beard-Maxwell shadowing width Omega"};
}
ParamInfo tau_param() {
  return {"tau", "rad", 0.5, 0.0, 1e6, true, false, "Beard-Maxwell shadowing decay tau"};
}
ParamInfo b_param() {
  return {"b", "1", 0.5, 0.0, 1.0, false, true, "Sandford-Robertson Fresnel parameter"};
}

const char* const kIndexNote =
    " F is the exact unpolarized Fresnel reflectance (eqs 19-22) at theta_d, with the index "
    "from nk_file at the evaluation wavelength, or the constant n + i kappa.";
const char* const kHorizonNote =
    " At exactly 90 deg (cos < 1e-30) the surface term, whose sigma diverges, is 0 (seed 3.4);"
    " just above the horizon it is finite.";

std::unique_ptr<BrdfModel> build_composite(const ResolvedSpec& r, Composition comp) {
  return std::make_unique<CompositeMicrofacet>(*r.info, comp, read_part_params(r), r.index);
}

ModelEntry composite_entry(ModelInfo info, Composition comp) {
  return {std::move(info), [comp](const ResolvedSpec& r) { return build_composite(r, comp); }};
}

// ---------------------------------------------------------------------------------------
// Options: one table each, its names in --help order and the part each name selects. The same
// table gives the option's choices (OptionInfo) and the part of a resolved option, so the two
// cannot disagree (resolve_spec admits only the listed names).
// ---------------------------------------------------------------------------------------

template <class Part>
struct Choice {
  const char* name;
  Part part;
};

enum class TorranceSparrowForm { kAlternate, kOriginal };

constexpr Choice<Distribution> kDistributionChoices[] = {
    {"beckmann", Distribution::kBeckmann},
    {"gaussian", Distribution::kGaussian},
    {"cosine-lobe", Distribution::kCosineLobe},
    {"hyper-cauchy", Distribution::kHyperCauchy},
    {"trowbridge-reitz", Distribution::kTrowbridgeReitz},
    {"modified-cauchy", Distribution::kModifiedCauchy},
    {"beckmann-anisotropic", Distribution::kBeckmannAnisotropic},
    {"cosine-lobe-anisotropic", Distribution::kCosineLobeAnisotropic}};
constexpr Choice<FresnelTerm> kFresnelChoices[] = {
    {"exact", FresnelTerm::kExact},
    {"schlick", FresnelTerm::kSchlick},
    {"sandford-robertson", FresnelTerm::kSandfordRobertson},
    {"none", FresnelTerm::kNone}};
constexpr Choice<GeometryTerm> kGeometryChoices[] = {
    {"cook-torrance", GeometryTerm::kCookTorrance},
    {"torrance-sparrow", GeometryTerm::kTorranceSparrow},
    {"beard-maxwell", GeometryTerm::kBeardMaxwell},
    {"none", GeometryTerm::kNone}};
constexpr Choice<VolumetricTerm> kVolumetricChoices[] = {
    {"beard-maxwell", VolumetricTerm::kBeardMaxwell},
    {"sandford-robertson", VolumetricTerm::kSandfordRobertson},
    {"none", VolumetricTerm::kNone}};
constexpr Choice<Prefactor> kPrefactorChoices[] = {
    {"1", Prefactor::kOne},
    {"4", Prefactor::kFour},
    {"ward-duer", Prefactor::kWardDuer},
    {"ashikhmin-shirley", Prefactor::kAshikhminShirley}};
constexpr Choice<bool> kSigmaChoices[] = {{"cross-section", true}, {"none", false}};
constexpr Choice<TorranceSparrowForm> kTorranceSparrowFormChoices[] = {
    {"alternate", TorranceSparrowForm::kAlternate}, {"original", TorranceSparrowForm::kOriginal}};
constexpr Choice<SandfordRobertsonNormalization> kSandfordRobertsonNormalizationChoices[] = {
    {"energy-conserving", SandfordRobertsonNormalization::kEnergyConserving},
    {"as-printed", SandfordRobertsonNormalization::kAsPrinted}};

// The option's description for ModelInfo: its choices are the table's names, the default is
// the table's first entry.
template <class Part, std::size_t N>
OptionInfo option_from(const char* name, const Choice<Part> (&table)[N], const char* what) {
  OptionInfo o{name, {}, table[0].name, what};
  for (const auto& c : table) o.choices.emplace_back(c.name);
  return o;
}

// The part a resolved option names. resolve_spec has already refused any other name, so a
// miss is a broken invariant of this file, not bad input.
template <class Part, std::size_t N>
Part chosen(const ResolvedSpec& r, const char* option, const Choice<Part> (&table)[N]) {
  const std::string& value = r.option(option);
  for (const auto& c : table)
    if (value == c.name) return c.part;
  throw std::logic_error(std::string("microfacet catalogue: option '") + option + "' = '" + value +
                         "' is not in its table");
}

// ---------------------------------------------------------------------------------------
// The catalogue: one function per model, in --help order
// ---------------------------------------------------------------------------------------

ModelEntry lambertian_entry() {
  ModelInfo lam;
  lam.name = "lambertian";
  lam.equation = "eq 31";
  lam.summary = "perfectly diffuse reflector, f = rho_d / pi";
  lam.params = {{"rho_d", "1", 0.5, 0.0, 1.0, false, false, "diffuse reflectance (DHR)"}};
  lam.energy_conserving = true;
  return {lam, [](const ResolvedSpec& r) -> std::unique_ptr<BrdfModel> {
            return std::make_unique<Lambertian>(*r.info, r.param("rho_d"));
          }};
}

ModelEntry phong_entry() {
  ModelInfo i;
  i.name = "phong";
  i.equation = "eq 64";
  i.summary = "Phong lobe around the mirror direction, rho_s (k+2)/(2 pi) cos^k + rho_d/pi";
  i.params = {rho_s_param(0.5), k_param(50.0), rho_d_param()};
  i.notes =
      "The seed writes (w_i . w_s)^k, which with this project's convention (both vectors "
      "point away from the surface) peaks at backscatter; Phong's lobe is around the mirror "
      "direction, so the base is mirror(w_i) . w_s = cos(angle from the specular direction), "
      "clamped at 0 (a negative base with non-integer k would be NaN). Not a microfacet model "
      "(no Fresnel, no facet distribution). DHR <= rho_s cos(theta_i) + rho_d.";
  return {i, [](const ResolvedSpec& r) -> std::unique_ptr<BrdfModel> {
            return std::make_unique<Phong>(*r.info, r.param("rho_s"), r.param("k"),
                                           r.param("rho_d"));
          }};
}

ModelEntry blinn_phong_entry() {
  ModelInfo i;
  i.name = "blinn-phong";
  i.equation = "eq 65";
  i.summary = "Blinn-Phong, rho_s D_c(theta_h) + rho_d/pi";
  i.params = {rho_s_param(0.1), k_param(50.0), rho_d_param()};
  i.notes = "D_c is the normalized cosine lobe of eq 42. No Fresnel, no sigma, no G.";
  Composition c;
  c.distribution = Distribution::kCosineLobe;
  c.fresnel = FresnelTerm::kNone;
  c.geometry = GeometryTerm::kNone;
  c.sigma = false;
  return composite_entry(i, c);
}

ModelEntry ashikhmin_shirley_entry() {
  ModelInfo i;
  i.name = "ashikhmin-shirley";
  i.equation = "eq 66";
  i.summary = "Ashikhmin-Shirley (isotropic), rho_s P_a D_c F + rho_d/pi";
  i.params = {rho_s_param(1.0), k_param(100.0), rho_d_param(), n_param(), kappa_param()};
  i.uses_index = true;
  i.notes = std::string(
                "P_a = (k+1)/(4(k+2)) / (cos theta_d max[cos theta_i, cos theta_s]) (eq 60), "
                "D_c eq 42 (the seed's shifted exponent). rho_d/pi is added when rho_d is "
                "given (default 0), as Ngan's study does. With both directions on the "
                "horizon the surface term is 0.") +
            kIndexNote;
  Composition c;
  c.distribution = Distribution::kCosineLobe;
  c.geometry = GeometryTerm::kNone;
  c.prefactor = Prefactor::kAshikhminShirley;
  c.sigma = false;
  return composite_entry(i, c);
}

ModelEntry priest_entry() {
  ModelInfo i;
  i.name = "priest";
  i.equation = "eq 67";
  i.summary = "Priest microfacet model, rho_s sigma D_g F";
  i.params = {rho_s_param(1.0),
              slope_param("sigma_g", 0.07, "Gaussian slope deviation (m = sigma_g sqrt 2)"),
              n_param(), kappa_param()};
  i.uses_index = true;
  i.notes = std::string(
                "No geometric attenuation and no diffuse term (eq 67; Table 3.1's rho_d = Y "
                "is not used). D_g is eq 44.") +
            kHorizonNote + kIndexNote;
  Composition c;
  c.distribution = Distribution::kGaussian;
  c.geometry = GeometryTerm::kNone;
  return composite_entry(i, c);
}

ModelEntry ward_duer_entry() {
  ModelInfo i;
  i.name = "ward-duer";
  i.equation = "eq 68";
  i.summary = "Ward-Duer (isotropic), rho_s sigma D_b cos^4(theta_h) + rho_d/pi";
  i.params = {rho_s_param(1.0), m_param(), rho_d_param()};
  i.notes = std::string(
                "The full Beckmann D_b with tan(theta_h) as eq 68 writes it; the pre-factor "
                "P_w = cos^4(theta_h) (eq 61) cancels its normalization, so the specular "
                "part is rho_s exp(-tan^2/m^2) / (4 pi m^2 cos_i cos_s). No Fresnel, no G.") +
            kHorizonNote;
  Composition c;
  c.distribution = Distribution::kBeckmann;
  c.fresnel = FresnelTerm::kNone;
  c.geometry = GeometryTerm::kNone;
  c.prefactor = Prefactor::kWardDuer;
  return composite_entry(i, c);
}

ModelEntry torrance_sparrow_entry() {
  ModelInfo i;
  i.name = "torrance-sparrow";
  i.equation = "eqs 69-71";
  i.summary = "Torrance-Sparrow, alternate form (eq 71) or original ratio form (eqs 69-70)";
  i.params = {
      rho_s_param(1.0),
      {"c", "1/rad", 10.0, 0.0, 1e6, false, false, "inverse lobe width of exp(-c^2 theta_h^2)"},
      rho_d_param(),
      {"B", "1/sr", 1.0, 0.0, 1e12, false, false, "BRDF in the mirror direction (form original)"},
      n_param(),
      kappa_param()};
  i.options = {option_from("form", kTorranceSparrowFormChoices,
                           "alternate: eq 71, rho_s sigma G_T exp(-c^2 theta_h^2) F + rho_d/pi; "
                           "original: eqs 69-70 scaled by B")};
  i.uses_index = true;
  i.reciprocal = false;
  i.notes = std::string(
                "form = alternate uses rho_s, c, rho_d; form = original uses rho_s, c, B "
                "(B = f_r(w_i, w_i'), so f = B exactly in the mirror direction). The original "
                "form is not reciprocal: its normalization rho_s F(theta_i) + cos^2 theta_i "
                "depends on theta_i alone, so f(w_i,w_s) != f(w_s,w_i) whenever theta_i != "
                "theta_s. G_T (eqs 52-55): eq 53's numerator is taken as sin^2 theta_p and "
                "eq 52's root as sqrt(1 - A^2), psi_p from the unfolded eq 54; printed, they "
                "give G_T = 2 - sqrt 2 at exact specular instead of 1. So corrected, G_T "
                "equals Blinn's G_c (eq 56) identically, and the alternate form is "
                "reciprocal.") +
            kHorizonNote + kIndexNote;
  return {i, [](const ResolvedSpec& r) -> std::unique_ptr<BrdfModel> {
            if (chosen(r, "form", kTorranceSparrowFormChoices) == TorranceSparrowForm::kOriginal)
              return std::make_unique<TorranceSparrowOriginal>(*r.info, r.param("rho_s"),
                                                               r.param("c"), r.param("B"), r.index);
            Composition c;
            c.distribution = Distribution::kTorranceSparrow;
            c.geometry = GeometryTerm::kTorranceSparrow;
            return build_composite(r, c);
          }};
}

ModelEntry cook_torrance_entry() {
  ModelInfo i;
  i.name = "cook-torrance";
  i.equation = "eq 72";
  i.summary = "Cook-Torrance, 4 rho_s sigma D_b F G_c + rho_d/pi";
  i.params = {rho_s_param(0.25), m_param(), rho_d_param(), n_param(), kappa_param()};
  i.uses_index = true;
  i.notes = std::string(
                "Eq 72 with its factor 4 (P = 4): for a narrow lobe the specular DHR is about "
                "4 rho_s F(theta_i), hence the default rho_s = 0.25. D_b eq 43, G_c eq 56; "
                "sigma G_c is evaluated in closed form near the horizon.") +
            kHorizonNote + kIndexNote;
  Composition c;
  c.prefactor = Prefactor::kFour;
  return composite_entry(i, c);
}

ModelEntry cook_torrance_hyper_cauchy_entry() {
  ModelInfo i;
  i.name = "cook-torrance-hyper-cauchy";
  i.equation = "eq 138";
  i.summary = "Cook-Torrance with the Hyper-Cauchy distribution, rho_s D_h G_c sigma F + rho_d/pi";
  i.params = {rho_s_param(1.0), s_hc_param(), q_param(), rho_d_param(), n_param(), kappa_param()};
  i.uses_index = true;
  i.notes = std::string(
                "Eq 138 as printed: no factor 4 (rho_s absorbs constant factors). D_h eq 45 "
                "(normalized for q > 1).") +
            kHorizonNote + kIndexNote;
  Composition c;
  c.distribution = Distribution::kHyperCauchy;
  return composite_entry(i, c);
}

ModelEntry wellems_entry() {
  ModelInfo i;
  i.name = "wellems";
  i.equation = "Table 3.1 (eq 45)";
  i.summary = "Wellems, rho_s sigma D_h F G_T + rho_d/pi";
  i.params = {rho_s_param(1.0), s_hc_param(), q_param(), rho_d_param(), n_param(), kappa_param()};
  i.uses_index = true;
  i.notes = std::string(
                "Table 3.1's composition: P = 1, Hyper-Cauchy D_h, Torrance-Sparrow G_T, "
                "sigma, F, rho_d/pi. G_T (corrected eqs 52-55, see torrance-sparrow) equals "
                "G_c identically, so this model has the values of "
                "cook-torrance-hyper-cauchy.") +
            kHorizonNote + kIndexNote;
  Composition c;
  c.distribution = Distribution::kHyperCauchy;
  c.geometry = GeometryTerm::kTorranceSparrow;
  return composite_entry(i, c);
}

ModelEntry beard_maxwell_entry() {
  ModelInfo i;
  i.name = "beard-maxwell";
  i.equation = "eq 74";
  i.summary = "modified Beard-Maxwell, rho_s sigma D_bm G_bm F + rho_v V_bm + rho_d";
  i.params = {
      rho_s_param(1.0),
      {"B", "1/sr", 0.1141, 0.0, 1e6, false, false, "modified Cauchy amplitude (eq 46)"},
      slope_param("s", 0.2051, "modified Cauchy width (slope)"),
      omega_param(),
      tau_param(),
      rho_v_param(),
      {"rho_d", "1/sr", 0.0, 0.0, 1.0 / kPi, false, false, "diffuse term, added as is (eq 74)"},
      n_param(),
      kappa_param()};
  i.uses_index = true;
  i.notes = std::string(
                "Eq 74 as printed: '+ rho_d' with rho_d in 1/sr (NEF's parameterization; "
                "range [0, 1/pi] keeps its DHR <= 1), sigma(theta_i, theta_s), F(theta_d) "
                "not divided by F(0), G_bm eq 57 with theta_h, theta_d, Omega, tau in "
                "radians, V_bm = 2/(cos_i + cos_s) (eq 58; 0 with both directions on the "
                "horizon, where it diverges). D_bm,u is unnormalized; only the product "
                "rho_s B enters (a fit should fix one of them). Defaults B, s from Table 3.2 "
                "(0886UUUPNT, 3.39 um); Omega, tau illustrative.") +
            kHorizonNote + kIndexNote;
  Composition c;
  c.distribution = Distribution::kModifiedCauchy;
  c.geometry = GeometryTerm::kBeardMaxwell;
  c.volumetric = VolumetricTerm::kBeardMaxwell;
  c.diffuse_over_pi = false;
  return composite_entry(i, c);
}

ModelEntry sandford_robertson_entry() {
  ModelInfo i;
  i.name = "sandford-robertson";
  i.equation = "eq 73";
  i.summary = "Sandford-Robertson, P_s D_e + rho_v V_s (Kirchhoff-normalized)";
  i.params = {rho_v_param(0.1), reflectance("epsilon0", 0.5, "emittance parameter epsilon_0"),
              b_param(), c_tr_param()};
  i.options = {option_from("normalization", kSandfordRobertsonNormalizationChoices,
                           "energy-conserving: squared Trowbridge-Reitz D and 1/G_s with the "
                           "hemispherical mean of F_s = 1, so DHR = 1 - epsilon0 F_s(theta_i); "
                           "as-printed: eq 48 and eq 40 literally")};
  i.reciprocal = false;
  i.energy_conserving = true;
  i.notes =
      "As printed, eq 63's N_e normalizes the squared Trowbridge-Reitz form "
      "1/(c^2 cos^2 + sin^2)^2 (exactly: checked to 1e-10), not eq 48, and eq 40's 1/G_s "
      "lacks a factor (1+b), so the literal DHR falls short of 1 - epsilon0 F_s(theta_i). "
      "The default normalization fixes both. Constraints (Conant): rho_v + epsilon0 <= G_s "
      "(checked; it keeps the Kirchhoff bracket >= 0). c = 0 (a mirror) is excluded: "
      "c >= 1e-6. Not reciprocal (N_e and the bracket depend on theta_i). At theta_s = 90 deg "
      "the surface term, which carries 1/cos theta_s, is 0.";
  return {i, [](const ResolvedSpec& r) -> std::unique_ptr<BrdfModel> {
            const auto norm = chosen(r, "normalization", kSandfordRobertsonNormalizationChoices);
            const double rho_v = r.param("rho_v"), eps0 = r.param("epsilon0");
            const double b = r.param("b");
            const double Gs = 1.0 / sandford_robertson_inv_Gs(b, norm);
            if (rho_v + eps0 > Gs) {
              throw InputError("model 'sandford-robertson': parameters rho_v + epsilon0 = " +
                               std::to_string(rho_v + eps0) + " exceed G_s(b = " +
                               std::to_string(b) + ") = " + std::to_string(Gs) +
                               " (required: 0 <= epsilon0 <= G_s and rho_v <= G_s - epsilon0, "
                               "so that the surface term stays >= 0)");
            }
            return std::make_unique<SandfordRobertson>(*r.info, rho_v, eps0, b, r.param("c"), norm);
          }};
}

ModelEntry cook_torrance_volumetric_entry() {
  ModelInfo i;
  i.name = "cook-torrance-volumetric";
  i.equation = "eq 75";
  i.summary =
      "Cook-Torrance with Beard-Maxwell volumetric term, "
      "rho_s sigma D_b F G_c + 2 rho_v/(cos_i + cos_s) + rho_d/pi";
  i.params = {rho_s_param(1.0), m_param(), rho_v_param(), rho_d_param(), n_param(), kappa_param()};
  i.uses_index = true;
  i.notes = std::string("Eq 75 as printed (no factor 4).") + kHorizonNote + kIndexNote;
  Composition c;
  c.volumetric = VolumetricTerm::kBeardMaxwell;
  return composite_entry(i, c);
}

ModelEntry microfacet_entry() {
  ModelInfo i;
  i.name = "microfacet";
  i.equation = "eq 38";
  i.summary = "free composition rho_s P sigma D F G + rho_v V + rho_d/pi (defaults: eq 75)";
  i.params = {rho_s_param(1.0),
              rho_v_param(),
              rho_d_param(),
              m_param(),
              slope_param("sigma_g", 0.07, "Gaussian slope deviation (m = sigma_g sqrt 2)"),
              k_param(),
              s_hc_param(),
              q_param(),
              c_tr_param(),
              {"B", "1/sr", 1.0, 0.0, 1e6, false, false, "modified Cauchy amplitude (eq 46)"},
              slope_param("m_x", 0.1, "anisotropic Beckmann slope along phi_h = 0"),
              slope_param("m_y", 0.1, "anisotropic Beckmann slope along phi_h = 90 deg"),
              {"k_x", "1", 100.0, 0.0, 1e12, false, false,
               "anisotropic cosine-lobe exponent along phi_h = 0"},
              {"k_y", "1", 100.0, 0.0, 1e12, false, false,
               "anisotropic cosine-lobe exponent along phi_h = 90 deg"},
              omega_param(),
              tau_param(),
              reflectance("R0", 0.04, "Schlick reflectance at normal incidence"),
              b_param(),
              n_param(),
              kappa_param()};
  i.options = {
      option_from("distribution", kDistributionChoices,
                  "D: eq 43 (m), 44 (sigma_g), 42 (k), 45 (s, q), squared eq 48 normalized (c), "
                  "46 unnormalized (B, s), 49 (m_x, m_y), 50 (k_x, k_y)"),
      option_from("fresnel", kFresnelChoices,
                  "F(theta_d): eqs 19-22 (n, kappa), 39 (R0), 40 energy-conserving (b), or 1"),
      option_from("geometry", kGeometryChoices, "G: eq 56, eqs 52-55, eq 57 (omega, tau), or 1"),
      option_from("volumetric", kVolumetricChoices,
                  "V: eq 58, eq 59 energy-conserving (b), or none"),
      option_from("prefactor", kPrefactorChoices,
                  "P: 1, 4 (eq 72), cos^4 theta_h (eq 61), or eq 60 (k)"),
      option_from("sigma", kSigmaChoices, "include sigma = 1/(4 cos_i cos_s) (eq 37) or not")};
  i.uses_index = true;
  i.notes = std::string(
                "The defaults reproduce eq 75 (cook-torrance-volumetric). Only the parameters "
                "of the chosen parts are read; the others are ignored. Anisotropic "
                "distributions measure phi_h in the surface frame (x = the material's first "
                "principal direction). Sandford-Robertson F and V use the energy-conserving "
                "1/G_s. Distributions other than modified-cauchy are normalized (eq 41).") +
            kHorizonNote + kIndexNote;
  return {i, [](const ResolvedSpec& r) -> std::unique_ptr<BrdfModel> {
            Composition c;
            c.distribution = chosen(r, "distribution", kDistributionChoices);
            c.fresnel = chosen(r, "fresnel", kFresnelChoices);
            c.geometry = chosen(r, "geometry", kGeometryChoices);
            c.volumetric = chosen(r, "volumetric", kVolumetricChoices);
            c.prefactor = chosen(r, "prefactor", kPrefactorChoices);
            c.sigma = chosen(r, "sigma", kSigmaChoices);
            return build_composite(r, c);
          }};
}

}  // namespace

std::vector<ModelEntry> lambertian_and_microfacet_entries() {
  return {lambertian_entry(),
          phong_entry(),
          blinn_phong_entry(),
          ashikhmin_shirley_entry(),
          priest_entry(),
          ward_duer_entry(),
          torrance_sparrow_entry(),
          cook_torrance_entry(),
          cook_torrance_hyper_cauchy_entry(),
          wellems_entry(),
          beard_maxwell_entry(),
          sandford_robertson_entry(),
          cook_torrance_volumetric_entry(),
          microfacet_entry()};
}

}  // namespace brdf::phys
