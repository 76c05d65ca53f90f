#include "lut/io/nk_yaml.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <sstream>
#include <utility>
#include <vector>

#include "lut/physics/errors.h"

namespace brdf::io {

using phys::InputError;

namespace {

// Grid points of the parse-time screen of a dispersion formula (see screen_formula).
constexpr int kFormulaScreenPoints = 513;

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";  // not "-nan": the sign of a NaN carries no meaning
  std::ostringstream os;
  os << v;
  return os.str();
}

// "SRC:LINE" for a node whose position is known, else "SRC".
std::string location(const std::string& source, const YAML::Mark& mark) {
  if (mark.is_null() || mark.line < 0) return source;
  return source + ":" + std::to_string(mark.line + 1);
}

bool is_blank(char c) { return c == ' ' || c == '\t' || c == '\r'; }

std::vector<std::string> split_whitespace(const std::string& s) {
  std::vector<std::string> out;
  size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && is_blank(s[i])) ++i;
    const size_t start = i;
    while (i < s.size() && !is_blank(s[i])) ++i;
    if (i > start) out.push_back(s.substr(start, i - start));
  }
  return out;
}

enum class NumberParse { kOk, kNotANumber, kNotFinite };

// A whole token as a double, locale-independent ("1.290E+00", "1e+07", "+0.5").
NumberParse parse_number(const std::string& token, double& value) {
  const char* first = token.data();
  const char* last = token.data() + token.size();
  // from_chars does not take a leading '+'; a sign followed by another sign stays an error.
  if (first != last && *first == '+' && first + 1 != last && first[1] != '-' && first[1] != '+')
    ++first;
  const auto [ptr, ec] = std::from_chars(first, last, value);
  if (ptr != last || first == last) return NumberParse::kNotANumber;
  if (ec == std::errc::result_out_of_range) return NumberParse::kNotFinite;
  if (ec != std::errc()) return NumberParse::kNotANumber;
  if (!std::isfinite(value)) return NumberParse::kNotFinite;
  return NumberParse::kOk;
}

double require_number(const std::string& token, const std::string& where) {
  double v = 0.0;
  switch (parse_number(token, v)) {
    case NumberParse::kOk: return v;
    case NumberParse::kNotFinite:
      throw InputError(where + "'" + token + "' is not a finite number");
    case NumberParse::kNotANumber: break;
  }
  throw InputError(where + "'" + token + "' is not a number");
}

// A number list written as one string ("0.21 6.7") or, equivalently, as a YAML list.
std::vector<std::string> list_tokens(const YAML::Node& node, const std::string& where,
                                     const std::string& key) {
  if (node.IsScalar()) return split_whitespace(node.Scalar());
  if (node.IsSequence()) {
    std::vector<std::string> out;
    for (const auto& item : node) {
      if (!item.IsScalar()) throw InputError(where + ": " + key + " is not a list of numbers");
      for (auto& t : split_whitespace(item.Scalar())) out.push_back(std::move(t));
    }
    return out;
  }
  throw InputError(where + ": " + key + " is not a list of numbers");
}

// Keys of a mapping, refusing a key given twice (yaml-cpp would silently keep one of them).
std::map<std::string, YAML::Node> mapping_entries(const YAML::Node& map,
                                                  const std::string& source) {
  std::map<std::string, YAML::Node> out;
  for (const auto& kv : map) {
    if (!kv.first.IsScalar()) continue;
    const std::string key = kv.first.Scalar();
    if (!out.emplace(key, kv.second).second)
      throw InputError(location(source, kv.first.Mark()) + ": key '" + key + "' appears twice");
  }
  return out;
}

const YAML::Node* find_entry(const std::map<std::string, YAML::Node>& m, const std::string& key) {
  auto it = m.find(key);
  return it == m.end() ? nullptr : &it->second;
}

