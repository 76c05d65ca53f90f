// Table authenticity (lut/format/signature.h): Ed25519ph signatures in the last SIGN section,
// key files and their permission check, and the tools' --sign / --trust-key / keygen as users
// run them. Every refusal is asserted with its exact message.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <vector>

#include "kernel_fixture.h"
#include "lut/format/bytes.h"
#include "lut/format/crc32.h"
#include "lut/format/lut_file.h"
#include "lut/format/signature.h"
#include "lut/runtime/correction_table.h"

namespace brdf::lut {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
using ::testing::ThrowsMessage;

// A fresh directory, removed at the end of the test.
class Dir {
 public:
  explicit Dir(const std::string& name)
      : path_(std::filesystem::path(::testing::TempDir()) / ("brdf_sign_" + name)) {
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~Dir() { std::filesystem::remove_all(path_); }
  std::string file(const std::string& f) const { return (path_ / f).string(); }

 private:
  std::filesystem::path path_;
};

std::string slurp(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream ss;
  ss << f.rdbuf();
  return ss.str();
}

void write_text(const std::string& p, const std::string& text, mode_t mode) {
  std::ofstream(p, std::ios::binary) << text;
  ::chmod(p.c_str(), mode);
}

std::vector<std::uint8_t> read_bytes(const std::string& p) {
  std::ifstream f(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(f), {}};
}

void write_bytes(const std::string& p, const std::vector<std::uint8_t>& b) {
  std::ofstream f(p, std::ios::binary);
  f.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

mode_t mode_of(const std::string& p) {
  struct stat st {};
  ::stat(p.c_str(), &st);
  return st.st_mode & 07777;
}

FileWriter sample_writer() {
  FileWriter w;
  w.add_text("PROV", "scene = \"x\"\n");
  const std::vector<std::int32_t> ints = {1, -2, 3, 0x7FFFFFFF};
  w.add_array<std::int32_t>("INTS", ints);
  const std::vector<float> floats = {0.5f, -1.25f};
  w.add_array<float>("FLOATS", floats);
  return w;
}

std::vector<std::uint8_t> signed_sample(const SecretKey& key) {
  FileWriter w = sample_writer();
  sign(w, key);
  return w.serialize();
}

// Rebuilds a parsed file through the writer after `edit` changed its sections: the container's
// checksums are all recomputed, so only the signature can notice the change.
using Sections = std::vector<FileWriter::Pending>;
std::vector<std::uint8_t> rewrite(const std::vector<std::uint8_t>& bytes,
                                  const std::function<void(Sections&)>& edit) {
  const LutFile f = LutFile::parse(bytes, "in");
  Sections s;
  for (const SectionInfo& i : f.sections()) {
    const auto b = f.bytes(i.tag);
    s.push_back({i.tag, i.type, std::vector<std::uint8_t>(b.begin(), b.end())});
  }
  edit(s);
  FileWriter w;
  for (auto& p : s) w.add(p.tag, p.type, std::move(p.bytes));
  return w.serialize();
}

std::string altered(const PublicKey& k) {
  return "t.lut: signature does not verify against the trusted key " + k.id_hex() +
         " (the file was altered after signing)";
}

TEST(Signature, AGoodSignatureIsAcceptedAndNamesItsKey) {
  const SecretKey key = SecretKey::generate();
  const LutFile f = LutFile::parse(signed_sample(key), "t.lut");
  EXPECT_NO_THROW(verify_signature(f, key.public_key()));
  ASSERT_EQ(f.sections().back().tag, "SIGN");
  EXPECT_EQ(f.sections().back().size, kSignSectionBytes);
  EXPECT_EQ(f.version_minor(), 1u);
  const SignatureInfo info = signature_info(f);
  EXPECT_TRUE(info.present);
  EXPECT_EQ(info.key_id_hex, key.public_key().id_hex());
  EXPECT_EQ(info.key_id_hex.size(), 16u);
  // The signed file is the unsigned one plus the SIGN section: every other section is unchanged.
  const LutFile plain = LutFile::parse(sample_writer().serialize(), "p");
  for (const SectionInfo& s : plain.sections()) {
    const auto a = plain.bytes(s.tag), b = f.bytes(s.tag);
    EXPECT_TRUE(std::equal(a.begin(), a.end(), b.begin(), b.end())) << s.tag;
  }
}

TEST(Signature, AGenuineCorrectionTableVerifiesAndStillLoads) {
  const rt::testing::Fixture fx;
  const SecretKey key = SecretKey::generate();
  FileWriter w = rt::table_writer(fx.table);
  sign(w, key);
  const LutFile f = LutFile::parse(w.serialize(), "t.lut");
  EXPECT_NO_THROW(verify_signature(f, key.public_key()));
  const rt::CorrectionTable t = rt::load_table(f);  // the SIGN section is ignored by the loader
  EXPECT_EQ(t.bands(), fx.table.bands());
  // Ed25519 is deterministic: signing the same content again gives the same bytes.
  FileWriter w2 = rt::table_writer(fx.table);
  sign(w2, key);
  EXPECT_EQ(w.serialize(), w2.serialize());
}

TEST(Signature, UnsignedIsRefusedOnlyWhenAKeyIsConfigured) {
  const SecretKey key = SecretKey::generate();
  const LutFile f = LutFile::parse(sample_writer().serialize(), "t.lut");
  EXPECT_FALSE(signature_info(f).present);  // loadable when no key is configured
  EXPECT_THAT(
      [&] { verify_signature(f, key.public_key()); },
      ThrowsMessage<SignatureError>("t.lut: not signed (no SIGN section); a table signed by the "
                                    "trusted key " +
                                    key.public_key().id_hex() + " is required"));
}

TEST(Signature, AnotherKeysSignatureIsRefused) {
  const SecretKey signer = SecretKey::generate(), trusted = SecretKey::generate();
  ASSERT_NE(signer.public_key().id_hex(), trusted.public_key().id_hex());
  const LutFile f = LutFile::parse(signed_sample(signer), "t.lut");
  EXPECT_THAT(
      [&] { verify_signature(f, trusted.public_key()); },
      ThrowsMessage<SignatureError>("t.lut: signed by key " + signer.public_key().id_hex() +
                                    ", not by the trusted key " + trusted.public_key().id_hex()));
  // Relabelling the signature with the trusted key's id does not help.
  const auto relabelled = rewrite(signed_sample(signer), [&](Sections& s) {
    std::copy(trusted.public_key().id().begin(), trusted.public_key().id().end(),
              s.back().bytes.begin() + 8);
  });
  EXPECT_THAT([&] { verify_signature(LutFile::parse(relabelled, "t.lut"), trusted.public_key()); },
              ThrowsMessage<SignatureError>(altered(trusted.public_key())));
}

TEST(Signature, EverySingleBitFlipIsRefused) {
  // The raw file: a flip anywhere (header, directory, padding, any section, the signature)
  // is refused by the container or by the signature; never accepted.
  const SecretKey key = SecretKey::generate();
  const std::vector<std::uint8_t> good = signed_sample(key);
  std::size_t by_container = 0, by_signature = 0;
  for (std::size_t bit = 0; bit < good.size() * 8; ++bit) {
    std::vector<std::uint8_t> b = good;
    b[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
    try {
      const LutFile f = LutFile::parse(std::move(b), "t.lut");
      verify_signature(f, key.public_key());
      ADD_FAILURE() << "bit " << bit << " accepted";
    } catch (const SignatureError&) { ++by_signature; } catch (const FormatError&) {
      ++by_container;
    }
  }
  EXPECT_EQ(by_container + by_signature, good.size() * 8);
  EXPECT_GT(by_container, 0u);
}

TEST(Signature, EveryBitFlipBehindRecomputedChecksumsIsRefusedByTheSignature) {
  // A deliberate alteration: one bit of any signed section, of the signature or of the
  // SIGN record, with every CRC-32 recomputed so the container accepts the file.
  const SecretKey key = SecretKey::generate();
  const std::vector<std::uint8_t> good = signed_sample(key);
  const LutFile ref = LutFile::parse(good, "ref");
  int checked = 0;
  for (std::size_t si = 0; si < ref.sections().size(); ++si) {
    const std::string tag = ref.sections()[si].tag;
    for (std::size_t bit = 0; bit < ref.sections()[si].size * 8; ++bit) {
      const auto b = rewrite(good, [&](Sections& s) {
        s[si].bytes[bit / 8] ^= static_cast<std::uint8_t>(1u << (bit % 8));
      });
      const LutFile f = LutFile::parse(b, "t.lut");
      std::string what;
      try {
        verify_signature(f, key.public_key());
      } catch (const SignatureError& e) { what = e.what(); }
      if (tag != "SIGN" || bit >= 128) {  // section content, or the signature bytes
        EXPECT_EQ(what, altered(key.public_key())) << tag << " bit " << bit;
      } else if (bit < 32) {  // the algorithm field
        EXPECT_THAT(what, HasSubstr("t.lut: section 'SIGN': unknown signature algorithm")) << bit;
      } else if (bit < 64) {  // reserved
        EXPECT_EQ(what, "t.lut: section 'SIGN': reserved bytes are not zero") << bit;
      } else {  // the key id
        EXPECT_THAT(what, HasSubstr(", not by the trusted key " + key.public_key().id_hex()))
            << bit;
      }
      ++checked;
    }
  }
  EXPECT_GT(checked, 8 * 80);
}

TEST(Signature, StructuralEditsBehindRecomputedChecksumsAreRefused) {
  const SecretKey key = SecretKey::generate();
  const PublicKey& pk = key.public_key();
  const std::vector<std::uint8_t> good = signed_sample(key);
  auto refused = [&](const std::vector<std::uint8_t>& b) {
    try {
      verify_signature(LutFile::parse(b, "t.lut"), pk);
    } catch (const SignatureError& e) { return std::string(e.what()); }
    return std::string("accepted");
  };
  // A renamed section, a changed element type, two sections swapped, one dropped, one added
  // before the signature, one byte appended to a section.
  EXPECT_EQ(refused(rewrite(good, [](Sections& s) { s[1].tag = "INTX"; })), altered(pk));
  EXPECT_EQ(refused(rewrite(good, [](Sections& s) { s[1].type = ElementType::kU32; })),
            altered(pk));
  EXPECT_EQ(refused(rewrite(good, [](Sections& s) { std::swap(s[1], s[2]); })), altered(pk));
  EXPECT_EQ(refused(rewrite(good, [](Sections& s) { s.erase(s.begin() + 1); })), altered(pk));
  EXPECT_EQ(refused(rewrite(
                good,
                [](Sections& s) {
                  s.insert(s.end() - 1, FileWriter::Pending{"EXTRA", ElementType::kText, {'x'}});
                })),
            altered(pk));
  EXPECT_EQ(refused(rewrite(good, [](Sections& s) { s[0].bytes.push_back(' '); })), altered(pk));
  // A section after SIGN is not covered by it.
  EXPECT_EQ(
      refused(rewrite(good,
                      [](Sections& s) {
                        s.push_back(FileWriter::Pending{"LATE", ElementType::kText, {'x'}});
                      })),
      "t.lut: section 'LATE' follows the SIGN section (a signature covers the sections before "
      "it and must be the last section)");
  // A truncated signature record.
  EXPECT_EQ(refused(rewrite(good, [](Sections& s) { s.back().bytes.pop_back(); })),
            "t.lut: section 'SIGN' is not an 80-byte signature record");
  // The header's format version, with the header CRC recomputed.
  std::vector<std::uint8_t> v = good;
  store_le(v.data() + 10, std::uint16_t{7});
  store_le(v.data() + 60, crc32(std::span<const std::uint8_t>(v).first(60)));
  EXPECT_EQ(refused(v), altered(pk));
}

TEST(Signature, SigningTwiceIsRefusedAndSignFileReplacesTheSignature) {
  const SecretKey a = SecretKey::generate(), b = SecretKey::generate();
  FileWriter w = sample_writer();
  sign(w, a);
  EXPECT_THAT([&] { sign(w, a); },
              ThrowsMessage<SignatureError>("the table is already signed (it has a SIGN section)"));
  const Dir dir("resign");
  const std::string in = dir.file("a.lut"), out = dir.file("b.lut");
  w.write(in);
  sign_file(in, out, b);
  const LutFile f = LutFile::read(out);
  EXPECT_NO_THROW(verify_signature(f, b.public_key()));
  EXPECT_EQ(std::count_if(f.sections().begin(), f.sections().end(),
                          [](const SectionInfo& s) { return s.tag == "SIGN"; }),
            1);
  EXPECT_THROW(verify_signature(f, a.public_key()), SignatureError);
}

// ---------------------------------------------------------------------------------------------
// Key files

TEST(KeyFiles, RoundTripWithModesAndNoSecretInThePublicFile) {
  const Dir dir("keys");
  const SecretKey key = SecretKey::generate();
  const auto paths = write_key_files(key, dir.file("k"));
  EXPECT_EQ(paths[0], dir.file("k.pub"));
  EXPECT_EQ(paths[1], dir.file("k.key"));
  EXPECT_EQ(mode_of(paths[1]), 0600u);
  EXPECT_EQ(mode_of(paths[0]), 0644u);
  const std::string pub = slurp(paths[0]), sec = slurp(paths[1]);
  EXPECT_EQ(pub.rfind("brdf-lut-public-key ed25519 " + key.public_key().id_hex() + "\n", 0), 0u);
  EXPECT_EQ(sec.rfind("brdf-lut-secret-key ed25519 " + key.public_key().id_hex() + "\n", 0), 0u);
  EXPECT_EQ(std::count(pub.begin(), pub.end(), '\n'), 2);
  EXPECT_EQ(std::count(sec.begin(), sec.end(), '\n'), 2);
  const std::string secret_b64 = sec.substr(sec.find('\n') + 1);
  EXPECT_EQ(pub.find(secret_b64.substr(0, 43)), std::string::npos);
  // Read back: the same key pair; a table signed with the read secret verifies with the read
  // public key.
  const PublicKey p = PublicKey::read(paths[0]);
  const SecretKey s = SecretKey::read(paths[1]);
  EXPECT_EQ(p.bytes(), key.public_key().bytes());
  EXPECT_EQ(s.public_key().bytes(), key.public_key().bytes());
  EXPECT_NO_THROW(verify_signature(LutFile::parse(signed_sample(s), "t.lut"), p));
  // Never overwritten.
  EXPECT_THAT([&] { write_key_files(SecretKey::generate(), dir.file("k")); },
              ThrowsMessage<SignatureError>(dir.file("k.pub") +
                                            ": exists; refusing to overwrite a key file"));
  EXPECT_EQ(slurp(paths[1]), sec);
}

TEST(KeyFiles, ASecretKeyOpenToGroupOrOthersIsRefused) {
  const Dir dir("perm");
  const SecretKey key = SecretKey::generate();
  const auto paths = write_key_files(key, dir.file("k"));
  const std::string& k = paths[1];
  for (const mode_t mode : {0640u, 0604u, 0620u, 0602u, 0660u, 0644u}) {
    ::chmod(k.c_str(), mode);
    char m[8];
    std::snprintf(m, sizeof m, "%04o", static_cast<unsigned>(mode));
    EXPECT_THAT([&] { SecretKey::read(k); },
                ThrowsMessage<SignatureError>(
                    k + ": secret key file is accessible by group or others (mode " + m +
                    "); refusing to use it (chmod 600 " + k + ")"));
  }
  ::chmod(k.c_str(), 0400);
  EXPECT_NO_THROW(SecretKey::read(k));
  ::chmod(k.c_str(), 0600);
  EXPECT_NO_THROW(SecretKey::read(k));
}

TEST(KeyFiles, WrongOrDamagedKeyFilesAreRefusedWithoutPrintingSecrets) {
  const Dir dir("bad");
  const SecretKey key = SecretKey::generate();
  const auto paths = write_key_files(key, dir.file("k"));
  const std::string sec = slurp(paths[1]), pub = slurp(paths[0]);
  // The files swapped.
  EXPECT_THAT([&] { PublicKey::read(paths[1]); },
              ThrowsMessage<SignatureError>(
                  paths[1] + ": is a secret key file; give the public key (KEYBASE.pub)"));
  const std::string pub_as_secret = dir.file("pub-as-secret.key");
  write_text(pub_as_secret, pub, 0600);
  EXPECT_THAT(
      [&] { SecretKey::read(pub_as_secret); },
      ThrowsMessage<SignatureError>(
          pub_as_secret + ": is a public key file; --sign needs the secret key (KEYBASE.key)"));
  // One base64 character of the secret changed: the key id no longer matches.
  std::string damaged = sec;
  const std::size_t at = damaged.find('\n') + 5;
  damaged[at] = damaged[at] == 'A' ? 'B' : 'A';
  const std::string dk = dir.file("damaged.key");
  write_text(dk, damaged, 0600);
  try {
    SecretKey::read(dk);
    ADD_FAILURE() << "accepted";
  } catch (const SignatureError& e) {
    EXPECT_THAT(e.what(), HasSubstr(dk + ": damaged secret key file (key id " +
                                    key.public_key().id_hex() + " in the header, "));
    const std::string b64 = damaged.substr(damaged.find('\n') + 1, 44);
    EXPECT_THAT(e.what(), Not(HasSubstr(b64.substr(0, 12))));
  }
  // Not a key at all (the message does not quote the content).
  const std::string junk = dir.file("junk.key");
  write_text(junk, "brdf-lut-secret-key ed25519 0123456789abcdef\nS3CR3T-not-base64!\n", 0600);
  EXPECT_THAT([&] { SecretKey::read(junk); },
              ThrowsMessage<SignatureError>(
                  junk + ": not a secret key file (expected a line 'brdf-lut-secret-key "
                         "ed25519 KEYID' and a line of base64 holding 32 bytes)"));
  // A public key with a changed character.
  std::string bad_pub = pub;
  const std::size_t pat = bad_pub.find('\n') + 3;
  bad_pub[pat] = bad_pub[pat] == 'A' ? 'B' : 'A';
  const std::string bp = dir.file("bad.pub");
  write_text(bp, bad_pub, 0644);
  EXPECT_THAT(
      [&] { PublicKey::read(bp); },
      ThrowsMessage<SignatureError>(HasSubstr(bp + ": damaged public key file (key id " +
                                              key.public_key().id_hex() + " in the header, ")));
  EXPECT_THAT(
      [&] { PublicKey::read(dir.file("missing.pub")); },
      ThrowsMessage<SignatureError>(dir.file("missing.pub") +
                                    ": cannot open the public key: No such file or directory"));
}

// ---------------------------------------------------------------------------------------------
// The tools

struct CliRun {
  int status = -1;
  std::string out, err;
};

CliRun run(const Dir& dir, const std::string& args) {
  const std::string o = dir.file(".out"), e = dir.file(".err");
  const std::string cmd = std::string(BRDF_TOOL_PATH) + " " + args + " >" + o + " 2>" + e;
  CliRun r;
  const int st = std::system(cmd.c_str());
  r.status = WIFEXITED(st) ? WEXITSTATUS(st) : -1;
  r.out = slurp(o);
  r.err = slurp(e);
  return r;
}

TEST(SignatureCli, KeygenThenLutInfoTrustKey) {
  const Dir dir("cli");
  const CliRun g = run(dir, "keygen --out " + dir.file("ground"));
  ASSERT_EQ(g.status, 0) << g.err;
  const PublicKey pk = PublicKey::read(dir.file("ground.pub"));
  EXPECT_EQ(g.out, "wrote " + dir.file("ground.pub") + " (public) and " + dir.file("ground.key") +
                       " (secret, mode 0600); key id " + pk.id_hex() + "\n");
  EXPECT_EQ(mode_of(dir.file("ground.key")), 0600u);
  const std::string sec = slurp(dir.file("ground.key"));
  EXPECT_THAT(g.out + g.err, Not(HasSubstr(sec.substr(sec.find('\n') + 1, 43))));
  const CliRun again = run(dir, "keygen --out " + dir.file("ground"));
  EXPECT_EQ(again.status, 1);
  EXPECT_EQ(again.err, "brdf keygen: " + dir.file("ground.pub") +
                           ": exists; refusing to overwrite a key file\n");

  const rt::testing::Fixture fx;
  const std::string plain = dir.file("plain.lut"), good = dir.file("signed.lut");
  rt::table_writer(fx.table).write(plain);
  sign_file(plain, good, SecretKey::read(dir.file("ground.key")));

  CliRun r = run(dir, "lut-info --trust-key " + dir.file("ground.pub") + " " + good);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_THAT(r.out,
              HasSubstr("correction table format " + std::to_string(kFormatVersionMajor) + ".1"));
  EXPECT_THAT(r.out, HasSubstr("signature: Ed25519ph by key " + pk.id_hex() +
                               ", verified against " + dir.file("ground.pub") + "\n"));
  r = run(dir, "lut-info " + good);
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("signature: Ed25519ph by key " + pk.id_hex() +
                               " (not verified: no --trust-key)\n"));
  r = run(dir, "lut-info " + plain);
  EXPECT_EQ(r.status, 0);
  EXPECT_THAT(r.out, HasSubstr("signature: none (unsigned)\n"));

  r = run(dir, "lut-info --trust-key " + dir.file("ground.pub") + " " + plain);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "brdf lut-info: " + plain +
                       ": not signed (no SIGN section); a table signed by the trusted key " +
                       pk.id_hex() + " is required\n");
  EXPECT_EQ(r.out, "");
  ASSERT_EQ(run(dir, "keygen --out " + dir.file("other")).status, 0);
  const PublicKey other = PublicKey::read(dir.file("other.pub"));
  r = run(dir, "lut-info --trust-key " + dir.file("other.pub") + " " + good);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "brdf lut-info: " + good + ": signed by key " + pk.id_hex() +
                       ", not by the trusted key " + other.id_hex() + "\n");
  // Altered content behind recomputed checksums.
  const auto tampered = rewrite(read_bytes(good), [](Sections& s) { s[0].bytes[0] ^= 0x01; });
  const std::string bad = dir.file("tampered.lut");
  write_bytes(bad, tampered);
  r = run(dir, "lut-info --trust-key " + dir.file("ground.pub") + " " + bad);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(r.err, "brdf lut-info: " + bad +
                       ": signature does not verify against the trusted key " + pk.id_hex() +
                       " (the file was altered after signing)\n");
}

TEST(SignatureCli, BakeRefusesAnExposedKeyBeforeBakingAndSignsWithAGoodOne) {
  const Dir dir("bake");
  ASSERT_EQ(run(dir, "keygen --out " + dir.file("k")).status, 0);
  const std::string scene = std::string(BRDF_SOURCE_DIR) + "/examples/scenes/tiny_test.toml";
  const std::string out = dir.file("s.lut");
  const std::string fast = " --check-theta-s 2 --check-geometries 1 --check-temperatures 1 --quiet";
  ::chmod(dir.file("k.key").c_str(), 0640);
  CliRun r =
      run(dir, "bake --scene " + scene + " --out " + out + " --sign " + dir.file("k.key") + fast);
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(
      r.err,
      "brdf bake: " + dir.file("k.key") +
          ": secret key file is accessible by group or others (mode 0640); refusing to use it "
          "(chmod 600 " +
          dir.file("k.key") + ")\n");
  EXPECT_FALSE(std::filesystem::exists(out));
  ::chmod(dir.file("k.key").c_str(), 0600);
  r = run(dir, "bake --scene " + scene + " --out " + out + " --sign " + dir.file("k.key") + fast);
  ASSERT_TRUE(r.status == 0 || r.status == 3) << r.err;
  const PublicKey pk = PublicKey::read(dir.file("k.pub"));
  EXPECT_THAT(r.out, HasSubstr("wrote " + out + " (signed, key id " + pk.id_hex() + ")\n"));
  EXPECT_FALSE(std::filesystem::exists(out + ".unsigned"));
  const LutFile f = LutFile::read(out);
  EXPECT_NO_THROW(verify_signature(f, pk));
  EXPECT_NO_THROW(rt::load_table(f));
}

}  // namespace
}  // namespace brdf::lut
