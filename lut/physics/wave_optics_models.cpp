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

// How K is obtained (option `renormalize`).
enum class MbkRenormalization {
  kEnergy,   // decision 2: a lossless conductor reflects exactly 1 (wave_optics.h), tabulated
  kFrozenG,  // the first release's eq 114 recipe (g frozen at g0), memoized per theta_i
  kNone,     // K = 1
};

MbkRenormalization renormalization_of(const std::string& name) {
  if (name == "frozen-g") return MbkRenormalization::kFrozenG;
  if (name == "none") return MbkRenormalization::kNone;
  return MbkRenormalization::kEnergy;
}

// The MBK family: the full series (eq 113) and its polished (eq 141) and very rough (eq 142)
// limits, each f = exp(-g_s) F delta (coherent, not in eval) + K x ASF x Q/2 (wave_optics.h).
class MbkModel final : public BrdfModel {
 public:
  MbkModel(const ModelInfo& info, MbkForm form, MbkSurface surface, RefractiveIndex index,
           MbkRenormalization renormalize)
      : info_(info),
        form_(form),
        surface_(surface),
        index_(std::move(index)),
        renormalize_(renormalize) {}

  // The incoherent part only: the coherent delta has no value (coherent_reflectance()).
  double eval(const ScatterGeometry& g, double wavelength_um) const override {
    const std::complex<double> n = index_.at(wavelength_um);
    const double K = renormalization(wavelength_um, g);
    switch (form_) {
      case MbkForm::kPolished: return mbk_polished_brdf(surface_, wavelength_um, n, K, g);
      case MbkForm::kVeryRough: return mbk_very_rough_brdf(surface_, n, K, g);
      case MbkForm::kSeries:
      default: return mbk_brdf(surface_, wavelength_um, n, K, g);
    }
  }

  double coherent_reflectance(double theta_rad, double wavelength_um) const override {
    return mbk_coherent_reflectance(surface_.sigma_s_um, wavelength_um, theta_rad,
                                    index_.at(wavelength_um));
  }

  const ModelInfo& info() const override { return info_; }

  double lobe_width_rad(double wavelength_um, double theta_i_rad) const override {
    return mbk_lobe_width_rad(form_, surface_, wavelength_um, theta_i_rad);
  }

 private:
  double renormalization(double wavelength_um, const ScatterGeometry& g) const {
    switch (renormalize_) {
      case MbkRenormalization::kNone: return 1.0;
      case MbkRenormalization::kEnergy:
        return (*energy_table(wavelength_um))(std::atan2(g.sin_theta_i, g.cos_theta_i));
      case MbkRenormalization::kFrozenG:
      default: return frozen_g(wavelength_um, g);
    }
  }

  // The energy K at one wavelength: an on-demand table over theta_i (wave_optics.h), one per
  // wavelength, kept in a bounded map. The map lock is held only to find or insert; a table
  // builds its panels once each, without the map lock; the caller holds its own reference.
  std::shared_ptr<const MbkEnergyKTable> energy_table(double wavelength_um) const {
    std::lock_guard<std::mutex> lock(mutex_);
    auto it = energy_tables_.find(wavelength_um);
    if (it != energy_tables_.end()) return it->second;
    constexpr std::size_t kMaxTables = 4096;
    if (energy_tables_.size() >= kMaxTables) energy_tables_.clear();
    auto table = std::make_shared<const MbkEnergyKTable>(
        form_, surface_, wavelength_um, mbk_lossless_reference_index(index_.at(wavelength_um)));
    energy_tables_.emplace(wavelength_um, table);
    return table;
  }