// Highest coefficient index each formula uses (database document "Dispersion formulas").
int coefficients_used(int formula_type) {
  switch (formula_type) {
    case 1:  // Sellmeier, C1 + 8 pole terms
    case 2:  // Sellmeier-2
    case 3:  // polynomial
    case 4:  // RefractiveIndex.INFO
      return 17;
    case 5:  // Cauchy, C1 + 5 terms
    case 6:  // gases
      return 11;
    case 7:  // Herzberger
    case 9:  // exotic
      return 6;
    case 8:  // retro
      return 4;
    default: return 0;
  }
}

struct Column {
  phys::TabulatedColumn table;
  int block = 0;  // 1-based DATA block it came from; 0 = none
  std::string type;
};

struct BlockContext {
  std::string source;
  int block = 0;
  std::string type;
  YAML::Mark mark;  // the block's position
  std::string prefix(const YAML::Mark& m) const {
    return location(source, m) + ": DATA block " + std::to_string(block) + " (" + type + ")";
  }
  std::string prefix() const { return prefix(mark); }
};

// Rows of a `tabulated n`, `tabulated k` or `tabulated nk` data block. `columns` names the
// quantities after the wavelength: {"n"}, {"k"} or {"n", "k"}.
std::vector<phys::TabulatedColumn> parse_table(const BlockContext& ctx, const YAML::Node& data,
                                               const std::string& text,
                                               const std::vector<std::string>& columns) {
  // File line of data line 1, known for a literal block scalar ("data: |"): yaml-cpp marks the
  // '|' indicator and a literal block keeps every line, so data line L sits L lines below it.
  int first_file_line = -1;
  const YAML::Mark m = data.Mark();
  if (!m.is_null() && m.pos >= 0 && static_cast<size_t>(m.pos) < text.size() &&
      text[static_cast<size_t>(m.pos)] == '|')
    first_file_line = m.line + 2;

  std::string expected = "wavelength_um";
  for (const auto& c : columns) expected += " " + c;
  const size_t ncols = columns.size() + 1;

  std::vector<phys::TabulatedColumn> out(columns.size());
  const std::string& body = data.Scalar();
  std::string previous_wavelength_token;
  int previous_line = 0;
  int data_line = 0;
  size_t pos = 0;
  while (pos < body.size()) {
    size_t end = body.find('\n', pos);
    if (end == std::string::npos) end = body.size();
    const std::string line = body.substr(pos, end - pos);
    pos = end + 1;
    ++data_line;
    const auto tokens = split_whitespace(line);
    if (tokens.empty()) continue;  // blank line

    const std::string where =
        (first_file_line > 0 ? ctx.source + ":" + std::to_string(first_file_line + data_line - 1)
                             : ctx.source) +
        ": DATA block " + std::to_string(ctx.block) + " (" + ctx.type + "), data line " +
        std::to_string(data_line) + ": ";
    if (tokens.size() != ncols)
      throw InputError(where + "expected " + std::to_string(ncols) + " numbers (" + expected +
                       "), found " + std::to_string(tokens.size()));
    std::array<double, 3> v{};  // wavelength and at most two quantities
    for (size_t i = 0; i < ncols; ++i) v.at(i) = require_number(tokens[i], where);

    if (!(v[0] > 0.0)) throw InputError(where + "wavelength " + tokens[0] + " um is not positive");
    if (previous_line > 0 && v[0] < out[0].wavelength_um.back())
      throw InputError(where + "wavelength " + tokens[0] + " um is less than " +
                       previous_wavelength_token + " um on data line " +
                       std::to_string(previous_line) + " (wavelengths must not decrease)");
    for (size_t c = 0; c < columns.size(); ++c) {
      const double value = v[c + 1];
      // A passive medium has n > 0; kappa >= 0 is the sign convention of n + i*kappa (a
      // negative kappa would be a gain medium, or data written for the n - i*kappa convention).
      if (columns[c] == "n" && !(value > 0.0))
        throw InputError(where + "n = " + tokens[c + 1] + " is not positive");
      if (columns[c] == "k" && value < 0.0)
        throw InputError(where + "k = " + tokens[c + 1] +
                         " is negative (kappa >= 0 in the n + i*kappa convention)");
      out[c].wavelength_um.push_back(v[0]);
      out[c].value.push_back(value);
    }
    previous_wavelength_token = tokens[0];
    previous_line = data_line;
  }
  if (previous_line == 0) throw InputError(ctx.prefix() + ": no data rows");
  return out;
}

