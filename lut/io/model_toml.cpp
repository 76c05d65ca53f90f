#include "lut/io/model_toml.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "lut/io/nk_yaml.h"
#include "lut/io/toml_detail.h"
#include "lut/physics/errors.h"

namespace brdf::io {

using phys::InputError;

namespace {

std::string at_line(const std::string& where, const toml::key& key) {
  const auto line = key.source().begin.line;
  return where + (line ? ":" + std::to_string(line) : std::string()) + ": ";
}

bool is_number(const toml::node& n) { return n.is_integer() || n.is_floating_point(); }

double number_of(const toml::node& n) {
  return n.is_integer() ? static_cast<double>(**n.as_integer()) : **n.as_floating_point();
}

// One [spectral.NAME] table.
phys::SpectralParameter spectral_parameter_from_table(const std::string& name, const toml::table& t,
                                                      const std::string& where) {
  const std::string table_where = where + ": [spectral." + name + "]";
  const auto* law_node = t.get("law");
  if (law_node == nullptr)
    throw InputError(table_where +
                     ": missing key 'law' (table, power, sigma-g-rough, "
                     "sigma-g-polished)");
  if (!law_node->is_string()) throw InputError(table_where + ": 'law' must be a string");
  phys::SpectralParameter p;
  p.name = name;
  try {
    p.law.kind = phys::spectral_law_from_name(**law_node->as_string());
  } catch (const InputError& e) { throw InputError(table_where + ": " + e.what()); }

  std::vector<std::string> allowed;
  switch (p.law.kind) {
    case phys::SpectralLawKind::kTable: allowed = {"wavelength_um", "value", "outside"}; break;
    case phys::SpectralLawKind::kPower: allowed = {"value", "lambda0_um", "exponent"}; break;
    case phys::SpectralLawKind::kSigmaGRough: allowed = {"sigma_s_um", "lc_um", "scale"}; break;
    case phys::SpectralLawKind::kSigmaGPolished: allowed = {"lc_um", "scale"}; break;
  }
  std::map<std::string, double> numbers;
  std::vector<double> nodes, values;
  for (const auto& [key_node, node] : t) {
    const std::string key(key_node.str());
    const std::string at = at_line(where, key_node) + "[spectral." + name + "]: ";
    if (key == "law") continue;
    if (std::find(allowed.begin(), allowed.end(), key) == allowed.end()) {
      std::string list = "law";
      for (const auto& a : allowed) list += ", " + a;
      throw InputError(at + "unknown key '" + key + "' for law '" +
                       phys::spectral_law_name(p.law.kind) + "' (allowed: " + list + ")");
    }
    if (p.law.kind == phys::SpectralLawKind::kTable && key != "outside") {
      if (!node.is_array()) throw InputError(at + "'" + key + "' must be an array of numbers");
      std::vector<double>& out = (key == "wavelength_um") ? nodes : values;
      for (const auto& e : *node.as_array()) {
        if (!is_number(e)) throw InputError(at + "'" + key + "' must be an array of numbers");
        out.push_back(number_of(e));
      }
      continue;
    }
    if (key == "outside") {
      if (!node.is_string() || (**node.as_string() != "error" && **node.as_string() != "hold"))
        throw InputError(at + "'outside' must be \"error\" or \"hold\"");
      p.law.outside =
          **node.as_string() == "hold" ? phys::TableOutside::kHold : phys::TableOutside::kError;
      continue;
    }
    if (!is_number(node)) throw InputError(at + "'" + key + "' must be a number");
    numbers[key] = number_of(node);
  }
  auto need = [&](const std::string& key) {
    auto it = numbers.find(key);
    if (it == numbers.end()) throw InputError(table_where + ": missing key '" + key + "'");
    return it->second;
  };
  switch (p.law.kind) {
    case phys::SpectralLawKind::kTable:
      if (nodes.empty()) throw InputError(table_where + ": missing key 'wavelength_um'");
      if (values.empty()) throw InputError(table_where + ": missing key 'value'");
      if (nodes.size() != values.size())
        throw InputError(table_where + ": wavelength_um has " + std::to_string(nodes.size()) +
                         " entries but value has " + std::to_string(values.size()));
      p.law.nodes_um = nodes;
      p.law.coefficients = values;
      break;
    case phys::SpectralLawKind::kPower:
      p.law.coefficients = {need("value"), need("exponent")};
      p.law.lambda0_um = need("lambda0_um");
      break;
    case phys::SpectralLawKind::kSigmaGRough:
    case phys::SpectralLawKind::kSigmaGPolished: {
      if (p.law.kind == phys::SpectralLawKind::kSigmaGRough)
        p.law.coefficients = {need("sigma_s_um"), need("lc_um")};
      else
        p.law.coefficients = {need("lc_um")};
      if (numbers.count("scale")) {
        p.law.scale = numbers.at("scale");
      } else {
        p.law.scale = phys::default_sigma_g_scale(name);
        if (p.law.scale == 0.0)
          throw InputError(table_where +
                           ": missing key 'scale' (parameter = scale * sigma_g; "
                           "defaults exist only for m and sigma_g)");
      }
      break;
    }
  }
  try {
    phys::validate_spectral_law(p.law, "parameter '" + name + "'");
  } catch (const InputError& e) { throw InputError(table_where + ": " + e.what()); }
  return p;
}

// The common reader: model files (spectral laws allowed) and scene materials (not).
ModelFile model_file_from_table(const toml::table& t, const std::string& where,
                                const std::string& base_dir, bool allow_spectral,
                                const std::vector<std::string>& foreign_tables) {
  ModelFile file;
  phys::ModelSpec& spec = file.spec;
  spec.source = where;
  const auto* model = t.get("model");
  if (model == nullptr)
    throw InputError(where + ": missing key 'model' (e.g. model = \"lambertian\")");
  if (!model->is_string()) throw InputError(where + ": key 'model' must be a string");
  spec.model = **model->as_string();

  for (const auto& [key_node, node] : t) {
    const std::string key(key_node.str());
    const std::string at = at_line(where, key_node);
    if (key == "model") continue;
    if (std::find(foreign_tables.begin(), foreign_tables.end(), key) != foreign_tables.end() &&
        node.is_table())
      continue;
    if (key == "fit") {  // statistics written by `brdf fit`; informational only
      if (!node.is_table()) throw InputError(at + "'fit' must be a table");
      for (const auto& [k, v] : *node.as_table()) {
        if (is_number(v))
          file.fit_numbers[std::string(k.str())] = number_of(v);
        else if (v.is_string())
          file.fit_strings[std::string(k.str())] = **v.as_string();
      }
      continue;
    }
    if (key == "spectral" && node.is_table()) {
      if (!allow_spectral)
        throw InputError(at +
                         "[spectral] laws are not supported here (constant parameters "
                         "only); spectral model files are read by io::read_model_file");
      for (const auto& [name_node, law_node] : *node.as_table()) {
        const std::string name(name_node.str());
        if (!law_node.is_table())
          throw InputError(at_line(where, name_node) + "'spectral." + name +
                           "' must be a table ([spectral." + name + "])");
        file.spectral.push_back(spectral_parameter_from_table(name, *law_node.as_table(), where));
      }
      continue;
    }
    if (key == "nk_file") {
      if (!node.is_string()) throw InputError(at + "nk_file must be a string (a path)");
      const std::string path = detail::resolve_relative(base_dir, **node.as_string());
      spec.index = read_nk_yaml(path);
      file.nk_file = path;
      continue;
    }
    if (is_number(node)) {
      const double v = number_of(node);
      if (std::isnan(v)) throw InputError(at + "parameter '" + key + "' is NaN");
      spec.params[key] = v;
    } else if (node.is_string()) {
      spec.options[key] = **node.as_string();
    } else if (node.is_boolean()) {
      spec.flags[key] = **node.as_boolean();
    } else {
      throw InputError(at + "key '" + key +
                       "' has an unsupported type (numbers, strings, "
                       "booleans and nk_file only)");
    }
  }
  // Names and ranges are validated by the registry; prefix its message with the file.
  try {
    if (file.spectral.empty())
      (void)phys::resolve_spec(spec);
    else
      (void)phys::SpectralModel(spec, file.spectral);
  } catch (const InputError& e) { throw InputError(where + ": " + e.what()); }
  return file;
}

toml::table parse_toml_text(const std::string& text, const std::string& source) {
  try {
    return toml::parse(text, source);
  } catch (const toml::parse_error& e) {
    throw InputError(detail::describe_parse_error(e, source));
  }
}

std::string read_text_file(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open model file");
  std::ostringstream buf;
  buf << f.rdbuf();
  return buf.str();
}

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

namespace detail {

std::string directory_of(const std::string& path) {
  const std::filesystem::path p(path);
  return p.has_parent_path() ? p.parent_path().string() : std::string(".");
}

std::string resolve_relative(const std::string& base_dir, const std::string& p) {
  const std::filesystem::path q(p);
  if (q.is_absolute()) return p;
  return (std::filesystem::path(base_dir) / q).lexically_normal().string();
}

std::string describe_parse_error(const toml::parse_error& e, const std::string& source) {
  std::ostringstream os;
  os << source << ":" << e.source().begin.line << ":" << e.source().begin.column
     << ": TOML syntax error: " << e.description();
  return os.str();
}

phys::ModelSpec model_spec_from_table(const toml::table& t, const std::string& where,
                                      const std::string& base_dir) {
  return model_file_from_table(t, where, base_dir, /*allow_spectral=*/false, {}).spec;
}

}  // namespace detail

phys::ModelSpec parse_model_toml(const std::string& text, const std::string& source,
                                 const std::string& base_dir) {
  return detail::model_spec_from_table(parse_toml_text(text, source), source, base_dir);
}

phys::ModelSpec read_model_toml(const std::string& path) {
  return parse_model_toml(read_text_file(path), path, detail::directory_of(path));
}

ModelFile parse_model_file(const std::string& text, const std::string& source,
                           const std::string& base_dir,
                           const std::vector<std::string>& foreign_tables) {
  return model_file_from_table(parse_toml_text(text, source), source, base_dir,
                               /*allow_spectral=*/true, foreign_tables);
}

ModelFile read_model_file(const std::string& path, const std::vector<std::string>& foreign_tables) {
  return parse_model_file(read_text_file(path), path, detail::directory_of(path), foreign_tables);
}

std::unique_ptr<phys::BrdfModel> make_model(const ModelFile& file,
                                            std::vector<double> prebuild_wavelengths_um) {
  try {
    return phys::make_spectral_model(file.spec, file.spectral, std::move(prebuild_wavelengths_um));
  } catch (const InputError& e) {
    if (file.spec.source.empty()) throw;
    throw InputError(file.spec.source + ": " + e.what());
  }
}

std::unique_ptr<phys::BrdfModel> load_model(const std::string& path) {
  return make_model(read_model_file(path));
}

std::string format_toml_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[64];
  const auto res = std::to_chars(buf, buf + sizeof buf, v);
  std::string s(buf, res.ptr);
  if (s.find_first_of(".e") == std::string::npos) s += ".0";
  return s;
}

std::string format_model_toml(const ModelFile& file, const std::string& nk_file_as_written) {
  const phys::ModelSpec& s = file.spec;
  std::ostringstream os;
  os << "model = " << quoted(s.model) << "\n";
  for (const auto& [k, v] : s.params) os << k << " = " << format_toml_number(v) << "\n";
  for (const auto& [k, v] : s.options) os << k << " = " << quoted(v) << "\n";
  for (const auto& [k, v] : s.flags) os << k << " = " << (v ? "true" : "false") << "\n";
  if (s.index.has_value()) os << "nk_file = " << quoted(nk_file_as_written) << "\n";
  auto array = [](const std::vector<double>& xs) {
    std::string out = "[";
    for (size_t i = 0; i < xs.size(); ++i) out += (i ? ", " : "") + format_toml_number(xs[i]);
    return out + "]";
  };
  for (const auto& p : file.spectral) {
    const auto& law = p.law;
    os << "\n[spectral." << p.name << "]\n"
       << "law = " << quoted(phys::spectral_law_name(law.kind)) << "\n";
    switch (law.kind) {
      case phys::SpectralLawKind::kTable:
        os << "wavelength_um = " << array(law.nodes_um) << "\n"
           << "value = " << array(law.coefficients) << "\n";
        if (law.outside == phys::TableOutside::kHold) os << "outside = \"hold\"\n";
        break;
      case phys::SpectralLawKind::kPower:
        os << "value = " << format_toml_number(law.coefficients[0]) << "\n"
           << "lambda0_um = " << format_toml_number(law.lambda0_um) << "\n"
           << "exponent = " << format_toml_number(law.coefficients[1]) << "\n";
        break;
      case phys::SpectralLawKind::kSigmaGRough:
        os << "sigma_s_um = " << format_toml_number(law.coefficients[0]) << "\n"
           << "lc_um = " << format_toml_number(law.coefficients[1]) << "\n"
           << "scale = " << format_toml_number(law.scale) << "\n";
        break;
      case phys::SpectralLawKind::kSigmaGPolished:
        os << "lc_um = " << format_toml_number(law.coefficients[0]) << "\n"
           << "scale = " << format_toml_number(law.scale) << "\n";
        break;
    }
  }
  return os.str();
}

}  // namespace brdf::io
