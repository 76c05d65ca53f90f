#include "host/envi_header.h"

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "lut/util/input_error.h"

namespace brdf::host {
namespace {

std::string trim(const std::string& s) {
  std::size_t a = 0, b = s.size();
  while (a < b && std::isspace(static_cast<unsigned char>(s[a]))) ++a;
  while (b > a && std::isspace(static_cast<unsigned char>(s[b - 1]))) --b;
  return s.substr(a, b - a);
}

std::string lower(std::string s) {
  for (char& c : s) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

std::string where(const std::string& source, int line) {
  return source + ":" + std::to_string(line);
}

std::size_t parse_size(const std::string& value, const std::string& key, const std::string& at) {
  const std::string v = trim(value);
  char* end = nullptr;
  errno = 0;
  const long long x = std::strtoll(v.c_str(), &end, 10);
  if (v.empty() || end == v.c_str() || *end != '\0' || errno != 0 || x < 0)
    throw InputError(at + ": '" + key + "' = '" + v + "' is not a non-negative integer");
  return static_cast<std::size_t>(x);
}

// One format for every number written to a header: shortest text that reads back exactly.
std::string number_text(double v) {
  char buf[40];
  for (int digits = 6; digits <= 17; ++digits) {
    std::snprintf(buf, sizeof buf, "%.*g", digits, v);
    if (std::strtod(buf, nullptr) == v) break;
  }
  return buf;
}

template <class F>
void put_list(std::ostringstream& o, const char* key, std::size_t n, F&& item) {
  o << key << " = {";
  for (std::size_t i = 0; i < n; ++i) {
    if (i > 0) o << ",";
    if (i % 8 == 0 && n > 8)
      o << "\n  ";
    else if (i > 0)
      o << " ";
    o << item(i);
  }
  o << "}\n";
}

}  // namespace

const char* interleave_name(Interleave i) {
  switch (i) {
    case Interleave::kBsq: return "bsq";
    case Interleave::kBil: return "bil";
    case Interleave::kBip: return "bip";
  }
  return "?";
}

std::size_t envi_data_type_size(EnviDataType t) {
  switch (t) {
    case EnviDataType::kU8: return 1;
    case EnviDataType::kI16:
    case EnviDataType::kU16: return 2;
    case EnviDataType::kI32:
    case EnviDataType::kU32:
    case EnviDataType::kF32: return 4;
    case EnviDataType::kF64: return 8;
  }
  return 0;
}

const char* envi_data_type_name(int code) {
  switch (code) {
    case 1: return "uint8";
    case 2: return "int16";
    case 3: return "int32";
    case 4: return "float32";
    case 5: return "float64";
    case 6: return "complex64";
    case 9: return "complex128";
    case 12: return "uint16";
    case 13: return "uint32";
    case 14: return "int64";
    case 15: return "uint64";
    default: return "unknown";
  }
}

int EnviHeader::line_of(const std::string& key) const {
  for (const auto& [k, l] : key_lines)
    if (k == key) return l;
  return 0;
}

std::optional<std::string> EnviHeader::field(const std::string& key) const {
  for (const auto& [k, v] : extra)
    if (k == key) return v;
  return std::nullopt;
}

std::vector<double> parse_number_list(const std::string& value, const std::string& at) {
  std::string v = trim(value);
  if (!v.empty() && v.front() == '{') v.erase(0, 1);
  if (!v.empty() && v.back() == '}') v.pop_back();
  std::vector<double> out;
  std::stringstream ss(v);
  std::string item;
  while (std::getline(ss, item, ',')) {
    const std::string t = trim(item);
    if (t.empty()) continue;
    char* end = nullptr;
    const double x = std::strtod(t.c_str(), &end);
    if (end == t.c_str() || *end != '\0' || std::isnan(x))
      throw InputError(at + ": list item '" + t + "' is not a number");
    out.push_back(x);
  }
  return out;
}

std::vector<std::string> parse_string_list(const std::string& value) {
  std::string v = trim(value);
  if (!v.empty() && v.front() == '{') v.erase(0, 1);
  if (!v.empty() && v.back() == '}') v.pop_back();
  std::vector<std::string> out;
  std::stringstream ss(v);
  std::string item;
  while (std::getline(ss, item, ',')) out.push_back(trim(item));
  return out;
}

namespace {

// The header's lines, without a trailing '\r' (headers written on Windows).
std::vector<std::string> header_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::stringstream ss(text);
  std::string line;
  while (std::getline(ss, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(line);
  }
  return lines;
}

// A field's value and the line it starts on.
struct FieldValue {
  std::string text;
  int line = 0;
};

// The fields of a header, in order; a braced value may span lines.
class HeaderFields {
 public:
  HeaderFields(const std::vector<std::string>& lines, const std::string& source,
               std::vector<std::pair<std::string, int>>& key_lines)
      : source_(source) {
    for (std::size_t i = 1; i < lines.size(); ++i) {
      const std::string line = trim(lines[i]);
      const int line_no = static_cast<int>(i) + 1;
      if (line.empty() || line[0] == ';') continue;
      const auto eq = line.find('=');
      if (eq == std::string::npos)
        throw InputError(where(source, line_no) + ": expected 'key = value', got '" + line + "'");
      const std::string key = lower(trim(line.substr(0, eq)));
      std::string value = trim(line.substr(eq + 1));
      const bool braced = !value.empty() && value.front() == '{';
      if (braced) i = join_braced_value(lines, i, key, line_no, value);
      check_no_nested_braces(value, braced, key, line_no);
      fields_.push_back({key, {value, line_no}});
      key_lines.push_back({key, line_no});
    }
  }

