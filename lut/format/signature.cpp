#include "lut/format/signature.h"

#include <fcntl.h>
#include <sodium.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <span>
#include <vector>

namespace brdf::lut {

namespace {

constexpr char kDomain[16] = {'B', 'R', 'D', 'F', '-', 'L', 'U', 'T',
                              '-', 'S', 'I', 'G', 'N', 0,   0,   0};
constexpr const char* kPublicHeader = "brdf-lut-public-key ed25519 ";
constexpr const char* kSecretHeader = "brdf-lut-secret-key ed25519 ";
constexpr std::size_t kSeedBytes = crypto_sign_SEEDBYTES;   // 32
constexpr std::size_t kSignatureBytes = crypto_sign_BYTES;  // 64
constexpr std::size_t kMaxKeyFileBytes = 4096;

static_assert(crypto_sign_PUBLICKEYBYTES == PublicKey::kBytes);
static_assert(crypto_sign_SECRETKEYBYTES == 64);
static_assert(kSignSectionBytes == 16 + kSignatureBytes);

void ensure_sodium() {
  if (sodium_init() < 0) throw SignatureError("libsodium failed to initialize");
}

std::array<std::uint8_t, kKeyIdBytes> key_id_of(
    const std::array<std::uint8_t, PublicKey::kBytes>& pk) {
  std::uint8_t h[crypto_hash_sha512_BYTES];
  crypto_hash_sha512(h, pk.data(), pk.size());
  std::array<std::uint8_t, kKeyIdBytes> id{};
  std::copy(h, h + kKeyIdBytes, id.begin());
  return id;
}

std::string base64(std::span<const std::uint8_t> b) {
  std::string out(sodium_base64_ENCODED_LEN(b.size(), sodium_base64_VARIANT_ORIGINAL), '\0');
  sodium_bin2base64(out.data(), out.size(), b.data(), b.size(), sodium_base64_VARIANT_ORIGINAL);
  out.resize(std::strlen(out.c_str()));
  return out;
}

// Decodes exactly out.size() bytes; false otherwise.
bool unbase64(const std::string& text, std::span<std::uint8_t> out) {
  std::size_t n = 0;
  const char* end = nullptr;
  if (sodium_base642bin(out.data(), out.size(), text.data(), text.size(), nullptr, &n, &end,
                        sodium_base64_VARIANT_ORIGINAL) != 0)
    return false;
  return n == out.size() && end == text.data() + text.size();
}

// Splits a key file into its header line's key id and its base64 line. The file is exactly
// two lines, each ending in '\n'.
bool split_key_file(const std::string& text, const char* header, std::string& id_hex,
                    std::string& b64) {
  const std::size_t nl = text.find('\n');
  if (nl == std::string::npos || nl + 1 >= text.size() || text.back() != '\n') return false;
  const std::string first = text.substr(0, nl);
  b64 = text.substr(nl + 1, text.size() - nl - 2);
  if (b64.find('\n') != std::string::npos) return false;
  const std::size_t hl = std::strlen(header);
  if (first.compare(0, hl, header) != 0) return false;
  id_hex = first.substr(hl);
  return id_hex.size() == 2 * kKeyIdBytes;
}

// An open file descriptor closed on every way out of the scope (errors are exceptions here).
struct OwnedFd {
  int fd;
  explicit OwnedFd(int f) : fd(f) {}
  OwnedFd(const OwnedFd&) = delete;
  OwnedFd& operator=(const OwnedFd&) = delete;
  ~OwnedFd() {
    if (fd >= 0) ::close(fd);
  }
};

std::string read_small_file(int fd, const std::string& path) {
  std::string text;
  char buf[512];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int e = errno;
      sodium_memzero(buf, sizeof buf);
      throw SignatureError(path + ": read: " + std::strerror(e));
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > kMaxKeyFileBytes) {
      sodium_memzero(buf, sizeof buf);
      sodium_memzero(text.data(), text.size());
      throw SignatureError(path + ": not a key file (larger than " +
                           std::to_string(kMaxKeyFileBytes) + " bytes)");
    }
  }
  sodium_memzero(buf, sizeof buf);
  return text;
}

