#include "lut/io/csv.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <sstream>

#include "lut/physics/errors.h"

namespace brdf::io {

using phys::InputError;

namespace {

std::string trim(const std::string& s) {
  size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return s.substr(a, b - a);
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : line) {
    if (c == ',') {
      out.push_back(trim(cur));
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(trim(cur));
  return out;
}

}  // namespace

std::optional<size_t> CsvTable::find(const std::string& name) const {
  for (size_t i = 0; i < columns.size(); ++i)
    if (columns[i] == name) return i;
  return std::nullopt;
}

size_t CsvTable::require(const std::string& name) const {
  if (auto i = find(name)) return *i;
  std::string header;
  for (const auto& c : columns) header += (header.empty() ? "" : ",") + c;
  throw InputError(source + ": missing column '" + name + "' (header: " + header + ")");
}

std::string CsvTable::where(size_t row) const {
  return source + ":" + std::to_string(line_numbers.at(row));
}

double CsvTable::number(size_t row, size_t col) const {
  const std::string& text = rows.at(row).at(col);
  const std::string field = "field '" + columns.at(col) + "'";
  if (text.empty()) throw InputError(where(row) + ": " + field + " is empty");
  const char* begin = text.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin || *end != '\0')
    throw InputError(where(row) + ": " + field + " = '" + text + "' is not a number");
  if (std::isnan(v)) throw InputError(where(row) + ": " + field + " is NaN");
  if (errno == ERANGE && std::isinf(v))
    throw InputError(where(row) + ": " + field + " = '" + text + "' overflows a double");
  return v;
}

CsvTable parse_csv(const std::string& text, const std::string& source) {
  CsvTable t;
  t.source = source;
  std::istringstream in(text);
  std::string line;
  int lineno = 0;
  while (std::getline(in, line)) {
    ++lineno;
    const std::string s = trim(line);
    if (s.empty() || s[0] == '#') continue;
    auto fields = split(s);
    if (t.columns.empty()) {
      for (const auto& f : fields)
        if (f.empty())
          throw InputError(source + ":" + std::to_string(lineno) + ": empty column name in header");
      t.columns = std::move(fields);
      continue;
    }
    if (fields.size() != t.columns.size())
      throw InputError(source + ":" + std::to_string(lineno) + ": " +
                       std::to_string(fields.size()) + " fields, header has " +
                       std::to_string(t.columns.size()));
    t.rows.push_back(std::move(fields));
    t.line_numbers.push_back(lineno);
  }
  if (t.columns.empty()) throw InputError(source + ": no header row");
  return t;
}

CsvTable read_csv(const std::string& path) {
  std::ostringstream buf;
  if (path == "-") {
    buf << std::cin.rdbuf();
  } else {
    std::ifstream f(path, std::ios::binary);
    if (!f) throw InputError(path + ": cannot open (" + std::strerror(errno) + ")");
    buf << f.rdbuf();
  }
  return parse_csv(buf.str(), path);
}

std::string format_double(double v) {
  if (std::isnan(v)) return "";
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}

}  // namespace brdf::io
