#include "lut/io/scene_toml.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "lut/io/model_toml.h"
#include "lut/io/toml_detail.h"
#include "lut/physics/errors.h"

namespace brdf::io {

using phys::InputError;

namespace {

struct NumberKey {
  const char* name;
  double phys::SceneConditions::*field;
  std::function<bool(double)> valid;
  const char* rule;
};

const std::vector<NumberKey>& number_keys() {
  static const std::vector<NumberKey> keys = {
      {"T_sun_K", &phys::SceneConditions::T_sun_K, [](double v) { return v >= 0; }, ">= 0 K"},
      {"T_object_K", &phys::SceneConditions::T_object_K, [](double v) { return v >= 0; }, ">= 0 K"},
      {"T_atm_K", &phys::SceneConditions::T_atm_K, [](double v) { return v >= 0; }, ">= 0 K"},
      {"transmission", &phys::SceneConditions::transmission,
       [](double v) { return v >= 0 && v <= 1; }, "in [0, 1]"},
      {"path_radiance", &phys::SceneConditions::path_radiance, [](double v) { return v >= 0; },
       ">= 0 W m^-2 sr^-1 um^-1"},
      {"sun_radius_m", &phys::SceneConditions::sun_radius_m, [](double v) { return v > 0; },
       "> 0 m"},
      {"sun_distance_m", &phys::SceneConditions::sun_distance_m, [](double v) { return v > 0; },
       "> 0 m"},
  };
  return keys;
}

}  // namespace

SceneFile parse_scene_toml(const std::string& text, const std::string& source,
                           const std::string& base_dir) {
  toml::table t;
  try {
    t = toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(detail::describe_parse_error(e, source));
  }
  SceneFile s;
  bool have_material = false;
  for (const auto& [key_node, node] : t) {
    const std::string key(key_node.str());
    const auto line = key_node.source().begin.line;
    const std::string at = source + (line ? ":" + std::to_string(line) : std::string()) + ": ";
    if (key == "material") {
      have_material = true;
      if (node.is_string()) {
        s.material = read_model_toml(detail::resolve_relative(base_dir, **node.as_string()));
      } else if (node.is_table()) {
        s.material =
            detail::model_spec_from_table(*node.as_table(), source + " [material]", base_dir);
      } else {
        throw InputError(at + "'material' must be a model file path or a [material] table");
      }
      continue;
    }
    const NumberKey* k = nullptr;
    for (const auto& q : number_keys())
      if (key == q.name) k = &q;
    if (k == nullptr) {
      std::string names = "material";
      for (const auto& q : number_keys()) names += std::string(", ") + q.name;
      throw InputError(at + "unknown key '" + key + "' (allowed: " + names + ")");
    }
    if (!(node.is_integer() || node.is_floating_point()))
      throw InputError(at + "'" + key + "' must be a number");
    const double v =
        node.is_integer() ? static_cast<double>(**node.as_integer()) : **node.as_floating_point();
    if (std::isnan(v) || std::isinf(v) || !k->valid(v)) {
      std::ostringstream os;
      os << at << "'" << key << "' = " << v << " must be " << k->rule;
      throw InputError(os.str());
    }
    s.conditions.*(k->field) = v;
  }
  if (!have_material)
    throw InputError(source + ": missing 'material' (a model file path or a [material] table)");
  if (s.conditions.sun_distance_m <= s.conditions.sun_radius_m)
    throw InputError(source + ": sun_distance_m must exceed sun_radius_m");
  return s;
}

SceneFile read_scene_toml(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open scene file");
  std::ostringstream buf;
  buf << f.rdbuf();
  return parse_scene_toml(buf.str(), path, detail::directory_of(path));
}

}  // namespace brdf::io