void put_u16(crypto_sign_state* st, std::uint16_t v) {
  std::uint8_t b[2];
  store_le(b, v);
  crypto_sign_update(st, b, sizeof b);
}
void put_u32(crypto_sign_state* st, std::uint32_t v) {
  std::uint8_t b[4];
  store_le(b, v);
  crypto_sign_update(st, b, sizeof b);
}
void put_u64(crypto_sign_state* st, std::uint64_t v) {
  std::uint8_t b[8];
  store_le(b, v);
  crypto_sign_update(st, b, sizeof b);
}

void begin_message(crypto_sign_state* st, std::uint16_t major, std::uint16_t minor,
                   const std::array<std::uint8_t, kKeyIdBytes>& key_id, std::uint32_t sections) {
  crypto_sign_init(st);
  crypto_sign_update(st, reinterpret_cast<const unsigned char*>(kDomain), sizeof kDomain);
  put_u16(st, major);
  put_u16(st, minor);
  put_u32(st, kSignAlgorithmEd25519ph);
  crypto_sign_update(st, key_id.data(), key_id.size());
  put_u32(st, sections);
}

void add_section(crypto_sign_state* st, const std::string& tag, ElementType type,
                 std::span<const std::uint8_t> bytes) {
  std::uint8_t t[kTagBytes] = {};
  std::copy(tag.begin(), tag.end(), t);
  crypto_sign_update(st, t, sizeof t);
  put_u32(st, static_cast<std::uint32_t>(type));
  put_u64(st, bytes.size());
  crypto_sign_update(st, bytes.data(), bytes.size());
}

struct ParsedSign {
  bool present = false;
  std::array<std::uint8_t, kKeyIdBytes> key_id{};
  std::array<std::uint8_t, kSignatureBytes> signature{};
};

