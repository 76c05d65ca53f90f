// Table file container: CRC-32 check values, round trip, and refusal of corrupt, truncated,
// wrong-version and wrong-checksum files with clear messages (docs/lut-format.md).
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <cstdio>
#include <fstream>
#include <string>
#include <vector>

#include "lut/format/bytes.h"
#include "lut/format/crc32.h"
#include "lut/format/lut_file.h"

namespace brdf::lut {
namespace {

using ::testing::HasSubstr;

std::vector<std::uint8_t> as_bytes(const std::string& s) { return {s.begin(), s.end()}; }

// Reference: the CRC-32 "check" value of the catalogue of parametrised CRC algorithms
// (Greg Cook, CRC-32/ISO-HDLC): crc32("123456789") = 0xCBF43926; crc32("") = 0.
TEST(Crc32, CheckValues) {
  EXPECT_EQ(crc32(as_bytes("123456789")), 0xCBF43926u);
  EXPECT_EQ(crc32(as_bytes("")), 0u);
  // zlib's crc32 of "The quick brown fox jumps over the lazy dog".
  EXPECT_EQ(crc32(as_bytes("The quick brown fox jumps over the lazy dog")), 0x414FA339u);
}

// Identity: the CRC of a concatenation continues from the CRC of the prefix.
TEST(Crc32, IncrementalEqualsWhole) {
  const auto a = as_bytes("12345"), b = as_bytes("6789");
  EXPECT_EQ(crc32(b, crc32(a)), 0xCBF43926u);
}

TEST(Bytes, LittleEndianLayoutIsFixed) {
  std::uint8_t buf[8];
  store_le<std::uint32_t>(buf, 0x04030201u);
  EXPECT_EQ(buf[0], 1);
  EXPECT_EQ(buf[3], 4);
  store_le<float>(buf, 1.0f);  // IEEE-754 binary32 1.0 = 0x3F800000
  EXPECT_EQ(buf[3], 0x3F);
  EXPECT_EQ(buf[2], 0x80);
  EXPECT_EQ(load_le<float>(buf), 1.0f);
  store_le<std::int16_t>(buf, -2);
  EXPECT_EQ(buf[0], 0xFE);
  EXPECT_EQ(buf[1], 0xFF);
  EXPECT_EQ(load_le<std::int16_t>(buf), -2);
}

TEST(Bytes, ReaderRefusesToReadPastTheEnd) {
  ByteWriter w;
  w.put<std::uint32_t>(7);
  w.put_string("abc");
  ByteReader r(w.bytes(), "TEST");
  EXPECT_EQ(r.get<std::uint32_t>("count"), 7u);
  EXPECT_EQ(r.get_string("name"), "abc");
  r.expect_end();
  EXPECT_THROW(r.get<std::uint8_t>("extra"), FormatError);
  try {
    ByteReader r2(w.bytes(), "TEST");
    r2.get<std::uint64_t>("big");
    r2.get<std::uint64_t>("big");
    FAIL();
  } catch (const FormatError& e) {
    EXPECT_THAT(e.what(), HasSubstr("section 'TEST': truncated reading big"));
  }
  // A string length beyond the section is refused, not allocated.
  ByteWriter bad;
  bad.put<std::uint32_t>(0xFFFFFFF0u);
  ByteReader r3(bad.bytes(), "S");
  EXPECT_THROW(r3.get_string("name"), FormatError);
}

std::vector<std::uint8_t> sample_file() {
  FileWriter w;
  w.add_text("PROV", "scene = \"x\"\n");
  const std::vector<std::int32_t> ints = {1, -2, 3, 0x7FFFFFFF};
  w.add_array<std::int32_t>("INTS", ints);
  const std::vector<float> floats = {0.5f, -1.25f};
  w.add_array<float>("FLOATS", floats);
  return w.serialize();
}

TEST(LutFile, RoundTrip) {
  const LutFile f = LutFile::parse(sample_file(), "mem");
  EXPECT_EQ(f.version_major(), kFormatVersionMajor);
  ASSERT_EQ(f.sections().size(), 3u);
  EXPECT_EQ(f.text("PROV"), "scene = \"x\"\n");
  EXPECT_EQ(f.array<std::int32_t>("INTS"), (std::vector<std::int32_t>{1, -2, 3, 0x7FFFFFFF}));
  EXPECT_EQ(f.array<float>("FLOATS"), (std::vector<float>{0.5f, -1.25f}));
  for (const auto& s : f.sections()) EXPECT_EQ(s.offset % kSectionAlignment, 0u) << s.tag;
  EXPECT_FALSE(f.has("NOPE"));
  EXPECT_THAT([&] { f.info("NOPE"); },
              ::testing::ThrowsMessage<FormatError>("mem: missing section 'NOPE'"));
  EXPECT_THAT([&] { f.array<std::int16_t>("INTS"); },
              ::testing::ThrowsMessage<FormatError>(HasSubstr("holds i32, expected i16")));
}

TEST(LutFile, EmptyFileOfSectionsIsValid) {
  const LutFile f = LutFile::parse(FileWriter().serialize(), "mem");
  EXPECT_TRUE(f.sections().empty());
}

std::string parse_error(std::vector<std::uint8_t> bytes) {
  try {
    LutFile::parse(std::move(bytes), "t.lut");
  } catch (const FormatError& e) { return e.what(); }
  return "accepted";
}

// Rewrites the header CRC after a deliberate header edit (so the edit itself is what fails).
void fix_header_crc(std::vector<std::uint8_t>& b) {
  store_le(b.data() + 60, crc32(std::span(b).first(60)));
}

TEST(LutFile, RefusesTruncatedFiles) {
  const auto good = sample_file();
  EXPECT_EQ(parse_error({}), "t.lut: truncated: 0 bytes, shorter than the 64-byte header");
  // Every truncation length is refused (none reads out of bounds; run under ASan in CI).
  for (std::size_t n = 0; n < good.size(); ++n) {
    const std::string msg = parse_error(std::vector<std::uint8_t>(good.begin(), good.begin() + n));
    EXPECT_NE(msg, "accepted") << n;
    if (n >= kHeaderBytes) { EXPECT_THAT(msg, HasSubstr("truncated")) << n; }
  }
  auto longer = good;
  longer.push_back(0);
  EXPECT_THAT(parse_error(longer), HasSubstr("trailing data"));
}

TEST(LutFile, RefusesBadMagicAndWrongVersion) {
  auto b = sample_file();
  b[1] = 'X';
  EXPECT_EQ(parse_error(b), "t.lut: not a table file (bad magic number)");

  // The next major version (and the previous one: a 1.x table has no 2.0 sections).
  for (const int major : {kFormatVersionMajor + 1, kFormatVersionMajor - 1}) {
    b = sample_file();
    store_le<std::uint16_t>(b.data() + 8, static_cast<std::uint16_t>(major));
    store_le<std::uint16_t>(b.data() + 10, 0);
    fix_header_crc(b);
    EXPECT_EQ(parse_error(b), "t.lut: unsupported format version " + std::to_string(major) +
                                  ".0 (this reader reads version " +
                                  std::to_string(kFormatVersionMajor) + ".x)");
  }

  // A newer minor version of the same major is read (minor versions only add sections).
  b = sample_file();
  store_le<std::uint16_t>(b.data() + 10, 7);
  fix_header_crc(b);
  EXPECT_EQ(parse_error(b), "accepted");
}

TEST(LutFile, RefusesChecksumMismatchesEverywhere) {
  const auto good = sample_file();
  // Header byte flipped (without fixing the CRC).
  auto b = good;
  b[24] ^= 1;
  EXPECT_THAT(parse_error(b), HasSubstr("header checksum mismatch"));
  // Directory byte flipped.
  b = good;
  b[kHeaderBytes + 1] ^= 0x20;
  EXPECT_THAT(parse_error(b), HasSubstr("directory checksum mismatch"));
  // Section payload byte flipped.
  const LutFile f = LutFile::parse(good, "mem");
  b = good;
  b[f.info("INTS").offset + 2] ^= 0x10;
  EXPECT_EQ(parse_error(b).substr(0, 43), "t.lut: section 'INTS' checksum mismatch (st");
  // Every single-bit flip anywhere in the file is refused (padding is checked to be zero).
  for (std::size_t i = 0; i < good.size(); ++i) {
    auto c = good;
    c[i] ^= 0x04;
    EXPECT_NE(parse_error(c), "accepted") << "byte " << i;
  }
}

TEST(LutFile, RefusesInconsistentDirectory) {
  // Section size that is not a multiple of its element size, with every CRC made consistent:
  // the layout check itself must refuse it.
  auto b = sample_file();
  const LutFile f = LutFile::parse(b, "mem");
  std::size_t idx = 0;
  while (f.sections()[idx].tag != "INTS") ++idx;
  std::uint8_t* e = b.data() + kHeaderBytes + kDirectoryEntryBytes * idx;
  store_le<std::uint64_t>(e + 32, 15);
  store_le(b.data() + 28,
           crc32(std::span(b).subspan(kHeaderBytes, kDirectoryEntryBytes * f.sections().size())));
  fix_header_crc(b);
  EXPECT_THAT(parse_error(b), HasSubstr("15 bytes is not a multiple of the element size of i32"));

  // Offset far past the end (overflow-safe check).
  b = sample_file();
  e = b.data() + kHeaderBytes + kDirectoryEntryBytes * idx;
  store_le<std::uint64_t>(e + 24, 0xFFFFFFFFFFFFFFC0ull);
  store_le(b.data() + 28,
           crc32(std::span(b).subspan(kHeaderBytes, kDirectoryEntryBytes * f.sections().size())));
  fix_header_crc(b);
  EXPECT_THAT(parse_error(b), HasSubstr("extends past the end of the file"));
}

TEST(FileWriter, RefusesBadTagsAndDuplicates) {
  FileWriter w;
  EXPECT_THROW(w.add_text("", "x"), FormatError);
  EXPECT_THROW(w.add_text("has space", "x"), FormatError);
  EXPECT_THROW(w.add_text("seventeen-chars-x", "x"), FormatError);
  w.add_text("A", "x");
  EXPECT_THROW(w.add_text("A", "y"), FormatError);
  EXPECT_THROW(w.add("B", ElementType::kI32, {1, 2, 3}), FormatError);
}

TEST(FileWriter, WritesAtomicallyAndReadsBack) {
  const std::string path = ::testing::TempDir() + "format_roundtrip.lut";
  FileWriter w;
  w.add_text("PROV", "hello");
  w.write(path);
  const LutFile f = LutFile::read(path);
  EXPECT_EQ(f.text("PROV"), "hello");
  EXPECT_FALSE(std::ifstream(path + ".tmp").good());
  std::remove(path.c_str());
  EXPECT_THAT([&] { LutFile::read(path); },
              ::testing::ThrowsMessage<FormatError>(path + ": cannot open"));
}

}  // namespace
}  // namespace brdf::lut