// A formula whose n^2 goes negative, or that has a pole, inside its declared wavelength_range
// would hand NaN or inf to the Fresnel equations without a word. Evaluate it on a uniform grid
// (endpoints included) and refuse the file if any point is not a finite positive n. This is a
// screen, not a proof: a region narrower than the grid step, (max - min)/512, can slip through.
void screen_formula(const BlockContext& ctx, const phys::DispersionFormula& f,
                    const std::string& range_text) {
  for (int i = 0; i < kFormulaScreenPoints; ++i) {
    const double u = static_cast<double>(i) / (kFormulaScreenPoints - 1);
    const double wl = i == kFormulaScreenPoints - 1
                          ? f.max_wavelength_um
                          : f.min_wavelength_um + u * (f.max_wavelength_um - f.min_wavelength_um);
    const double n = phys::evaluate_dispersion_formula(f, wl);
    if (!(std::isfinite(n) && n > 0.0))
      throw InputError(ctx.prefix() + ": n = " + format_number(n) + " at " + format_number(wl) +
                       " um is not a finite positive index (wavelength_range " + range_text + ")");
  }
}

phys::DispersionFormula parse_formula(const BlockContext& ctx, int formula_type,
                                      const std::map<std::string, YAML::Node>& entries) {
  phys::DispersionFormula f;
  f.type = formula_type;

  const YAML::Node* range = find_entry(entries, "wavelength_range");
  if (!range) throw InputError(ctx.prefix() + " has no wavelength_range");
  const std::string range_where = ctx.prefix(range->Mark());
  const auto range_tokens = list_tokens(*range, range_where, "wavelength_range");
  std::string range_text;
  for (const auto& t : range_tokens) range_text += (range_text.empty() ? "" : " ") + t;
  if (range_tokens.size() != 2)
    throw InputError(range_where + ": wavelength_range '" + range_text +
                     "' is not two numbers (min max, um)");
  f.min_wavelength_um = require_number(range_tokens[0], range_where + ": wavelength_range: ");
  f.max_wavelength_um = require_number(range_tokens[1], range_where + ": wavelength_range: ");
  if (!(f.min_wavelength_um > 0.0 && f.min_wavelength_um < f.max_wavelength_um))
    throw InputError(range_where + ": wavelength_range '" + range_text +
                     "' does not satisfy 0 < min < max");

  const YAML::Node* coeffs = find_entry(entries, "coefficients");
  if (!coeffs) throw InputError(ctx.prefix() + " has no coefficients");
  const std::string coeff_where = ctx.prefix(coeffs->Mark());
  const auto coeff_tokens = list_tokens(*coeffs, coeff_where, "coefficients");
  if (coeff_tokens.empty()) throw InputError(coeff_where + ": coefficients is empty");
  for (const auto& t : coeff_tokens)
    f.coefficients.push_back(require_number(t, coeff_where + ": coefficients: "));
  // Coefficients past the formula's last one would be ignored; a nonzero one means the file
  // was written for another formula type.
  const size_t used = static_cast<size_t>(coefficients_used(formula_type));
  for (size_t i = used; i < f.coefficients.size(); ++i)
    if (f.coefficients[i] != 0.0)
      throw InputError(coeff_where + ": formula " + std::to_string(formula_type) + " uses C1..C" +
                       std::to_string(used) + ", but C" + std::to_string(i + 1) + " = " +
                       coeff_tokens[i] + " is given");
  f.coefficients.resize(std::min(f.coefficients.size(), used));

  screen_formula(ctx, f, range_text);
  return f;
}

// "formula N" with N = 1..9 -> N; anything else -> 0.
int formula_number(const std::string& type) {
  static const std::string kPrefix = "formula ";
  if (type.size() != kPrefix.size() + 1 || type.compare(0, kPrefix.size(), kPrefix) != 0) return 0;
  const char c = type.back();
  return (c >= '1' && c <= '9') ? c - '0' : 0;
}

