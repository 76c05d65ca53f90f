#include "lut/physics/spectral_model.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <set>
#include <sstream>

#include "lut/physics/errors.h"

namespace brdf::phys {

namespace {

std::string number_text(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

// Wavelengths built on demand beyond this count are dropped and rebuilt (bounded memory for a
// caller that sweeps wavelengths; a scene has a few hundred bands at most).
constexpr std::size_t kMaxBuiltModels = 1024;

}  // namespace

SpectralModel::SpectralModel(ModelSpec base, std::vector<SpectralParameter> laws,
                             std::vector<double> prebuild_wavelengths_um)
    : base_(std::move(base)), laws_(std::move(laws)) {
  const ModelEntry* entry = find_model(base_.model);
  if (entry == nullptr) {
    (void)resolve_spec(base_);  // throws the registry's "unknown model" message
    throw InputError("unknown model '" + base_.model + "'");
  }
  info_ = &entry->info;
  const std::string who = "model '" + info_->name + "'";

  std::set<std::string> seen;
  min_wavelength_um_ = 0.0;
  max_wavelength_um_ = std::numeric_limits<double>::infinity();
  for (const auto& p : laws_) {
    const bool known = std::any_of(info_->params.begin(), info_->params.end(),
                                   [&](const ParamInfo& q) { return q.name == p.name; });
    if (!known) {
      std::string names;
      for (const auto& q : info_->params) names += (names.empty() ? "" : ", ") + q.name;
      throw InputError(who + ": spectral law for unknown parameter '" + p.name +
                       "' (allowed: " + (names.empty() ? std::string("none") : names) + ")");
    }
    if (!seen.insert(p.name).second)
      throw InputError(who + ": parameter '" + p.name + "' has two spectral laws");
    if (base_.params.count(p.name))
      throw InputError(who + ": parameter '" + p.name +
                       "' is given both as a constant and as a spectral law");
    if (base_.index.has_value() && (p.name == "n" || p.name == "kappa"))
      throw InputError(who + ": parameter '" + p.name +
                       "' cannot follow a law when the index comes from nk_file");
    validate_spectral_law(p.law, who + ": parameter '" + p.name + "'");
    min_wavelength_um_ = std::max(min_wavelength_um_, p.law.min_wavelength_um());
    max_wavelength_um_ = std::min(max_wavelength_um_, p.law.max_wavelength_um());
  }
  if (base_.index.has_value() && !base_.index->is_constant()) {
    min_wavelength_um_ = std::max(min_wavelength_um_, base_.index->min_wavelength_um());
    max_wavelength_um_ = std::min(max_wavelength_um_, base_.index->max_wavelength_um());
  }
  if (min_wavelength_um_ > max_wavelength_um_)
    throw InputError(who +
                     ": the spectral laws and the refractive index have no wavelength in "
                     "common ([" +
                     number_text(min_wavelength_um_) + ", " + number_text(max_wavelength_um_) +
                     "] um)");

  // Validate once at a reference wavelength so that a bad option or flag fails here, not at
  // the first eval().
  double reference_um = std::clamp(10.0, min_wavelength_um_, max_wavelength_um_);
  if (!(reference_um > 0.0)) reference_um = max_wavelength_um_;
  if (!prebuild_wavelengths_um.empty()) reference_um = prebuild_wavelengths_um.front();
  (void)spec_at(reference_um);

  for (double w : prebuild_wavelengths_um)
    if (!prebuilt_.count(w)) prebuilt_.emplace(w, build(w));
}

ModelSpec SpectralModel::spec_at(double wavelength_um) const {
  if (!(wavelength_um >= min_wavelength_um_ && wavelength_um <= max_wavelength_um_))
    throw InputError("model '" + info_->name + "': wavelength " + number_text(wavelength_um) +
                     " um is outside the range of its spectral laws and index [" +
                     number_text(min_wavelength_um_) + ", " + number_text(max_wavelength_um_) +
                     "] um");
  ModelSpec s = base_;
  for (const auto& p : laws_) s.params[p.name] = p.law.at(wavelength_um);
  try {
    (void)resolve_spec(s);
  } catch (const InputError& e) {
    throw InputError(std::string(e.what()) + " at " + number_text(wavelength_um) +
                     " um (from its spectral law)");
  }
  return s;
}

std::shared_ptr<const BrdfModel> SpectralModel::build(double wavelength_um) const {
  return std::shared_ptr<const BrdfModel>(make_model(spec_at(wavelength_um)));
}

std::shared_ptr<const BrdfModel> SpectralModel::model_at(double wavelength_um) const {
  if (auto it = prebuilt_.find(wavelength_um); it != prebuilt_.end()) return it->second;
  {
    std::lock_guard<std::mutex> lock(mutex_);
    if (auto it = built_.find(wavelength_um); it != built_.end()) return it->second;
  }
  auto m = build(wavelength_um);  // outside the lock: building may be slow or throw
  std::lock_guard<std::mutex> lock(mutex_);
  if (built_.size() >= kMaxBuiltModels) built_.clear();
  return built_.emplace(wavelength_um, std::move(m)).first->second;
}

double SpectralModel::eval(const ScatterGeometry& g, double wavelength_um) const {
  return model_at(wavelength_um)->eval(g, wavelength_um);
}

double SpectralModel::lobe_width_rad(double wavelength_um, double theta_i_rad) const {
  return model_at(wavelength_um)->lobe_width_rad(wavelength_um, theta_i_rad);
}

std::unique_ptr<BrdfModel> make_spectral_model(ModelSpec base, std::vector<SpectralParameter> laws,
                                               std::vector<double> prebuild_wavelengths_um) {
  if (laws.empty()) return make_model(base);
  return std::make_unique<SpectralModel>(std::move(base), std::move(laws),
                                         std::move(prebuild_wavelengths_um));
}

}  // namespace brdf::phys
