#include <cmath>
#include <sstream>

#include "lut/physics/errors.h"
#include "lut/physics/model.h"

namespace brdf::phys {

namespace {

std::string format_number(double v) {
  std::ostringstream os;
  os.precision(10);
  os << v;
  return os.str();
}

std::string range_text(const ParamInfo& p) {
  std::ostringstream os;
  os << (p.min_exclusive ? "(" : "[") << format_number(p.min_value) << ", "
     << (std::isinf(p.max_value) ? std::string("inf") : format_number(p.max_value))
     << ((p.max_exclusive || std::isinf(p.max_value)) ? ")" : "]");
  return os.str();
}

bool in_range(const ParamInfo& p, double v) {
  if (p.min_exclusive ? !(v > p.min_value) : !(v >= p.min_value)) return false;
  if (p.max_exclusive ? !(v < p.max_value) : !(v <= p.max_value)) return false;
  return true;
}

std::string join_names(const std::vector<std::string>& names) {
  std::string out;
  for (const auto& n : names) out += (out.empty() ? "" : ", ") + n;
  return out;
}

}  // namespace

const std::vector<ModelEntry>& model_catalogue() {
  static const std::vector<ModelEntry> catalogue = [] {
    std::vector<ModelEntry> all = lambertian_and_microfacet_entries();
    for (auto& e : polarimetric_model_entries()) all.push_back(std::move(e));
    for (auto& e : wave_optics_entries()) all.push_back(std::move(e));
    return all;
  }();
  return catalogue;
}

const ModelEntry* find_model(std::string_view name) {
  for (const auto& e : model_catalogue())
    if (e.info.name == name) return &e;
  return nullptr;
}

ResolvedSpec resolve_spec(const ModelSpec& spec) {
  const ModelEntry* entry = find_model(spec.model);
  if (entry == nullptr) {
    std::vector<std::string> names;
    for (const auto& e : model_catalogue()) names.push_back(e.info.name);
    throw InputError("unknown model '" + spec.model + "' (known: " + join_names(names) + ")");
  }
  const ModelInfo& info = entry->info;
  const std::string who = "model '" + info.name + "'";
  ResolvedSpec r;
  r.info = &info;

  for (const auto& [name, value] : spec.params) {
    const ParamInfo* p = nullptr;
    for (const auto& q : info.params)
      if (q.name == name) p = &q;
    if (p == nullptr) {
      std::vector<std::string> names;
      for (const auto& q : info.params) names.push_back(q.name);
      throw InputError(who + ": unknown parameter '" + name + "' (allowed: " +
                       (names.empty() ? std::string("none") : join_names(names)) + ")");
    }
    if (std::isnan(value)) throw InputError(who + ": parameter '" + name + "' is NaN");
    if (!in_range(*p, value))
      throw InputError(who + ": parameter '" + name + "' = " + format_number(value) +
                       " is outside its range " + range_text(*p) + " (" + p->description + ", " +
                       p->units + ")");
  }
  for (const auto& p : info.params) {
    auto it = spec.params.find(p.name);
    r.params[p.name] = (it != spec.params.end()) ? it->second : p.default_value;
  }

  auto resolve_strings = [&](const std::vector<OptionInfo>& table, const auto& given, auto& out,
                             const char* kind) {
    for (const auto& [name, value] : given) {
      const OptionInfo* o = nullptr;
      for (const auto& q : table)
        if (q.name == name) o = &q;
      if (o == nullptr) {
        std::vector<std::string> names;
        for (const auto& q : table) names.push_back(q.name);
        throw InputError(who + ": unknown " + kind + " '" + name + "' (allowed: " +
                         (names.empty() ? std::string("none") : join_names(names)) + ")");
      }
      if constexpr (std::is_same_v<std::decay_t<decltype(value)>, std::string>) {
        bool ok = false;
        for (const auto& c : o->choices) ok = ok || (c == value);
        if (!ok)
          throw InputError(who + ": " + name + " = \"" + value +
                           "\" is not one of: " + join_names(o->choices));
      }
    }
    for (const auto& o : table) {
      auto it = given.find(o.name);
      if constexpr (std::is_same_v<std::decay_t<decltype(out)>, std::map<std::string, bool>>)
        out[o.name] = (it != given.end()) ? it->second : (o.default_value == "true");
      else
        out[o.name] = (it != given.end()) ? it->second : o.default_value;
    }
  };
  // A boolean given for an option with boolean aliases (a key that used to be a flag, e.g.
  // MBK's renormalize = true/false) is read as the alias it stands for.
  std::map<std::string, std::string> options = spec.options;
  std::map<std::string, bool> flags;
  for (const auto& [name, value] : spec.flags) {
    const BoolOptionAlias* a = nullptr;
    for (const auto& q : info.bool_aliases)
      if (q.option == name) a = &q;
    if (a == nullptr) {
      flags[name] = value;
      continue;
    }
    if (options.count(name)) throw InputError(who + ": option '" + name + "' given twice");
    options[name] = value ? a->if_true : a->if_false;
  }
  resolve_strings(info.options, options, r.options, "option");
  resolve_strings(info.flags, flags, r.flags, "flag");

  if (spec.index.has_value()) {
    if (!info.uses_index)
      throw InputError(who + ": nk_file given but the model takes no refractive index");
    if (spec.params.count("n") || spec.params.count("kappa"))
      throw InputError(who + ": give either n/kappa or nk_file, not both");
    r.index = *spec.index;
  } else if (info.uses_index) {
    r.index = RefractiveIndex::constant(r.params.at("n"), r.params.at("kappa"));
  }
  return r;
}

std::unique_ptr<BrdfModel> make_model(const ModelSpec& spec) {
  const ResolvedSpec r = resolve_spec(spec);
  return find_model(r.info->name)->build(r);
}

}  // namespace brdf::phys