  const FieldValue* find(const std::string& key) const {
    for (const auto& f : fields_)
      if (f.first == key) return &f.second;
    return nullptr;
  }
  const FieldValue& require(const std::string& key) const {
    const auto* f = find(key);
    if (!f) throw InputError(source_ + ": missing required field '" + key + "'");
    return *f;
  }
  const std::vector<std::pair<std::string, FieldValue>>& all() const { return fields_; }

 private:
  // Appends the lines after `first` up to the closing '}' to `value`; returns the last line's
  // index. Nothing may follow the closing brace: text there would be kept inside the value (a
  // second field run into the line, "{b1, b2}map info = {...}"), which no writer reproduces.
  std::size_t join_braced_value(const std::vector<std::string>& lines, std::size_t first,
                                const std::string& key, int line_no, std::string& value) const {
    std::size_t j = first;
    while (value.find('}') == std::string::npos) {
      if (++j >= lines.size())
        throw InputError(where(source_, line_no) + ": the '{' of '" + key + "' is never closed");
      value += "\n" + trim(lines[j]);
    }
    const std::size_t close = value.find('}');
    if (close + 1 != value.size())
      throw InputError(where(source_, static_cast<int>(j) + 1) + ": text after the '}' of '" + key +
                       "': '" + trim(value.substr(close + 1)) + "'");
    return j;
  }

  // ENVI values do not nest braces: a '{' or '}' inside one ("{a {b}", "x}y") cannot be
  // written back (the rewrite's first '}' would end the value early).
  void check_no_nested_braces(const std::string& value, bool braced, const std::string& key,
                              int line_no) const {
    const std::size_t inner_end = braced ? value.size() - 1 : value.size();
    const std::size_t stray = value.find_first_of("{}", braced ? 1 : 0);
    if (stray >= inner_end) return;
    const auto before = value.begin() + static_cast<std::ptrdiff_t>(stray);
    const int at = line_no + static_cast<int>(std::count(value.begin(), before, '\n'));
    throw InputError(where(source_, at) + ": a '" + std::string(1, value[stray]) +
                     "' inside the value of '" + key + "' (ENVI values do not nest braces)");
  }

