// Scalar wave optics models (MBK, eqs 113, 141, 142, 158-160) and the Q-based eq 156.
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <mutex>
#include <utility>

#include "lut/physics/constants.h"
#include "lut/physics/model.h"
#include "lut/physics/wave_optics.h"

namespace brdf::phys {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// The MBK family: the full series (eq 113) and its polished (eq 141) and very rough (eq 142)
// limits, each f = K x ASF x Q/2 (wave_optics.h).
class MbkModel final : public BrdfModel {
 public:
  MbkModel(const ModelInfo& info, MbkForm form, MbkSurface surface, RefractiveIndex index,
           bool renormalize)
      : info_(info),
        form_(form),
        surface_(surface),
        index_(std::move(index)),
        renormalize_(renormalize) {}

  double eval(const ScatterGeometry& g, double wavelength_um) const override {
    const std::complex<double> n = index_.at(wavelength_um);
    const double K = renormalize_ ? renormalization(wavelength_um, g) : 1.0;
    switch (form_) {
      case MbkForm::kPolished: return mbk_polished_brdf(surface_, wavelength_um, n, K, g);
      case MbkForm::kVeryRough: return mbk_very_rough_brdf(surface_, n, K, g);
      case MbkForm::kSeries:
      default: return mbk_brdf(surface_, wavelength_um, n, K, g);
    }
  }

  const ModelInfo& info() const override { return info_; }

  double lobe_width_rad(double wavelength_um, double theta_i_rad) const override {
    return mbk_lobe_width_rad(form_, surface_, wavelength_um, theta_i_rad);
  }

 private:
  // K depends on (lambda, theta_i) only and costs an adaptive quadrature (up to a few ms for
  // g0 ~ 1e3 with a lobe that reaches the rim); it is memoized. The cache is an implementation
  // detail: eval() stays pure and re-entrant (the map is guarded by a mutex and bounded).
  double renormalization(double wavelength_um, const ScatterGeometry& g) const {
    const double theta_i = std::atan2(g.sin_theta_i, g.cos_theta_i);
    const std::pair<double, double> key{wavelength_um, theta_i};
    {
      std::lock_guard<std::mutex> lock(mutex_);
      auto it = cache_.find(key);
      if (it != cache_.end()) return it->second;
    }
    const double K = mbk_renormalization_K(form_, surface_, wavelength_um, theta_i);
    std::lock_guard<std::mutex> lock(mutex_);
    constexpr std::size_t kMaxCacheEntries = 1u << 16;
    if (cache_.size() >= kMaxCacheEntries) cache_.clear();
    cache_.emplace(key, K);
    return K;
  }

  const ModelInfo& info_;
  MbkForm form_;
  MbkSurface surface_;
  RefractiveIndex index_;
  bool renormalize_;
  mutable std::mutex mutex_;
  mutable std::map<std::pair<double, double>, double> cache_;
};

// eq 156: Cook-Torrance with Q/2 in place of F sigma G and without the cos^4 normalization.
class CookTorranceQModel final : public BrdfModel {
 public:
  CookTorranceQModel(const ModelInfo& info, double rho_s, double m, RefractiveIndex index)
      : info_(info), rho_s_(rho_s), m_(m), index_(std::move(index)) {}

  double eval(const ScatterGeometry& g, double wavelength_um) const override {
    return cook_torrance_q_brdf(rho_s_, m_, index_.at(wavelength_um), g);
  }

  const ModelInfo& info() const override { return info_; }

  // exp(-tan^2 / m^2) has a Gaussian width m / sqrt(2) in tan(theta_h).
  double lobe_width_rad(double, double) const override { return std::atan(m_ / std::sqrt(2.0)); }

 private:
  const ModelInfo& info_;
  double rho_s_, m_;
  RefractiveIndex index_;
};

// Index parameters shared by every model here (default: Ni at 3.39 um, the seed's Figure 71).
std::vector<ParamInfo> index_params() {
  return {{"n", "1", 4.0605, 0.0, kInf, true, false, "real part of the complex refractive index"},
          {"kappa", "1", 12.497, 0.0, kInf, false, false,
           "imaginary part of the refractive index (extinction coefficient, >= 0)"}};
}

const char* kHalvingNote =
    "BRDF = K x ASF x Q/2: the seed defines the ASF (eq 113) to equal the BRDF when F = 1 and "
    "Q -> 2F at specular, so energy conservation demands Q/2; the printed eqs 141, 142 and "
    "158-160 multiply by Q and are therefore halved here. ";

const char* kRenormalizationNote =
    "K (eq 114, renormalize = true) is computed numerically per (wavelength, theta_i): the ASF "
    "is made shift-invariant in direction cosines (g frozen at its specular value "
    "g0 = (4 pi sigma_s cos theta_i / lambda)^2, lobe centred on the specular point), its "
    "whole-plane integral is analytic and K divides it by the part inside the unit circle. "
    "Directions outside the unit circle are evanescent (no energy, never evaluated); their share "
    "is redistributed proportionally over the real directions. K depends on theta_i only, so "
    "the model is reciprocal only with renormalize = false. renormalize = false sets K = 1. "
    "Energy: because g of eq 110 varies across the lobe while K freezes it at g0, the diffuse "
    "DHR can exceed 1 for rough surfaces at large incidence (e.g. 1.17 for sigma_s = 4.29 um, "
    "l_c = 40 um, 8 um, n = 4 + 10i, theta_i = 75 deg); no energy-conservation promise is made. ";

OptionInfo renormalize_flag() {
  return {"renormalize",
          {"true", "false"},
          "true",
          "apply the energy renormalization K of eq 114 (false: K = 1)"};
}

std::vector<ParamInfo> surface_params(double sigma_default, double sigma_min, bool sigma_min_excl,
                                      double lc_default) {
  return {{"sigma_s_um", "um", sigma_default, sigma_min, 100.0, sigma_min_excl, false,
           "rms surface height sigma_s (Gaussian height statistics)"},
          {"lc_um", "um", lc_default, 0.0, 1e4, true, false,
           "correlation length l_c (Gaussian autocovariance)"}};
}

ModelEntry mbk_entry(const std::string& name, MbkForm form, ModelInfo info) {
  info.name = name;
  info.uses_index = true;
  info.reciprocal = false;  // K(theta_i); reciprocal with renormalize = false
  info.flags = {renormalize_flag()};
  return {info, [form](const ResolvedSpec& r) -> std::unique_ptr<BrdfModel> {
            return std::make_unique<MbkModel>(*r.info, form,
                                              MbkSurface{r.param("sigma_s_um"), r.param("lc_um")},
                                              r.index, r.flag("renormalize"));
          }};
}

}  // namespace