ParsedSign parse_sign(const LutFile& file) {
  ParsedSign p;
  const auto& secs = file.sections();
  for (std::size_t i = 0; i < secs.size(); ++i) {
    if (secs[i].tag != kSignTag) continue;
    if (i + 1 != secs.size())
      throw SignatureError(file.source() + ": section '" + secs[i + 1].tag +
                           "' follows the SIGN section (a signature covers the sections before it "
                           "and must be the last section)");
    if (secs[i].type != ElementType::kBytes || secs[i].size != kSignSectionBytes)
      throw SignatureError(file.source() + ": section 'SIGN' is not an " +
                           std::to_string(kSignSectionBytes) + "-byte signature record");
    ByteReader r = file.reader(kSignTag);
    const auto algorithm = r.get<std::uint32_t>("algorithm");
    const auto reserved = r.get<std::uint32_t>("reserved");
    if (algorithm != kSignAlgorithmEd25519ph)
      throw SignatureError(file.source() + ": section 'SIGN': unknown signature algorithm " +
                           std::to_string(algorithm) + " (this reader knows 1, Ed25519ph)");
    if (reserved != 0)
      throw SignatureError(file.source() + ": section 'SIGN': reserved bytes are not zero");
    const auto id = r.get_array<std::uint8_t>(kKeyIdBytes, "key id");
    const auto sig = r.get_array<std::uint8_t>(kSignatureBytes, "signature");
    r.expect_end();
    std::copy(id.begin(), id.end(), p.key_id.begin());
    std::copy(sig.begin(), sig.end(), p.signature.begin());
    p.present = true;
  }
  return p;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Keys

PublicKey::PublicKey(const std::array<std::uint8_t, kBytes>& bytes)
    : bytes_(bytes), id_(key_id_of(bytes)) {}

std::string PublicKey::id_hex() const { return hex_lower(id_); }

std::string PublicKey::file_text() const {
  return std::string(kPublicHeader) + id_hex() + "\n" + base64(bytes_) + "\n";
}

PublicKey PublicKey::read(const std::string& path) {
  ensure_sodium();
  const OwnedFd file(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (file.fd < 0)
    throw SignatureError(path + ": cannot open the public key: " + std::strerror(errno));
  const std::string text = read_small_file(file.fd, path);
  std::string id, b64;
  if (text.rfind(kSecretHeader, 0) == 0)
    throw SignatureError(path + ": is a secret key file; give the public key (KEYBASE.pub)");
  if (!split_key_file(text, kPublicHeader, id, b64))
    throw SignatureError(path + ": not a public key file (expected a line '" + kPublicHeader +
                         "KEYID' and a line of base64)");
  std::array<std::uint8_t, kBytes> pk{};
  if (!unbase64(b64, pk)) throw SignatureError(path + ": public key is not 32 bytes of base64");
  PublicKey k(pk);
  if (k.id_hex() != id)
    throw SignatureError(path + ": damaged public key file (key id " + id + " in the header, " +
                         k.id_hex() + " from the key)");
  return k;
}

SecretKey::SecretKey(SecretKey&& other) noexcept : secret_(other.secret_), public_(other.public_) {
  other.secret_ = nullptr;
}

SecretKey::~SecretKey() {
  if (secret_ != nullptr) sodium_free(secret_);  // wipes before freeing
}

SecretKey SecretKey::generate() {
  ensure_sodium();
  auto* sk = static_cast<std::uint8_t*>(sodium_malloc(crypto_sign_SECRETKEYBYTES));
  if (sk == nullptr) throw SignatureError("cannot allocate guarded memory for a key");
  std::array<std::uint8_t, PublicKey::kBytes> pk{};
  crypto_sign_keypair(pk.data(), sk);
  return SecretKey(sk, PublicKey(pk));
}

SecretKey SecretKey::read(const std::string& path) {
  ensure_sodium();
  const OwnedFd file(::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NOFOLLOW));
  if (file.fd < 0)
    throw SignatureError(path + ": cannot open the secret key: " + std::strerror(errno));
  struct stat st {};
  if (::fstat(file.fd, &st) != 0 || !S_ISREG(st.st_mode)) {
    throw SignatureError(path + ": the secret key is not a regular file");
  }
  if ((st.st_mode & 077) != 0) {
    char mode[8];
    std::snprintf(mode, sizeof mode, "%04o", static_cast<unsigned>(st.st_mode & 07777));
    throw SignatureError(path + ": secret key file is accessible by group or others (mode " + mode +
                         "); refusing to use it (chmod 600 " + path + ")");
  }
  std::string text = read_small_file(file.fd, path);  // wiped below
  std::string id, b64;
  const bool shaped = split_key_file(text, kSecretHeader, id, b64);
  auto* seed = static_cast<std::uint8_t*>(sodium_malloc(kSeedBytes));
  auto* sk = static_cast<std::uint8_t*>(sodium_malloc(crypto_sign_SECRETKEYBYTES));
  const bool decoded =
      shaped && seed != nullptr && sk != nullptr && unbase64(b64, std::span(seed, kSeedBytes));
  std::array<std::uint8_t, PublicKey::kBytes> pk{};
  if (decoded) crypto_sign_seed_keypair(pk.data(), sk, seed);
  if (seed != nullptr) sodium_free(seed);
  const bool is_public = text.rfind(kPublicHeader, 0) == 0;
  sodium_memzero(text.data(), text.size());
  sodium_memzero(b64.data(), b64.size());
  if (!decoded) {
    if (sk != nullptr) sodium_free(sk);
    if (is_public)
      throw SignatureError(path +
                           ": is a public key file; --sign needs the secret key (KEYBASE.key)");
    throw SignatureError(path + ": not a secret key file (expected a line '" + kSecretHeader +
                         "KEYID' and a line of base64 holding 32 bytes)");
  }
  SecretKey key(sk, PublicKey(pk));
  if (key.public_key().id_hex() != id)
    throw SignatureError(path + ": damaged secret key file (key id " + id + " in the header, " +
                         key.public_key().id_hex() + " from the key)");
  return key;
}

std::string SecretKey::file_text() const {
  // The seed is the first half of libsodium's secret key.
  return std::string(kSecretHeader) + public_.id_hex() + "\n" +
         base64(std::span(secret_, kSeedBytes)) + "\n";
}

std::array<std::string, 2> write_key_files(const SecretKey& key, const std::string& keybase) {
  const std::string pub = keybase + ".pub", sec = keybase + ".key";
  auto write_new = [](const std::string& path, const std::string& text, mode_t mode) {
    const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC | O_NOFOLLOW, mode);
    if (fd < 0) {
      if (errno == EEXIST)
        throw SignatureError(path + ": exists; refusing to overwrite a key file");
      throw SignatureError(path + ": cannot create: " + std::strerror(errno));
    }
    // The umask may have removed bits; set exactly the intended mode.
    bool ok = ::fchmod(fd, mode) == 0;
    std::size_t done = 0;
    while (ok && done < text.size()) {
      const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
      if (n < 0 && errno == EINTR) continue;
      if (n <= 0)
        ok = false;
      else
        done += static_cast<std::size_t>(n);
    }
    ok = ::fsync(fd) == 0 && ok;
    ok = ::close(fd) == 0 && ok;
    if (!ok) {
      ::unlink(path.c_str());
      throw SignatureError(path + ": write failed");
    }
  };
  // Both are checked before either is written, so a failure never leaves half a pair.
  for (const std::string& p : {pub, sec}) {
    struct stat st {};
    if (::lstat(p.c_str(), &st) == 0)
      throw SignatureError(p + ": exists; refusing to overwrite a key file");
  }
  std::string secret_text = key.file_text();
  try {
    write_new(sec, secret_text, 0600);
  } catch (...) {
    sodium_memzero(secret_text.data(), secret_text.size());
    throw;
  }
  sodium_memzero(secret_text.data(), secret_text.size());
  try {
    write_new(pub, key.public_key().file_text(), 0644);
  } catch (...) {
    ::unlink(sec.c_str());
    throw;
  }
  return {pub, sec};
}

