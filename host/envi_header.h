#pragma once
// ENVI header files (.hdr): reading with line-accurate messages, and writing with full
// metadata (the fields GDAL's ENVI driver and Spectral Python read).
//
// Format: the first line is "ENVI"; then "key = value" lines, keys case-insensitive; a value
// that opens a brace "{" continues over lines up to the matching "}"; lines starting with ';'
// are comments. Lists are comma separated inside braces.
//
// The fields this harness uses:
//   samples, lines, bands, header offset, data type, interleave, byte order   (required except
//       header offset = 0 and byte order = 0 by default)
//   wavelength, fwhm, wavelength units (Micrometers / um / Nanometers / nm; converted to um)
//   data gain values, data offset values   counts -> radiance: L = gain_b * count + offset_b
//   band names, description, data ignore value, and any other field (kept in order, verbatim).
// Data types (ENVI codes): 1 uint8, 2 int16, 3 int32, 4 float32, 5 float64, 12 uint16,
// 13 uint32; cube inputs accept 2, 12 (counts or radiance with gain/offset) and 4, 5 (radiance).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace brdf::host {

enum class Interleave { kBsq, kBil, kBip };
const char* interleave_name(Interleave i);  // "bsq", "bil", "bip"

// ENVI data type codes.
enum class EnviDataType : int {
  kU8 = 1,
  kI16 = 2,
  kI32 = 3,
  kF32 = 4,
  kF64 = 5,
  kU16 = 12,
  kU32 = 13,
};
std::size_t envi_data_type_size(EnviDataType t);  // 0 for an unknown code
const char* envi_data_type_name(int code);        // "uint16", ... or "unknown"

struct EnviHeader {
  std::string path;  // where it was read from (for messages); empty when built in memory
  std::size_t samples = 0, lines = 0, bands = 0;
  std::size_t header_offset = 0;
  EnviDataType data_type = EnviDataType::kF32;
  Interleave interleave = Interleave::kBil;
  int byte_order = 0;  // 0 little-endian, 1 big-endian
  std::string description;
  std::vector<double> wavelength_um, fwhm_um;  // empty when absent
  std::vector<std::string> band_names;
  std::vector<double> data_gain, data_offset;  // empty when absent
  // Every other field, in file order: key (lower case) -> raw value (braces kept).
  std::vector<std::pair<std::string, std::string>> extra;

  // Source line number of a field (1-based; 0 if absent or built in memory).
  int line_of(const std::string& key) const;
  // An extra field's raw value.
  std::optional<std::string> field(const std::string& key) const;

  std::size_t sample_bytes() const { return envi_data_type_size(data_type); }
  std::uint64_t data_bytes() const {
    return std::uint64_t{samples} * lines * bands * sample_bytes();
  }

  std::vector<std::pair<std::string, int>> key_lines;  // key -> source line
};

// Reads and validates a header. Throws InputError "FILE:LINE: what" for: a missing
// "ENVI" first line, an unterminated brace, a missing required field, a non-integer size, an
// unsupported interleave or data type code, a wavelength/fwhm list whose length is not `bands`,
// unknown wavelength units.
EnviHeader read_envi_header(const std::string& path);
EnviHeader parse_envi_header(const std::string& text, const std::string& source);

// "{a, b, c}" -> numbers; throws InputError naming `where` for a non-number.
std::vector<double> parse_number_list(const std::string& value, const std::string& where);
std::vector<std::string> parse_string_list(const std::string& value);

// The header text (ENVI first line, the standard fields, wavelength in Micrometers with
// 9 significant digits, then `extra` verbatim).
std::string format_envi_header(const EnviHeader& h);
// Writes through a temporary file and rename. Throws InputError naming the path on failure.
void write_envi_header(const std::string& path, const EnviHeader& h);

// The header that belongs to a data file: "X.hdr" beside "X.bil" (or "X.bil.hdr"), or the
// path itself when it ends in ".hdr". Throws InputError when none exists.
std::string header_path_for(const std::string& data_or_header_path);
// The data file that belongs to a header: tries the header name without ".hdr", then with
// .bil/.bip/.bsq/.img/.dat/.raw. Throws InputError when none exists.
std::string data_path_for(const std::string& header_path);

}  // namespace brdf::host