std::string text_entry(const std::map<std::string, YAML::Node>& top, const std::string& key,
                       const std::string& source) {
  const YAML::Node* node = find_entry(top, key);
  if (!node || node->IsNull()) return "";
  if (!node->IsScalar())
    throw InputError(location(source, node->Mark()) + ": " + key + " is not text");
  return node->Scalar();
}

std::optional<double> temperature_entry(const std::map<std::string, YAML::Node>& top,
                                        const std::string& source) {
  const YAML::Node* cond = find_entry(top, "CONDITIONS");
  if (!cond || !cond->IsMap()) return std::nullopt;
  const auto entries = mapping_entries(*cond, source);
  const YAML::Node* t = find_entry(entries, "temperature");
  if (!t) return std::nullopt;
  const std::string where = location(source, t->Mark()) + ": CONDITIONS temperature ";
  if (!t->IsScalar()) throw InputError(where + "is not a number");
  const double kelvin = require_number(t->Scalar(), where);
  if (!(kelvin > 0.0)) throw InputError(where + t->Scalar() + " K is not positive");
  return kelvin;
}

// The document's root; YAML syntax errors name the line and column.
YAML::Node load_yaml_root(const std::string& text, const std::string& source) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    const std::string where = e.mark.is_null() ? source
                                               : source + ":" + std::to_string(e.mark.line + 1) +
                                                     ":" + std::to_string(e.mark.column + 1);
    throw InputError(where + ": not valid YAML: " + e.msg);
  }
  if (!root.IsDefined() || root.IsNull())
    throw InputError(source +
                     ": empty file (expected a refractiveindex.info YAML file with a DATA list)");
  if (!root.IsMap())
    throw InputError(source + ": not a refractiveindex.info file (the top level is not a mapping)");
  return root;
}

// What the DATA blocks give: n from one block (a table or a formula), k from at most one.
struct IndexBlocks {
  Column n_column, k_column;
  phys::DispersionFormula n_formula;
  int n_block = 0;  // block giving n (table or formula)
  std::string n_type;
};

// One DATA block (1-based `block`) into `blocks`; each of n and k may be given once.
void read_data_block(const YAML::Node& entry, int block, const std::string& text,
                     const std::string& source, IndexBlocks& blocks) {
  BlockContext ctx{source, block, "", entry.Mark()};
  const std::string block_where =
      location(source, entry.Mark()) + ": DATA block " + std::to_string(block);
  if (!entry.IsMap()) throw InputError(block_where + " is not a mapping with a type");
  const auto entries = mapping_entries(entry, source);
  const YAML::Node* type_node = find_entry(entries, "type");
  if (!type_node || !type_node->IsScalar()) throw InputError(block_where + " has no type");
  ctx.type = type_node->Scalar();

  const bool gives_n =
      ctx.type == "tabulated nk" || ctx.type == "tabulated n" || formula_number(ctx.type) != 0;
  const bool gives_k = ctx.type == "tabulated nk" || ctx.type == "tabulated k";
  if (!gives_n && !gives_k)
    throw InputError(location(source, type_node->Mark()) + ": DATA block " + std::to_string(block) +
                     ": unknown type '" + ctx.type +
                     "' (known: tabulated nk, tabulated n, tabulated k, formula 1 to formula 9)");
  if (gives_n && blocks.n_block != 0)
    throw InputError(ctx.prefix() + ": n is already given by DATA block " +
                     std::to_string(blocks.n_block) + " (" + blocks.n_type + ")");
  if (gives_k && blocks.k_column.block != 0)
    throw InputError(ctx.prefix() + ": k is already given by DATA block " +
                     std::to_string(blocks.k_column.block) + " (" + blocks.k_column.type + ")");

  if (const int formula = formula_number(ctx.type)) {
    blocks.n_formula = parse_formula(ctx, formula, entries);
  } else {
    const YAML::Node* rows = find_entry(entries, "data");
    if (!rows) throw InputError(ctx.prefix() + " has no data");
    if (!rows->IsScalar())
      throw InputError(ctx.prefix(rows->Mark()) + ": data is not a text block of rows");
    std::vector<std::string> columns;
    if (gives_n) columns.push_back("n");
    if (gives_k) columns.push_back("k");
    auto tables = parse_table(ctx, *rows, text, columns);
    if (gives_n) blocks.n_column.table = std::move(tables.front());
    if (gives_k) blocks.k_column.table = std::move(tables.back());
  }
  if (gives_n) {
    blocks.n_block = block;
    blocks.n_type = ctx.type;
    blocks.n_column.block = block;
    blocks.n_column.type = ctx.type;
  }
  if (gives_k) {
    blocks.k_column.block = block;
    blocks.k_column.type = ctx.type;
  }
}