// ---------------------------------------------------------------------------------------------
// Signing and verification

void sign(FileWriter& writer, const SecretKey& key) {
  ensure_sodium();
  const auto& secs = writer.sections();
  for (const auto& s : secs)
    if (s.tag == kSignTag)
      throw SignatureError("the table is already signed (it has a SIGN section)");
  crypto_sign_state st;
  const auto& id = key.public_key().id();
  begin_message(&st, kFormatVersionMajor, kFormatVersionMinor, id,
                static_cast<std::uint32_t>(secs.size()));
  for (const auto& s : secs) add_section(&st, s.tag, s.type, s.bytes);
  std::array<std::uint8_t, kSignatureBytes> sig{};
  crypto_sign_final_create(&st, sig.data(), nullptr, key.secret_);
  sodium_memzero(&st, sizeof st);
  ByteWriter w;
  w.put(kSignAlgorithmEd25519ph);
  w.put(std::uint32_t{0});
  w.put_array(std::span<const std::uint8_t>(id));
  w.put_array(std::span<const std::uint8_t>(sig));
  writer.add(kSignTag, ElementType::kBytes, w.take());
}

void sign_file(const std::string& in_path, const std::string& out_path, const SecretKey& key) {
  const LutFile file = LutFile::read(in_path);
  FileWriter w;
  for (const auto& s : file.sections()) {
    if (s.tag == kSignTag) continue;
    const auto b = file.bytes(s.tag);
    w.add(s.tag, s.type, std::vector<std::uint8_t>(b.begin(), b.end()));
  }
  sign(w, key);
  w.write(out_path);
}

SignatureInfo signature_info(const LutFile& file) {
  ensure_sodium();
  const ParsedSign p = parse_sign(file);
  SignatureInfo info;
  info.present = p.present;
  if (p.present) info.key_id_hex = hex_lower(p.key_id);
  return info;
}

void verify_signature(const LutFile& file, const PublicKey& trusted) {
  ensure_sodium();
  const ParsedSign p = parse_sign(file);
  if (!p.present)
    throw SignatureError(file.source() +
                         ": not signed (no SIGN section); a table signed by the trusted key " +
                         trusted.id_hex() + " is required");
  if (p.key_id != trusted.id())
    throw SignatureError(file.source() + ": signed by key " + hex_lower(p.key_id) +
                         ", not by the trusted key " + trusted.id_hex());
  const auto& secs = file.sections();
  crypto_sign_state st;
  begin_message(&st, file.version_major(), file.version_minor(), p.key_id,
                static_cast<std::uint32_t>(secs.size() - 1));
  for (std::size_t i = 0; i + 1 < secs.size(); ++i)
    add_section(&st, secs[i].tag, secs[i].type, file.bytes(secs[i].tag));
  if (crypto_sign_final_verify(&st, p.signature.data(), trusted.bytes().data()) != 0)
    throw SignatureError(file.source() + ": signature does not verify against the trusted key " +
                         trusted.id_hex() + " (the file was altered after signing)");
}

}  // namespace brdf::lut
