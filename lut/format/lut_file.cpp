#include "lut/format/lut_file.h"

#include <algorithm>
#include <array>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <set>

#include "lut/format/crc32.h"

namespace brdf::lut {

namespace {

constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'L', 'U', 'T', 0x0D, 0x0A, 0x1A, 0x0A};
constexpr std::uint32_t kByteOrderMark = 0x04030201u;

std::string hex32(std::uint32_t v) {
  char buf[16];
  std::snprintf(buf, sizeof buf, "0x%08x", v);
  return buf;
}

std::uint64_t align_up(std::uint64_t v) {
  return (v + kSectionAlignment - 1) / kSectionAlignment * kSectionAlignment;
}

// A tag is 1..16 printable ASCII characters (no spaces), so it prints safely in messages.
bool valid_tag(std::string_view tag) {
  if (tag.empty() || tag.size() > kTagBytes) return false;
  return std::all_of(tag.begin(), tag.end(), [](char c) { return c > 0x20 && c < 0x7F; });
}

bool all_zero(std::span<const std::uint8_t> b) {
  return std::all_of(b.begin(), b.end(), [](std::uint8_t x) { return x == 0; });
}

}  // namespace

std::size_t element_size(ElementType t) {
  switch (t) {
    case ElementType::kBytes:
    case ElementType::kText:
    case ElementType::kI8:
    case ElementType::kU8: return 1;
    case ElementType::kI16:
    case ElementType::kU16: return 2;
    case ElementType::kI32:
    case ElementType::kU32:
    case ElementType::kF32: return 4;
    case ElementType::kI64:
    case ElementType::kU64:
    case ElementType::kF64: return 8;
  }
  return 0;
}

const char* element_type_name(ElementType t) {
  switch (t) {
    case ElementType::kBytes: return "bytes";
    case ElementType::kText: return "text";
    case ElementType::kI8: return "i8";
    case ElementType::kU8: return "u8";
    case ElementType::kI16: return "i16";
    case ElementType::kU16: return "u16";
    case ElementType::kI32: return "i32";
    case ElementType::kU32: return "u32";
    case ElementType::kI64: return "i64";
    case ElementType::kU64: return "u64";
    case ElementType::kF32: return "f32";
    case ElementType::kF64: return "f64";
  }
  return "unknown";
}

// ---------------------------------------------------------------------------------------------
// Writer

void FileWriter::add(const std::string& tag, ElementType type, std::vector<std::uint8_t> bytes) {
  if (!valid_tag(tag))
    throw FormatError("section tag '" + tag + "' is not 1..16 printable ASCII characters");
  if (static_cast<std::uint32_t>(type) >= kElementTypeCount)
    throw FormatError("section '" + tag + "': unknown element type");
  for (const auto& s : sections_)
    if (s.tag == tag) throw FormatError("section '" + tag + "' added twice");
  if (bytes.size() % element_size(type) != 0)
    throw FormatError("section '" + tag + "': " + std::to_string(bytes.size()) +
                      " bytes is not a multiple of the element size of " + element_type_name(type));
  if (sections_.size() >= kMaxSections) throw FormatError("too many sections");
  sections_.push_back({tag, type, std::move(bytes)});
}

void FileWriter::add_text(const std::string& tag, const std::string& text) {
  add(tag, ElementType::kText, std::vector<std::uint8_t>(text.begin(), text.end()));
}

std::vector<std::uint8_t> FileWriter::serialize() const {
  const std::uint64_t dir_end = kHeaderBytes + kDirectoryEntryBytes * sections_.size();
  std::vector<std::uint64_t> offsets;
  std::uint64_t end = dir_end;
  for (const auto& s : sections_) {
    const std::uint64_t at = align_up(end);
    offsets.push_back(at);
    end = at + s.bytes.size();
  }
  std::vector<std::uint8_t> out(end, 0);

  for (std::size_t i = 0; i < sections_.size(); ++i) {
    const auto& s = sections_[i];
    std::uint8_t* e = out.data() + kHeaderBytes + kDirectoryEntryBytes * i;
    std::copy(s.tag.begin(), s.tag.end(), e);
    store_le(e + 16, static_cast<std::uint32_t>(s.type));
    store_le(e + 24, offsets[i]);
    store_le(e + 32, static_cast<std::uint64_t>(s.bytes.size()));
    store_le(e + 40, crc32(s.bytes));
    std::copy(s.bytes.begin(), s.bytes.end(),
              out.begin() + static_cast<std::ptrdiff_t>(offsets[i]));
  }
  std::copy(kMagic.begin(), kMagic.end(), out.begin());
  store_le(out.data() + 8, kFormatVersionMajor);
  store_le(out.data() + 10, kFormatVersionMinor);
  store_le(out.data() + 12, static_cast<std::uint32_t>(kHeaderBytes));
  store_le(out.data() + 16, static_cast<std::uint64_t>(out.size()));
  store_le(out.data() + 24, static_cast<std::uint32_t>(sections_.size()));
  store_le(out.data() + 28, crc32(std::span(out).subspan(kHeaderBytes, dir_end - kHeaderBytes)));
  store_le(out.data() + 32, kByteOrderMark);
  store_le(out.data() + 36, static_cast<std::uint32_t>(kSectionAlignment));
  store_le(out.data() + 60, crc32(std::span(out).first(60)));
  return out;
}