// n and k from different blocks must share some wavelengths.
void check_n_k_overlap(const IndexBlocks& blocks, const std::string& source) {
  if (blocks.k_column.block == 0 || blocks.k_column.block == blocks.n_block) return;
  const bool n_formula = blocks.n_formula.type != 0;
  const double n_lo =
      n_formula ? blocks.n_formula.min_wavelength_um : blocks.n_column.table.wavelength_um.front();
  const double n_hi =
      n_formula ? blocks.n_formula.max_wavelength_um : blocks.n_column.table.wavelength_um.back();
  const double k_lo = blocks.k_column.table.wavelength_um.front(),
               k_hi = blocks.k_column.table.wavelength_um.back();
  if (std::max(n_lo, k_lo) > std::min(n_hi, k_hi))
    throw InputError(source + ": n (DATA block " + std::to_string(blocks.n_block) + ", " +
                     format_number(n_lo) + " to " + format_number(n_hi) +
                     " um) and k (DATA block " + std::to_string(blocks.k_column.block) + ", " +
                     format_number(k_lo) + " to " + format_number(k_hi) +
                     " um) do not overlap in wavelength");
}

}  // namespace

NkFile parse_nk_yaml(const std::string& text, const std::string& source) {
  const YAML::Node root = load_yaml_root(text, source);
  NkFile out;
  out.source = source;
  const auto top = mapping_entries(root, source);
  out.references = text_entry(top, "REFERENCES", source);
  out.comments = text_entry(top, "COMMENTS", source);
  out.temperature_K = temperature_entry(top, source);

  const YAML::Node* data = find_entry(top, "DATA");
  if (!data) throw InputError(source + ": no DATA (the list of tabulated or formula n, k blocks)");
  if (!data->IsSequence())
    throw InputError(location(source, data->Mark()) + ": DATA is not a list");
  if (data->size() == 0) throw InputError(location(source, data->Mark()) + ": DATA list is empty");

  IndexBlocks blocks;
  int block = 0;
  for (const auto& entry : *data) read_data_block(entry, ++block, text, source, blocks);
  if (blocks.n_block == 0)
    throw InputError(source + ": no n data (DATA has only a " + blocks.k_column.type + " block)");
  check_n_k_overlap(blocks, source);

  out.n_type = blocks.n_type;
  out.has_k = blocks.k_column.block != 0;
  out.index = phys::RefractiveIndex::from_data(source, std::move(blocks.n_column.table),
                                               std::move(blocks.n_formula),
                                               std::move(blocks.k_column.table));
  return out;
}

NkFile read_nk_file(const std::string& path) {
  struct Closer {
    void operator()(std::FILE* fp) const { std::fclose(fp); }
  };
  errno = 0;
  const std::unique_ptr<std::FILE, Closer> f(std::fopen(path.c_str(), "rb"));
  if (!f) throw InputError(path + ": cannot open (" + std::strerror(errno) + ")");
  std::string text;
  char buf[65536];
  size_t got = 0;
  while ((got = std::fread(buf, 1, sizeof buf, f.get())) > 0) text.append(buf, got);
  if (std::ferror(f.get())) throw InputError(path + ": cannot read (" + std::strerror(errno) + ")");
  return parse_nk_yaml(text, path);
}

phys::RefractiveIndex read_nk_yaml(const std::string& path) { return read_nk_file(path).index; }

}  // namespace brdf::io