  std::string source_;
  std::vector<std::pair<std::string, FieldValue>> fields_;
};

// samples, lines, bands, header offset and data type; the file size they describe must be a
// 64-bit number: a product that wraps (to zero, say) would pass the data file's size check and
// leave every size derived from it wrong.
void read_layout(const HeaderFields& fields, const std::string& source, EnviHeader& h) {
  const auto& samples = fields.require("samples");
  h.samples = parse_size(samples.text, "samples", where(source, samples.line));
  const auto& lines = fields.require("lines");
  h.lines = parse_size(lines.text, "lines", where(source, lines.line));
  const auto& bands = fields.require("bands");
  h.bands = parse_size(bands.text, "bands", where(source, bands.line));
  if (h.samples == 0 || h.bands == 0)
    throw InputError(where(source, h.samples == 0 ? samples.line : bands.line) +
                     ": samples and bands must be positive");
  if (const auto* f = fields.find("header offset"))
    h.header_offset = parse_size(f->text, "header offset", where(source, f->line));

  const auto& data_type = fields.require("data type");
  const std::size_t code = parse_size(data_type.text, "data type", where(source, data_type.line));
  if (envi_data_type_size(static_cast<EnviDataType>(code)) == 0)
    throw InputError(where(source, data_type.line) + ": data type " + std::to_string(code) + " (" +
                     envi_data_type_name(static_cast<int>(code)) +
                     ") is not supported (1, 2, 3, 4, 5, 12, 13 are)");
  h.data_type = static_cast<EnviDataType>(code);
  std::uint64_t bytes = 0;
  if (__builtin_mul_overflow(std::uint64_t{h.samples}, std::uint64_t{h.lines}, &bytes) ||
      __builtin_mul_overflow(bytes, std::uint64_t{h.bands}, &bytes) ||
      __builtin_mul_overflow(bytes, std::uint64_t{h.sample_bytes()}, &bytes) ||
      __builtin_add_overflow(bytes, std::uint64_t{h.header_offset}, &bytes))
    throw InputError(where(source, samples.line) + ": header offset + samples x lines x bands x " +
                     std::to_string(h.sample_bytes()) + " bytes does not fit in 64 bits");
}

// interleave (required) and byte order (0 or 1).
void read_storage_order(const HeaderFields& fields, const std::string& source, EnviHeader& h) {
  const auto& interleave = fields.require("interleave");
  const std::string name = lower(trim(interleave.text));
  if (name == "bsq")
    h.interleave = Interleave::kBsq;
  else if (name == "bil")
    h.interleave = Interleave::kBil;
  else if (name == "bip")
    h.interleave = Interleave::kBip;
  else
    throw InputError(where(source, interleave.line) + ": interleave '" + trim(interleave.text) +
                     "' is not supported (bsq, bil or bip)");

  if (const auto* f = fields.find("byte order")) {
    const std::size_t order = parse_size(f->text, "byte order", where(source, f->line));
    if (order > 1)
      throw InputError(where(source, f->line) + ": byte order " + std::to_string(order) +
                       " is neither 0 (little-endian) nor 1 (big-endian)");
    h.byte_order = static_cast<int>(order);
  }
}

// The factor from the header's wavelength units to um (1 when the units are absent).
double wavelength_unit_in_um(const HeaderFields& fields, const std::string& source) {
  const auto* f = fields.find("wavelength units");
  if (!f) return 1.0;
  const std::string u = lower(trim(f->text));
  if (u == "micrometers" || u == "um" || u == "micrometer" || u == "microns") return 1.0;
  if (u == "nanometers" || u == "nm" || u == "nanometer") return 1e-3;
  if (u == "unknown") return 1.0;
  throw InputError(where(source, f->line) + ": wavelength units '" + trim(f->text) +
                   "' are not supported (Micrometers or Nanometers)");
}

// wavelength and fwhm (in um), gains and offsets: one value per band when present.
void read_band_lists(const HeaderFields& fields, const std::string& source, EnviHeader& h) {
  const double to_um = wavelength_unit_in_um(fields, source);
  auto band_list = [&](const std::string& key, std::vector<double>& out) {
    if (const auto* f = fields.find(key)) {
      out = parse_number_list(f->text, where(source, f->line));
      if (out.size() != h.bands)
        throw InputError(where(source, f->line) + ": '" + key + "' has " +
                         std::to_string(out.size()) +
                         " values, the header says bands = " + std::to_string(h.bands));
    }
  };
  band_list("wavelength", h.wavelength_um);
  band_list("fwhm", h.fwhm_um);
  for (double& w : h.wavelength_um) w *= to_um;
  for (double& w : h.fwhm_um) w *= to_um;
  band_list("data gain values", h.data_gain);
  band_list("data offset values", h.data_offset);
}

// band names, the description (braces removed) and every field this reader does not interpret
// (kept, in order, for the rewrite).
void read_texts_and_extras(const HeaderFields& fields, EnviHeader& h) {
  if (const auto* f = fields.find("band names")) h.band_names = parse_string_list(f->text);
  if (const auto* f = fields.find("description")) {
    std::string d = trim(f->text);
    if (!d.empty() && d.front() == '{') d.erase(0, 1);
    if (!d.empty() && d.back() == '}') d.pop_back();
    h.description = trim(d);
  }
  static const char* kKnown[] = {"samples",
                                 "lines",
                                 "bands",
                                 "header offset",
                                 "data type",
                                 "interleave",
                                 "byte order",
                                 "wavelength units",
                                 "wavelength",
                                 "fwhm",
                                 "data gain values",
                                 "data offset values",
                                 "band names",
                                 "description",
                                 "file type"};
  for (const auto& [key, v] : fields.all()) {
    if (std::find(std::begin(kKnown), std::end(kKnown), key) != std::end(kKnown)) continue;
    h.extra.push_back({key, v.text});
  }
}

}  // namespace

EnviHeader parse_envi_header(const std::string& text, const std::string& source) {
  EnviHeader h;
  h.path = source;
  const std::vector<std::string> lines = header_lines(text);
  if (lines.empty() || trim(lines[0]) != "ENVI")
    throw InputError(where(source, 1) + ": not an ENVI header (the first line must be 'ENVI')");
  const HeaderFields fields(lines, source, h.key_lines);
  read_layout(fields, source, h);
  read_storage_order(fields, source, h);
  read_band_lists(fields, source, h);
  read_texts_and_extras(fields, h);
  return h;
}

EnviHeader read_envi_header(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the ENVI header (" + std::strerror(errno) + ")");
  std::stringstream ss;
  ss << in.rdbuf();
  return parse_envi_header(ss.str(), path);
}

std::string format_envi_header(const EnviHeader& h) {
  std::ostringstream o;
  o << "ENVI\n";
  if (!h.description.empty()) o << "description = {" << h.description << "}\n";
  o << "samples = " << h.samples << "\nlines = " << h.lines << "\nbands = " << h.bands << "\n";
  o << "header offset = " << h.header_offset << "\nfile type = ENVI Standard\n";
  o << "data type = " << static_cast<int>(h.data_type) << "\n";
  o << "interleave = " << interleave_name(h.interleave) << "\n";
  o << "byte order = " << h.byte_order << "\n";
  if (!h.band_names.empty())
    put_list(o, "band names", h.band_names.size(), [&](std::size_t i) { return h.band_names[i]; });
  if (!h.wavelength_um.empty()) {
    o << "wavelength units = Micrometers\n";
    put_list(o, "wavelength", h.wavelength_um.size(),
             [&](std::size_t i) { return number_text(h.wavelength_um[i]); });
  }
  if (!h.fwhm_um.empty())
    put_list(o, "fwhm", h.fwhm_um.size(), [&](std::size_t i) { return number_text(h.fwhm_um[i]); });
  if (!h.data_gain.empty())
    put_list(o, "data gain values", h.data_gain.size(),
             [&](std::size_t i) { return number_text(h.data_gain[i]); });
  if (!h.data_offset.empty())
    put_list(o, "data offset values", h.data_offset.size(),
             [&](std::size_t i) { return number_text(h.data_offset[i]); });
  for (const auto& [k, v] : h.extra) o << k << " = " << v << "\n";
  return o.str();
}

void write_envi_header(const std::string& path, const EnviHeader& h) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out)
      throw InputError(path + ": cannot write the ENVI header (" + std::strerror(errno) + ")");
    out << format_envi_header(h);
    out.flush();
    if (!out) throw InputError(path + ": write failed (" + std::strerror(errno) + ")");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path + ": cannot rename the header into place (" + ec.message() + ")");
}

std::string header_path_for(const std::string& p) {
  namespace fs = std::filesystem;
  if (p.size() > 4 && lower(p.substr(p.size() - 4)) == ".hdr") {
    if (!fs::exists(p)) throw InputError(p + ": no such ENVI header");
    return p;
  }
  const std::string replaced = fs::path(p).replace_extension(".hdr").string();
  if (fs::exists(replaced)) return replaced;
  if (fs::exists(p + ".hdr")) return p + ".hdr";
  throw InputError(p + ": no ENVI header beside it (looked for " + replaced + " and " + p +
                   ".hdr)");
}

std::string data_path_for(const std::string& header) {
  namespace fs = std::filesystem;
  const std::string stem = header.substr(0, header.size() - 4);
  if (fs::is_regular_file(stem)) return stem;
  for (const char* ext : {".bil", ".bip", ".bsq", ".img", ".dat", ".raw"})
    if (fs::is_regular_file(stem + ext)) return stem + ext;
  throw InputError(header + ": no data file beside the header (looked for " + stem +
                   " with no extension and .bil .bip .bsq .img .dat .raw)");
}

}  // namespace brdf::host