  // K depends on (lambda, theta_i) only and costs an adaptive quadrature (up to a few ms for
  // g0 ~ 1e3 with a lobe that reaches the rim); it is memoized. The cache is an implementation
  // detail: eval() stays pure and re-entrant (the map is guarded by a mutex and bounded).
  double frozen_g(double wavelength_um, const ScatterGeometry& g) const {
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
  MbkRenormalization renormalize_;
  mutable std::mutex mutex_;
  mutable std::map<std::pair<double, double>, double> cache_;
  mutable std::map<double, std::shared_ptr<const MbkEnergyKTable>> energy_tables_;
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

const char* kCoherentNote =
    "Coherent + incoherent: f = exp(-g_s) F(theta_i) delta(w_s - mirror(w_i)) / cos theta_s + "
    "K ASF Q/2 with g_s = (4 pi sigma_s cos theta_i / lambda)^2 (the m = 0 term, the specular "
    "beam). The delta has no value: `brdf eval` evaluates the incoherent part only; `brdf dhr` "
    "reports the total and both parts, and rho_H (baker, emissivity eps = 1 - HDR) includes "
    "the coherent share exp(-g_s) F. ";

const char* kRenormalizationNote =
    "renormalize = \"energy\" (default): K(theta_i, lambda) makes the material's lossless "
    "reference conductor (index i |n~|, F = 1 exactly) reflect exactly 1: exp(-g_s) + K int "
    "ASF Q_ref/2 cos theta_s dw_s = 1 over the real hemisphere, g of eq 110 varying across the "
    "lobe; computed by adaptive quadrature and tabulated over theta_i per wavelength (9-node "
    "Chebyshev panels, 1e-7). Not |n~| -> inf: the perfect conductor's Q ~ 1/cos^2 theta_s "
    "makes that integral diverge logarithmically at the horizon. A real material then reflects "
    "less than 1, by roughly its Fresnel factor. \"frozen-g\" (the first release's eq 114, "
    "also `renormalize = true`): the ASF made shift-invariant with g frozen at g0 and lobe "
    "centred on the specular point, whole plane over the part inside the unit circle; it "
    "does not conserve energy (diffuse DHR 1.17 for sigma_s = 4.29 um, l_c = 40 um, 8 um, "
    "n = 4 + 10i, theta_i = 75 deg). \"none\" (also `renormalize = false`): K = 1, reciprocal. "
    "Directions outside the unit circle are evanescent (no energy, never evaluated). ";

OptionInfo renormalize_option() {
  return {"renormalize",
          {"energy", "frozen-g", "none"},
          "energy",
          "how K is obtained: energy (a lossless conductor reflects 1), frozen-g (eq 114 with g "
          "frozen at g0), none (K = 1); the booleans true/false mean frozen-g/none"};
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
  info.reciprocal = false;  // K(theta_i); reciprocal with renormalize = "none"
  info.options = {renormalize_option()};
  info.bool_aliases = {{"renormalize", "frozen-g", "none"}};
  return {info, [form](const ResolvedSpec& r) -> std::unique_ptr<BrdfModel> {
            return std::make_unique<MbkModel>(*r.info, form,
                                              MbkSurface{r.param("sigma_s_um"), r.param("lc_um")},
                                              r.index, renormalization_of(r.option("renormalize")));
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
    info.notes = std::string(kHalvingNote) + kCoherentNote + kRenormalizationNote +
                 "The series sum_m g^m/(m! m) exp(-nu^2 l_c^2/(4m)) exp(-g) is summed in log space "
                 "around its largest term (relative error ~1e-15 for g from 1e-4 to beyond 1e4). "
                 "sigma_s = 0 gives f = 0 and the coherent part F (a mirror).";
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
    info.notes = std::string(kHalvingNote) + kCoherentNote + kRenormalizationNote +
                 "The printed eq 141 takes K ~ 1; here K is applied unless renormalize = \"none\". "
                 "In the lobe core (f >= 0.1 of the peak) the error against "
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
    info.notes =
        std::string(kHalvingNote) + kCoherentNote + kRenormalizationNote +
        "K (energy) with this ASF; frozen-g uses (cos theta_i + cos theta_s) -> 2 cos theta_i. "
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
