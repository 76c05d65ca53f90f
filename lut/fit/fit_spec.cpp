#include "lut/fit/fit_spec.h"

#include <toml++/toml.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "lut/util/input_error.h"

namespace brdf::fit {

namespace {

std::string line_of(const std::string& source, const toml::key& k) {
  const auto line = k.source().begin.line;
  return source + (line ? ":" + std::to_string(line) : std::string());
}

bool is_number(const toml::node& n) { return n.is_integer() || n.is_floating_point(); }
double number_of(const toml::node& n) {
  return n.is_integer() ? static_cast<double>(**n.as_integer()) : **n.as_floating_point();
}

double finite_number(const toml::node& n, const std::string& at, const std::string& key) {
  if (!is_number(n)) throw InputError(at + ": '" + key + "' must be a number");
  const double v = number_of(n);
  if (std::isnan(v)) throw InputError(at + ": '" + key + "' is NaN");
  return v;
}

// start / value / min / max / fixed keys into a CoefficientSpec; returns false for other keys.
bool coefficient_key(CoefficientSpec& c, const std::string& key, const toml::node& n,
                     const std::string& at) {
  if (key == "start") {
    c.start = finite_number(n, at, key);
  } else if (key == "value") {
    c.start = finite_number(n, at, key);
    c.fixed = true;
  } else if (key == "min") {
    c.lower = finite_number(n, at, key);
  } else if (key == "max") {
    c.upper = finite_number(n, at, key);
  } else if (key == "fixed") {
    if (!n.is_boolean()) throw InputError(at + ": 'fixed' must be true or false");
    c.fixed = **n.as_boolean();
  } else {
    return false;
  }
  return true;
}

ParamSpec param_spec_from_table(const std::string& name, const toml::table& t,
                                const std::string& source, const std::string& where) {
  ParamSpec ps;
  ps.where = where;
  for (const auto& [key_node, node] : t) {
    const std::string key(key_node.str());
    const std::string at = line_of(source, key_node) + ": [param." + name + "]";
    if (key == "law") {
      if (!node.is_string()) throw InputError(at + ": 'law' must be a string");
      try {
        ps.law = law_choice_from_name(**node.as_string());
      } catch (const InputError& e) { throw InputError(at + ": " + e.what()); }
    } else if (coefficient_key(ps.value, key, node, at)) {
    } else if (key == "lambda0_um") {
      ps.lambda0_um = finite_number(node, at, key);
    } else if (key == "scale") {
      ps.scale = finite_number(node, at, key);
    } else if (key == "outside") {
      if (!node.is_string() || (**node.as_string() != "error" && **node.as_string() != "hold"))
        throw InputError(at + ": 'outside' must be \"error\" or \"hold\"");
      ps.outside =
          **node.as_string() == "hold" ? phys::TableOutside::kHold : phys::TableOutside::kError;
    } else if (key == "exponent" || key == "sigma_s_um" || key == "lc_um") {
      CoefficientSpec c;
      if (is_number(node)) {
        c.start = finite_number(node, at, key);
      } else if (node.is_table()) {
        for (const auto& [k2, n2] : *node.as_table()) {
          const std::string sub(k2.str());
          if (!coefficient_key(c, sub, n2, at + " " + key))
            throw InputError(at + ": unknown key '" + sub + "' in '" + key +
                             "' (allowed: start, value, min, max, fixed)");
        }
      } else {
        throw InputError(at + ": '" + key +
                         "' must be a number (its start) or a table "
                         "{start, value, min, max, fixed}");
      }
      ps.coefficients[key] = c;
    } else {
      throw InputError(at + ": unknown key '" + key +
                       "' (allowed: law, start, value, min, max, "
                       "fixed, lambda0_um, exponent, sigma_s_um, lc_um, scale, outside)");
    }
  }
  return ps;
}

LawChoice choice_of(phys::SpectralLawKind k) {
  switch (k) {
    case phys::SpectralLawKind::kTable: return LawChoice::kTable;
    case phys::SpectralLawKind::kPower: return LawChoice::kPower;
    case phys::SpectralLawKind::kSigmaGRough: return LawChoice::kSigmaGRough;
    case phys::SpectralLawKind::kSigmaGPolished:
    default: return LawChoice::kSigmaGPolished;
  }
}

void apply_coefficient(Coefficient& c, const CoefficientSpec& s, const std::string& who) {
  if (s.lower) c.lower = *s.lower;
  if (s.upper) c.upper = *s.upper;
  if (s.start) c.start = *s.start;
  if (s.fixed) c.fixed = *s.fixed;
  if (c.lower > c.upper)
    throw InputError(who + ": min " + std::to_string(c.lower) + " > max " +
                     std::to_string(c.upper));
  if (s.start && (*s.start < c.lower || *s.start > c.upper))
    throw InputError(who + ": start " + io::format_toml_number(*s.start) + " is outside [" +
                     io::format_toml_number(c.lower) + ", " + io::format_toml_number(c.upper) +
                     "]");
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  std::istringstream is(s);
  while (std::getline(is, cur, sep))
    if (!cur.empty()) out.push_back(cur);
  return out;
}

double parse_number(const std::string& text, const std::string& what) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || std::isnan(v))
    throw InputError(what + ": '" + text + "' is not a number");
  return v;
}

}  // namespace