std::vector<ModelEntry> wave_optics_entries() {
  std::vector<ModelEntry> out;

  {
    ModelInfo info;
    info.equation = "eq 113 (with eqs 99, 100-104, 110, 114)";
    info.summary =
        "Modified Beckmann-Kirchhoff scalar wave optics BRDF, full series: Gaussian surface of "
        "rms height sigma_s and correlation length l_c, polarization factor Q";
    info.params = surface_params(1.0, 0.0, false, 20.0);
    for (auto& p : index_params()) info.params.push_back(p);
    info.notes = std::string(kHalvingNote) + kRenormalizationNote +
                 "The series sum_m g^m/(m! m) exp(-nu^2 l_c^2/(4m)) exp(-g) is summed in log space "
                 "around its largest term (relative error ~1e-15 for g from 1e-4 to beyond 1e4). "
                 "sigma_s = 0 gives f = 0 (the specular delta is not part of a BRDF table).";
    out.push_back(mbk_entry("mbk", MbkForm::kSeries, info));
  }
  {
    ModelInfo info;
    info.equation = "eq 141 (halved)";
    info.summary =
        "MBK polished-surface limit (m = 1 term, exp(-g) ~ 1), within 1% of the series in the "
        "lobe core for g < 0.013; lobe width proportional to lambda (eq 153)";
    info.params = surface_params(0.071, 0.0, false, 10.0);
    for (auto& p : index_params()) info.params.push_back(p);
    info.notes = std::string(kHalvingNote) + kRenormalizationNote +
                 "The printed eq 141 takes K ~ 1; here K of the m = 1 Gaussian is applied unless "
                 "renormalize = false. In the lobe core (f >= 0.1 of the peak) the error against "
                 "the series is <= 0.75 g (the dropped exp(-g)): the seed's bound g < 0.025 "
                 "(\"< 1%\") gives up to 1.9%; 1% needs g < 0.0134. Far in the wings the series' "
                 "m >= 2 terms dominate at any g.";
    out.push_back(mbk_entry("mbk-polished", MbkForm::kPolished, info));
  }
  {
    ModelInfo info;
    info.equation = "eq 142 (halved)";
    info.summary =
        "MBK very-rough-surface limit, within 0.5% of the series where g > 800 and f >= 1% of "
        "the peak; lobe width sigma_s sqrt(2) / l_c independent of lambda (eq 147)";
    info.params = surface_params(25.0, 0.0, true, 250.0);
    for (auto& p : index_params()) info.params.push_back(p);
    info.notes = std::string(kHalvingNote) + kRenormalizationNote +
                 "K uses the same recipe with (cos theta_i + cos theta_s) -> 2 cos theta_i. "
                 "Both directions on the horizon give f = 0 (the factor (cos_i + cos_s)^-2 "
                 "diverges there).";
    out.push_back(mbk_entry("mbk-rough", MbkForm::kVeryRough, info));
  }
  {
    ModelInfo info;
    info.name = "cook-torrance-q";
    info.equation = "eq 156";
    info.summary =
        "Cook-Torrance with the polarization factor: rho_s Q D_b cos^4(theta_h) / "
        "(2 (cos theta_i + cos theta_s)^2), no cross-section or shadowing term";
    info.params = {{"rho_s", "1", 1.0, 0.0, kInf, false, false, "specular scale factor"},
                   {"m", "1", 0.3, 0.0, 10.0, true, false, "rms slope"}};
    for (auto& p : index_params()) info.params.push_back(p);
    info.uses_index = true;
    info.reciprocal = true;
    info.notes =
        "As printed (eq 156), D_b the Beckmann distribution of eq 43. Finite at grazing angles; "
        "both directions on the horizon give f = 0. With Q ~ 2F/S (eq 149) it equals the "
        "eq 38 microfacet form rho_s sigma D_b F (P = 1, G = 1) near the specular direction.";
    out.push_back({info, [](const ResolvedSpec& r) -> std::unique_ptr<BrdfModel> {
                     return std::make_unique<CookTorranceQModel>(*r.info, r.param("rho_s"),
                                                                 r.param("m"), r.index);
                   }});
  }
  return out;
}

}  // namespace brdf::phys