void FileWriter::write(const std::string& path) const {
  const std::vector<std::uint8_t> data = serialize();
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw FormatError(tmp + ": cannot open for writing");
    f.write(reinterpret_cast<const char*>(data.data()), static_cast<std::streamsize>(data.size()));
    f.close();
    if (!f) {
      std::remove(tmp.c_str());
      throw FormatError(tmp + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw FormatError(path + ": cannot rename " + tmp + " into place");
  }
}

// ---------------------------------------------------------------------------------------------
// Reader

LutFile LutFile::read(const std::string& path) {
  std::ifstream f(path, std::ios::binary | std::ios::ate);
  if (!f) throw FormatError(path + ": cannot open");
  const std::streamoff size = f.tellg();
  if (size < 0) throw FormatError(path + ": cannot determine the file size");
  if (static_cast<std::uint64_t>(size) > kMaxFileBytes)
    throw FormatError(path + ": " + std::to_string(size) +
                      " bytes is larger than any table (limit " + std::to_string(kMaxFileBytes) +
                      ")");
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  f.seekg(0);
  f.read(reinterpret_cast<char*>(bytes.data()), size);
  if (!f) throw FormatError(path + ": read failed");
  return parse(std::move(bytes), path);
}

LutFile LutFile::parse(std::vector<std::uint8_t> bytes, std::string source) {
  const std::string& src = source;
  auto fail = [&](const std::string& what) -> FormatError {
    return FormatError(src + ": " + what);
  };
  const std::span<const std::uint8_t> b(bytes);

  if (b.size() < kHeaderBytes)
    throw fail("truncated: " + std::to_string(b.size()) + " bytes, shorter than the " +
               std::to_string(kHeaderBytes) + "-byte header");
  if (!std::equal(kMagic.begin(), kMagic.end(), b.begin()))
    throw fail("not a table file (bad magic number)");
  const auto major = load_le<std::uint16_t>(b.data() + 8);
  const auto minor = load_le<std::uint16_t>(b.data() + 10);
  const auto header_crc = load_le<std::uint32_t>(b.data() + 60);
  if (crc32(b.first(60)) != header_crc)
    throw fail("header checksum mismatch (stored " + hex32(header_crc) + ", computed " +
               hex32(crc32(b.first(60))) + ")");
  if (major < kFormatVersionMajorOldest || major > kFormatVersionMajor)
    throw fail("unsupported format version " + std::to_string(major) + "." + std::to_string(minor) +
               " (this reader reads versions " + std::to_string(kFormatVersionMajorOldest) +
               ".x to " + std::to_string(kFormatVersionMajor) + ".x)");
  if (load_le<std::uint32_t>(b.data() + 12) != kHeaderBytes) throw fail("unexpected header size");
  if (load_le<std::uint32_t>(b.data() + 32) != kByteOrderMark)
    throw fail("byte-order mark is not little-endian 0x04030201");
  if (load_le<std::uint32_t>(b.data() + 36) != kSectionAlignment)
    throw fail("unsupported section alignment");
  if (!all_zero(b.subspan(40, 20))) throw fail("reserved header bytes are not zero");
  const auto file_bytes = load_le<std::uint64_t>(b.data() + 16);
  if (file_bytes != b.size())
    throw fail(file_bytes > b.size() ? "truncated: header says " + std::to_string(file_bytes) +
                                           " bytes, file has " + std::to_string(b.size())
                                     : "trailing data: header says " + std::to_string(file_bytes) +
                                           " bytes, file has " + std::to_string(b.size()));
  const auto count = load_le<std::uint32_t>(b.data() + 24);
  if (count > kMaxSections)
    throw fail(std::to_string(count) + " sections is more than the limit of " +
               std::to_string(kMaxSections));
  const std::uint64_t dir_end = kHeaderBytes + std::uint64_t{kDirectoryEntryBytes} * count;
  if (dir_end > b.size()) throw fail("truncated directory");
  const auto dir_crc = load_le<std::uint32_t>(b.data() + 28);
  const std::uint32_t dir_crc_now = crc32(b.subspan(kHeaderBytes, dir_end - kHeaderBytes));
  if (dir_crc != dir_crc_now)
    throw fail("directory checksum mismatch (stored " + hex32(dir_crc) + ", computed " +
               hex32(dir_crc_now) + ")");

  LutFile out;
  std::set<std::string> tags;
  std::uint64_t previous_end = dir_end;
  for (std::uint32_t i = 0; i < count; ++i) {
    const std::uint8_t* e = b.data() + kHeaderBytes + kDirectoryEntryBytes * i;
    const std::string entry = "directory entry " + std::to_string(i);
    std::size_t tag_len = 0;
    while (tag_len < kTagBytes && e[tag_len] != 0) ++tag_len;
    SectionInfo s;
    s.tag.assign(reinterpret_cast<const char*>(e), tag_len);
    if (!valid_tag(s.tag) || !all_zero(std::span(e + tag_len, kTagBytes - tag_len)))
      throw fail(entry + ": invalid tag");
    const auto type = load_le<std::uint32_t>(e + 16);
    if (type >= kElementTypeCount)
      throw fail("section '" + s.tag + "': unknown element type " + std::to_string(type));
    s.type = static_cast<ElementType>(type);
    s.offset = load_le<std::uint64_t>(e + 24);
    s.size = load_le<std::uint64_t>(e + 32);
    s.crc = load_le<std::uint32_t>(e + 40);
    if (load_le<std::uint32_t>(e + 20) != 0 || load_le<std::uint32_t>(e + 44) != 0)
      throw fail("section '" + s.tag + "': reserved directory bytes are not zero");
    if (!tags.insert(s.tag).second) throw fail("section '" + s.tag + "' appears twice");
    if (s.offset % kSectionAlignment != 0)
      throw fail("section '" + s.tag + "': offset " + std::to_string(s.offset) + " is not aligned");
    if (s.offset < previous_end)
      throw fail("section '" + s.tag + "' overlaps the directory or the previous section");
    // Overflow-safe bounds: offset <= size of file, then size <= what is left.
    if (s.offset > b.size() || s.size > b.size() - s.offset)
      throw fail("section '" + s.tag + "' extends past the end of the file (truncated)");
    if (s.size % element_size(s.type) != 0)
      throw fail("section '" + s.tag + "': " + std::to_string(s.size) +
                 " bytes is not a multiple of the element size of " + element_type_name(s.type));
    if (!all_zero(b.subspan(previous_end, s.offset - previous_end)))
      throw fail("padding before section '" + s.tag + "' is not zero");
    const std::uint32_t now = crc32(b.subspan(s.offset, s.size));
    if (now != s.crc)
      throw fail("section '" + s.tag + "' checksum mismatch (stored " + hex32(s.crc) +
                 ", computed " + hex32(now) + ")");
    previous_end = s.offset + s.size;
    out.sections_.push_back(std::move(s));
  }
  if (previous_end != b.size()) throw fail("unreferenced bytes after the last section");

  out.major_ = major;
  out.minor_ = minor;
  out.bytes_ = std::move(bytes);
  out.source_ = std::move(source);
  return out;
}

bool LutFile::has(std::string_view tag) const {
  return std::any_of(sections_.begin(), sections_.end(),
                     [&](const auto& s) { return s.tag == tag; });
}

const SectionInfo& LutFile::info(std::string_view tag) const {
  for (const auto& s : sections_)
    if (s.tag == tag) return s;
  throw FormatError(source_ + ": missing section '" + std::string(tag) + "'");
}

std::span<const std::uint8_t> LutFile::bytes(std::string_view tag) const {
  const SectionInfo& s = info(tag);
  return std::span<const std::uint8_t>(bytes_).subspan(s.offset, s.size);
}

std::string LutFile::text(std::string_view tag) const {
  const auto b = bytes(tag);
  return std::string(reinterpret_cast<const char*>(b.data()), b.size());
}

ByteReader LutFile::reader(std::string_view tag) const {
  return ByteReader(bytes(tag), std::string(tag));
}

}  // namespace brdf::lut