FitSpec fit_spec_for_model(const std::string& model_name) {
  FitSpec s;
  s.file.spec.model = model_name;
  (void)phys::resolve_spec(s.file.spec);  // unknown model: the registry's message
  return s;
}

FitSpec parse_fit_spec(const std::string& text, const std::string& source,
                       const std::string& base_dir) {
  FitSpec spec;
  spec.file = io::parse_model_file(text, source, base_dir, {"param"});
  toml::table t = toml::parse(text, source);  // already known to parse
  if (const auto* params = t.get("param")) {
    for (const auto& [name_node, node] : *params->as_table()) {
      const std::string name(name_node.str());
      const std::string where = line_of(source, name_node);
      if (!node.is_table())
        throw InputError(where + ": 'param." + name + "' must be a table ([param." + name + "])");
      spec.params[name] = param_spec_from_table(name, *node.as_table(), source, where);
    }
  }
  return spec;
}

FitSpec read_fit_spec(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open fit spec");
  std::ostringstream buf;
  buf << f.rdbuf();
  const std::filesystem::path p(path);
  return parse_fit_spec(buf.str(), path,
                        p.has_parent_path() ? p.parent_path().string() : std::string("."));
}

Overrides parse_overrides(const std::string& free_list, const std::string& fix_list,
                          const std::string& start_list, const std::string& bounds_list,
                          const std::string& law_list) {
  Overrides o;
  o.free = split(free_list, ',');
  for (const auto& item : split(fix_list, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos)
      o.fix.push_back({item, std::nullopt});
    else
      o.fix.push_back({item.substr(0, eq), parse_number(item.substr(eq + 1), "--fix " + item)});
  }
  for (const auto& item : split(start_list, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw InputError("--start " + item + ": expected NAME=VALUE");
    o.start.push_back({item.substr(0, eq), parse_number(item.substr(eq + 1), "--start " + item)});
  }
  for (const auto& item : split(bounds_list, ',')) {
    const auto eq = item.find('='), colon = item.find(':');
    if (eq == std::string::npos || colon == std::string::npos || colon < eq)
      throw InputError("--bounds " + item + ": expected NAME=LO:HI");
    o.bounds.push_back({item.substr(0, eq),
                        {parse_number(item.substr(eq + 1, colon - eq - 1), "--bounds " + item),
                         parse_number(item.substr(colon + 1), "--bounds " + item)}});
  }
  for (const auto& item : split(law_list, ',')) {
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw InputError("--law " + item + ": expected NAME=LAW");
    o.law.push_back({item.substr(0, eq), law_choice_from_name(item.substr(eq + 1))});
  }
  return o;
}

void apply_overrides(FitSpec& spec, const Overrides& o) {
  auto& params = spec.file.spec.params;
  auto& laws = spec.file.spectral;
  for (const auto& name : o.free) {
    if (auto it = params.find(name); it != params.end()) {
      spec.params[name].value.start = it->second;
      spec.params[name].where = "--free " + name;
      params.erase(it);
      continue;
    }
    auto lit = std::find_if(laws.begin(), laws.end(),
                            [&](const phys::SpectralParameter& p) { return p.name == name; });
    if (lit != laws.end()) {
      ParamSpec& ps = spec.params[name];
      ps.where = "--free " + name;
      ps.law = choice_of(lit->law.kind);
      const auto names = phys::spectral_law_coefficient_names(lit->law);
      for (size_t k = 0; k < names.size(); ++k) {
        if (names[k] == "value") {
          if (!ps.value.start) ps.value.start = lit->law.coefficients[k];
        } else {
          ps.coefficients[names[k]].start = lit->law.coefficients[k];
        }
      }
      if (lit->law.kind == phys::SpectralLawKind::kPower) ps.lambda0_um = lit->law.lambda0_um;
      if (lit->law.kind == phys::SpectralLawKind::kSigmaGRough ||
          lit->law.kind == phys::SpectralLawKind::kSigmaGPolished)
        ps.scale = lit->law.scale;
      laws.erase(lit);
      continue;
    }
    // Already free (not in the spec): nothing to do; unknown names are reported by
    // make_fit_problem through the registry.
    spec.params[name].where = "--free " + name;
  }
  for (const auto& [name, value] : o.fix) {
    if (value) {
      params[name] = *value;
      spec.params.erase(name);
    } else if (!params.count(name) &&
               std::none_of(laws.begin(), laws.end(),
                            [&](const phys::SpectralParameter& p) { return p.name == name; })) {
      // Hold a fitted parameter at its start (one the spec fixes already stays as it is).
      spec.params[name].value.fixed = true;
      spec.params[name].where = "--fix " + name;
    }
  }
  for (const auto& [name, v] : o.start) {
    spec.params[name].value.start = v;
    spec.params[name].where = "--start " + name;
  }
  for (const auto& [name, lohi] : o.bounds) {
    spec.params[name].value.lower = lohi.first;
    spec.params[name].value.upper = lohi.second;
    spec.params[name].where = "--bounds " + name;
  }
  for (const auto& [name, law] : o.law) {
    spec.params[name].law = law;
    spec.params[name].where = "--law " + name;
  }
}

FitProblem make_fit_problem(const FitSpec& spec, const std::vector<Measurement>& data) {
  FitProblem problem = plan_fit(spec.file.spec, data);
  const auto wavelengths = distinct_wavelengths(data);
  auto find = [&](const std::string& name) {
    return std::find_if(problem.params.begin(), problem.params.end(),
                        [&](const ParameterPlan& p) { return p.name == name; });
  };
  // Laws the spec gives are held fixed.
  for (const auto& sp : spec.file.spectral) {
    auto it = find(sp.name);
    if (it == problem.params.end()) continue;  // cannot happen: the registry validated it
    it->law = choice_of(sp.law.kind);
    it->nodes_um = sp.law.nodes_um;
    it->lambda0_um = sp.law.lambda0_um;
    it->scale = sp.law.scale;
    it->outside = sp.law.outside;
    const auto names = phys::spectral_law_coefficient_names(sp.law);
    it->coefficients.clear();
    for (size_t k = 0; k < names.size(); ++k) {
      Coefficient c;
      c.name = names[k];
      c.start = sp.law.coefficients[k];
      c.fixed = true;
      it->coefficients.push_back(c);
    }
  }
  for (const auto& [name, ps] : spec.params) {
    const std::string who =
        (ps.where.empty() ? spec.file.spec.source : ps.where) + ": [param." + name + "]";
    auto it = find(name);
    if (it == problem.params.end()) {
      const auto* entry = phys::find_model(spec.file.spec.model);
      const bool known =
          entry && std::any_of(entry->info.params.begin(), entry->info.params.end(),
                               [&](const phys::ParamInfo& q) { return q.name == name; });
      if (!known)
        throw InputError(who + ": model '" + spec.file.spec.model + "' has no parameter '" + name +
                         "'");
      throw InputError(who + ": '" + name +
                       "' is held fixed by the spec (remove it there, or "
                       "use --free " +
                       name + ")");
    }
    if (std::any_of(spec.file.spectral.begin(), spec.file.spectral.end(),
                    [&](const phys::SpectralParameter& p) { return p.name == name; }))
      throw InputError(who + ": '" + name + "' has a fixed [spectral." + name +
                       "] law in the spec");
    ParameterPlan& plan = *it;
    const LawChoice law = ps.law.value_or(LawChoice::kShared);
    const bool value_law =
        law == LawChoice::kShared || law == LawChoice::kTable || law == LawChoice::kPower;
    const bool has_value_keys =
        ps.value.start || ps.value.lower || ps.value.upper || ps.value.fixed;
    if (!value_law && has_value_keys)
      throw InputError(who + ": law '" + law_choice_name(law) +
                       "' has no 'value'; give its "
                       "coefficients (sigma_s_um, lc_um) instead of start/value/min/max/fixed");
    if (value_law) apply_coefficient(plan.coefficients.front(), ps.value, who);
    if (ps.lambda0_um) {
      if (law != LawChoice::kPower)
        throw InputError(who + ": 'lambda0_um' is for law 'power' only");
      plan.lambda0_um = *ps.lambda0_um;
    }
    if (ps.scale) {
      if (value_law) throw InputError(who + ": 'scale' is for the sigma-g laws only");
      plan.scale = *ps.scale;
    }
    if (ps.outside) {
      if (law != LawChoice::kTable) throw InputError(who + ": 'outside' is for law 'table' only");
      plan.outside = *ps.outside;
    }
    if (law != LawChoice::kShared) set_law(plan, law, wavelengths);
    for (const auto& [cname, cs] : ps.coefficients) {
      auto cit = std::find_if(plan.coefficients.begin(), plan.coefficients.end(),
                              [&](const Coefficient& c) { return c.name == cname; });
      if (cit == plan.coefficients.end())
        throw InputError(who + ": law '" + law_choice_name(law) + "' has no coefficient '" + cname +
                         "'");
      apply_coefficient(*cit, cs, who + " " + cname);
    }
  }
  return problem;
}

}  // namespace brdf::fit
