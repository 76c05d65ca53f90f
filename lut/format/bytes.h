#pragma once
// Little-endian encoding of fixed-width values, and a bounds-checked reader/writer for the
// structured sections of a table file. Standard library only (linked by the firmware).
//
// Every multi-byte value in a table file is little-endian, whatever the host. Floats are
// IEEE-754 binary32/binary64 bit patterns. Strings are a u32 byte count then the bytes (UTF-8,
// no terminator). Reading past the end of a section throws FormatError naming the section,
// the offset and what was being read: a truncated or inconsistent section is never read
// out of bounds.
#include <bit>
#include <cstdint>
#include <cstring>
#include <limits>
#include <span>
#include <string>
#include <type_traits>
#include <vector>

#include "lut/format/errors.h"

namespace brdf::lut {

static_assert(std::numeric_limits<float>::is_iec559 && std::numeric_limits<double>::is_iec559,
              "the table format stores IEEE-754 floats");

// The unsigned integer of the same width as T (T integral or floating point).
template <class T>
using bits_of_t = std::conditional_t<
    sizeof(T) == 1, std::uint8_t,
    std::conditional_t<sizeof(T) == 2, std::uint16_t,
                       std::conditional_t<sizeof(T) == 4, std::uint32_t, std::uint64_t>>>;

template <class T>
concept Scalar = std::is_arithmetic_v<T> && !std::is_same_v<T, bool>;

// Writes `v` at `out` as sizeof(T) little-endian bytes.
template <Scalar T>
void store_le(std::uint8_t* out, T v) {
  const auto u = std::bit_cast<bits_of_t<T>>(v);
  for (std::size_t i = 0; i < sizeof(T); ++i)
    out[i] = static_cast<std::uint8_t>((static_cast<std::uint64_t>(u) >> (8 * i)) & 0xFFu);
}

// Reads sizeof(T) little-endian bytes at `in`.
template <Scalar T>
T load_le(const std::uint8_t* in) {
  std::uint64_t u = 0;
  for (std::size_t i = 0; i < sizeof(T); ++i) u |= static_cast<std::uint64_t>(in[i]) << (8 * i);
  return std::bit_cast<T>(static_cast<bits_of_t<T>>(u));
}

// Appends values to a growing byte buffer.
class ByteWriter {
 public:
  template <Scalar T>
  void put(T v) {
    const std::size_t at = bytes_.size();
    bytes_.resize(at + sizeof(T));
    store_le(bytes_.data() + at, v);
  }
  void put_string(const std::string& s) {
    put(static_cast<std::uint32_t>(s.size()));
    bytes_.insert(bytes_.end(), s.begin(), s.end());
  }
  template <Scalar T>
  void put_array(std::span<const T> values) {
    for (const T v : values) put(v);
  }
  const std::vector<std::uint8_t>& bytes() const { return bytes_; }
  std::vector<std::uint8_t> take() { return std::move(bytes_); }

 private:
  std::vector<std::uint8_t> bytes_;
};

// Reads values from one section's bytes, in order, with bounds checks.
class ByteReader {
 public:
  ByteReader(std::span<const std::uint8_t> bytes, std::string section)
      : bytes_(bytes), section_(std::move(section)) {}

  template <Scalar T>
  T get(const char* what) {
    need(sizeof(T), what);
    const T v = load_le<T>(bytes_.data() + pos_);
    pos_ += sizeof(T);
    return v;
  }
  std::string get_string(const char* what) {
    const auto n = get<std::uint32_t>(what);
    need(n, what);
    std::string s(reinterpret_cast<const char*>(bytes_.data() + pos_), n);
    pos_ += n;
    return s;
  }
  template <Scalar T>
  std::vector<T> get_array(std::size_t count, const char* what) {
    if (count > remaining() / sizeof(T)) fail(what, count * sizeof(T));
    std::vector<T> out(count);
    for (std::size_t i = 0; i < count; ++i)
      out[i] = load_le<T>(bytes_.data() + pos_ + i * sizeof(T));
    pos_ += count * sizeof(T);
    return out;
  }
  std::size_t position() const { return pos_; }
  std::size_t remaining() const { return bytes_.size() - pos_; }
  // Every byte of a structured section must be consumed: trailing bytes mean a writer and
  // reader that disagree about the layout.
  void expect_end() const {
    if (pos_ != bytes_.size())
      throw FormatError("section '" + section_ + "': " + std::to_string(bytes_.size() - pos_) +
                        " unexpected trailing bytes at offset " + std::to_string(pos_));
  }
  const std::string& section() const { return section_; }

 private:
  void need(std::size_t n, const char* what) const {
    if (n > remaining()) fail(what, n);
  }
  [[noreturn]] void fail(const char* what, std::size_t n) const {
    throw FormatError("section '" + section_ + "': truncated reading " + what + " (" +
                      std::to_string(n) + " bytes at offset " + std::to_string(pos_) + ", " +
                      std::to_string(remaining()) + " left)");
  }
  std::span<const std::uint8_t> bytes_;
  std::string section_;
  std::size_t pos_ = 0;
};

// Bytes as lowercase hexadecimal, two digits each (key ids, digests in messages and key files).
inline std::string hex_lower(std::span<const std::uint8_t> bytes) {
  static constexpr char kDigits[] = "0123456789abcdef";
  std::string s;
  s.reserve(2 * bytes.size());
  for (const std::uint8_t x : bytes) {
    s += kDigits[x >> 4];
    s += kDigits[x & 15];
  }
  return s;
}

}  // namespace brdf::lut
