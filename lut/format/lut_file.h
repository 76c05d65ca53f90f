#pragma once
// The table file container: a versioned, little-endian, sectioned file with a CRC-32 per
// section. Standard library only (linked by the firmware). Layout (docs/lut-format.md):
//
//   offset 0   header, 64 bytes
//     0  magic        8 bytes  89 4C 55 54 0D 0A 1A 0A  ("\x89LUT\r\n\x1a\n": catches 7-bit
//                              transfers and CR/LF translation, as PNG's signature does)
//     8  u16 version_major, u16 version_minor
//    12  u32 header_bytes  (64)
//    16  u64 file_bytes    (the whole file; a shorter file is "truncated")
//    24  u32 section_count (<= kMaxSections)
//    28  u32 directory_crc (CRC-32 of the directory entries)
//    32  u32 byte_order    0x04030201 (stored little-endian: bytes 01 02 03 04)
//    36  u32 alignment     (64: every section starts at a multiple of it)
//    40  20 reserved bytes, zero
//    60  u32 header_crc    (CRC-32 of bytes 0..59)
//   offset 64  directory: section_count entries of 48 bytes
//     0  tag[16]  printable ASCII, NUL-padded, unique
//    16  u32 element_type (ElementType)   20  u32 reserved (0)
//    24  u64 offset   32  u64 size (bytes, a multiple of the element size)
//    40  u32 crc32 of the section's bytes  44  u32 reserved (0)
//   then the sections, in directory order, each at an aligned offset, zero padding between.
//
// Every byte of a valid file is covered by a checksum or checked to be zero. Versioning: a
// reader accepts its own major version and any minor version (minor versions only add
// sections; unknown sections are ignored), and refuses any other major version.
//
// The layout is mmap-friendly (aligned sections of fixed-width little-endian values); this
// reader copies the file into memory once and validates it completely before anything uses it.
#include <cstdint>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "lut/format/bytes.h"
#include "lut/format/errors.h"

namespace brdf::lut {

inline constexpr std::uint16_t kFormatVersionMajor = 2;
// 1.1 adds the optional, last SIGN section (lut/format/signature.h); 1.0 readers ignore it.
inline constexpr std::uint16_t kFormatVersionMinor = 1;
inline constexpr std::size_t kHeaderBytes = 64;
inline constexpr std::size_t kDirectoryEntryBytes = 48;
inline constexpr std::size_t kSectionAlignment = 64;
inline constexpr std::size_t kMaxSections = 4096;
inline constexpr std::size_t kTagBytes = 16;
// Files above this size are refused before allocation (a table is a few MB).
inline constexpr std::uint64_t kMaxFileBytes = std::uint64_t{1} << 32;

enum class ElementType : std::uint32_t {
  kBytes = 0,  // structured (read with ByteReader)
  kText = 1,   // UTF-8 text
  kI8 = 2,
  kU8 = 3,
  kI16 = 4,
  kU16 = 5,
  kI32 = 6,
  kU32 = 7,
  kI64 = 8,
  kU64 = 9,
  kF32 = 10,
  kF64 = 11,
};
inline constexpr std::uint32_t kElementTypeCount = 12;

std::size_t element_size(ElementType t);
const char* element_type_name(ElementType t);

template <class T>
constexpr ElementType element_type_of() {
  if constexpr (std::is_same_v<T, std::int8_t>)
    return ElementType::kI8;
  else if constexpr (std::is_same_v<T, std::uint8_t>)
    return ElementType::kU8;
  else if constexpr (std::is_same_v<T, std::int16_t>)
    return ElementType::kI16;
  else if constexpr (std::is_same_v<T, std::uint16_t>)
    return ElementType::kU16;
  else if constexpr (std::is_same_v<T, std::int32_t>)
    return ElementType::kI32;
  else if constexpr (std::is_same_v<T, std::uint32_t>)
    return ElementType::kU32;
  else if constexpr (std::is_same_v<T, std::int64_t>)
    return ElementType::kI64;
  else if constexpr (std::is_same_v<T, std::uint64_t>)
    return ElementType::kU64;
  else if constexpr (std::is_same_v<T, float>)
    return ElementType::kF32;
  else {
    static_assert(std::is_same_v<T, double>, "unsupported element type");
    return ElementType::kF64;
  }
}

struct SectionInfo {
  std::string tag;
  ElementType type = ElementType::kBytes;
  std::uint64_t offset = 0;
  std::uint64_t size = 0;
  std::uint32_t crc = 0;
};

// Collects sections and serializes them.
class FileWriter {
 public:
  // Throws FormatError for an invalid or duplicate tag, or a size that is not a multiple of
  // the element size.
  void add(const std::string& tag, ElementType type, std::vector<std::uint8_t> bytes);
  void add_text(const std::string& tag, const std::string& text);
  template <Scalar T>
  void add_array(const std::string& tag, std::span<const T> values) {
    ByteWriter w;
    w.put_array(values);
    add(tag, element_type_of<T>(), w.take());
  }
  std::vector<std::uint8_t> serialize() const;
  // The sections added so far, in order (lut/format/signature.h signs them).
  struct Pending {
    std::string tag;
    ElementType type;
    std::vector<std::uint8_t> bytes;
  };
  const std::vector<Pending>& sections() const { return sections_; }
  // Writes `path` through a temporary file renamed into place, so a reader never sees a
  // half-written table. Throws FormatError naming the path on an I/O failure.
  void write(const std::string& path) const;

 private:
  std::vector<Pending> sections_;
};

// A validated table file in memory.
class LutFile {
 public:
  // Validates everything (see the layout above) and throws FormatError with a message that
  // starts with `source` and says what is wrong.
  static LutFile parse(std::vector<std::uint8_t> bytes, std::string source);
  static LutFile read(const std::string& path);

  std::uint16_t version_major() const { return major_; }
  std::uint16_t version_minor() const { return minor_; }
  std::uint64_t file_bytes() const { return bytes_.size(); }
  const std::string& source() const { return source_; }
  const std::vector<SectionInfo>& sections() const { return sections_; }

  bool has(std::string_view tag) const;
  // The section, or FormatError "SOURCE: missing section 'TAG'".
  const SectionInfo& info(std::string_view tag) const;
  std::span<const std::uint8_t> bytes(std::string_view tag) const;
  std::string text(std::string_view tag) const;
  ByteReader reader(std::string_view tag) const;
  // A typed array section; FormatError when the stored element type differs.
  template <Scalar T>
  std::vector<T> array(std::string_view tag) const {
    const SectionInfo& s = info(tag);
    if (s.type != element_type_of<T>())
      throw FormatError(source_ + ": section '" + s.tag + "' holds " + element_type_name(s.type) +
                        ", expected " + element_type_name(element_type_of<T>()));
    ByteReader r(bytes(tag), s.tag);
    return r.get_array<T>(s.size / sizeof(T), "array");
  }

 private:
  std::vector<std::uint8_t> bytes_;
  std::string source_;
  std::uint16_t major_ = 0, minor_ = 0;
  std::vector<SectionInfo> sections_;
};

}  // namespace brdf::lut
