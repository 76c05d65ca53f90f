#pragma once
// Minimal CSV tables for the command line: a header row of column names, comma separated
// numeric or text fields, '#' comment lines and blank lines ignored, surrounding whitespace
// trimmed. Quoting is not supported (no field of ours contains a comma).
#include <optional>
#include <string>
#include <vector>

namespace brdf::io {

struct CsvTable {
  std::string source;  // file name ("-" for stdin)
  std::vector<std::string> columns;
  std::vector<std::vector<std::string>> rows;  // raw text fields
  std::vector<int> line_numbers;               // 1-based source line of each row

  // Index of a column, or nullopt.
  std::optional<size_t> find(const std::string& name) const;
  // Index of a required column; throws InputError "FILE: missing column 'x' (header: ...)".
  size_t require(const std::string& name) const;
  // Field as a number; throws InputError "FILE:LINE: field 'x' = 'abc' is not a number"
  // (NaN in the text is rejected too: "... is NaN").
  double number(size_t row, size_t col) const;
  // Location text "FILE:LINE" of a row, for messages.
  std::string where(size_t row) const;
};

// Reads a CSV file ("-" = standard input). Throws InputError for unreadable files, a row
// whose field count differs from the header, or an empty header.
CsvTable read_csv(const std::string& path);
CsvTable parse_csv(const std::string& text, const std::string& source);

// Formats a double with 17 significant digits (round-trip exact); "" for NaN.
std::string format_double(double v);

}  // namespace brdf::io
