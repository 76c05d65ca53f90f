#pragma once
// Table authenticity: Ed25519 signatures (libsodium) carried in a table file's last section.
// Library brdf_signature (lut/format + libsodium; linked by the firmware and the tools). The
// decisions and their reasons are in docs/security.md and docs/lut-format.md section 6.
//
// What is signed. The SIGN section is the file's last section and holds (80 bytes, kBytes):
//     0  u32 algorithm   1 = Ed25519ph (RFC 8032: Ed25519 over the SHA-512 of the message)
//     4  u32 reserved    0
//     8  key_id[8]       first 8 bytes of SHA-512(public key)
//    16  signature[64]
// The message is the stream
//     "BRDF-LUT-SIGN\0\0\0" (16 bytes), u16 version_major, u16 version_minor, u32 algorithm,
//     key_id[8], u32 n (the sections before SIGN), then per section in directory order:
//     tag[16] (NUL padded), u32 element type, u64 size, the section's bytes
// (integers little-endian). It covers every section's tag, type, length and content and the
// format version; everything else in the file (header, directory, padding) is a function of
// those and is checked by the container (CRC-32s, zero padding, canonical bounds), so a file
// whose meaning differs from what was signed fails verification. Ed25519ph streams the file
// through SHA-512 once; no copy of the table is made.
//
// Key files (text, docs/security.md):
//     KEYBASE.pub   "brdf-lut-public-key ed25519 KEYID\n" + base64(32-byte public key) + "\n"
//     KEYBASE.key   "brdf-lut-secret-key ed25519 KEYID\n" + base64(32-byte seed) + "\n"
// The secret file is created with mode 0600 and refused when any group or other permission bit
// is set. No message ever contains secret material.
#include <array>
#include <cstdint>
#include <string>

#include "lut/format/errors.h"
#include "lut/format/lut_file.h"

namespace brdf::lut {

inline constexpr const char* kSignTag = "SIGN";
inline constexpr std::uint32_t kSignAlgorithmEd25519ph = 1;
inline constexpr std::size_t kSignSectionBytes = 80;
inline constexpr std::size_t kKeyIdBytes = 8;

// A signature or key problem (a kind of FormatError, so a table loader that refuses bad files
// refuses these too and keeps its previous table). Messages never include secret bytes.
class SignatureError : public FormatError {
 public:
  explicit SignatureError(const std::string& what) : FormatError(what) {}
};

class PublicKey {
 public:
  static constexpr std::size_t kBytes = 32;
  explicit PublicKey(const std::array<std::uint8_t, kBytes>& bytes);
  // Reads a KEYBASE.pub file; SignatureError naming the path and the problem.
  static PublicKey read(const std::string& path);
  const std::array<std::uint8_t, kBytes>& bytes() const { return bytes_; }
  const std::array<std::uint8_t, kKeyIdBytes>& id() const { return id_; }
  std::string id_hex() const;
  // The key file's text.
  std::string file_text() const;

 private:
  std::array<std::uint8_t, kBytes> bytes_;
  std::array<std::uint8_t, kKeyIdBytes> id_;
};

// The signing key, held in libsodium's guarded memory and wiped when destroyed.
class SecretKey {
 public:
  // A fresh key pair from the operating system's random source.
  static SecretKey generate();
  // Reads a KEYBASE.key file: SignatureError when it is readable or writable by group or
  // others (before reading a byte of it), not a secret key file, or damaged (its key id does
  // not match the key).
  static SecretKey read(const std::string& path);
  ~SecretKey();
  SecretKey(SecretKey&& other) noexcept;
  SecretKey& operator=(SecretKey&&) = delete;
  SecretKey(const SecretKey&) = delete;
  SecretKey& operator=(const SecretKey&) = delete;

  const PublicKey& public_key() const { return public_; }
  // The key file's text (secret: write it only through write_key_files).
  std::string file_text() const;

 private:
  friend void sign(FileWriter& writer, const SecretKey& key);
  explicit SecretKey(std::uint8_t* secret, const PublicKey& pk) : secret_(secret), public_(pk) {}
  std::uint8_t* secret_;  // libsodium secret key (seed || public key), 64 bytes, sodium_malloc
  PublicKey public_;
};

// Writes KEYBASE.pub (mode 0644) and KEYBASE.key (mode 0600, created exclusively: an existing
// file is never overwritten). Returns the two paths (pub first) or throws SignatureError.
std::array<std::string, 2> write_key_files(const SecretKey& key, const std::string& keybase);

// Appends the SIGN section over every section added so far. SignatureError when the writer
// already holds a SIGN section.
void sign(FileWriter& writer, const SecretKey& key);

// Reads and validates the table file `in_path` and writes it to `out_path` (atomically, may be
// the same path) with a SIGN section; a previous signature is replaced.
void sign_file(const std::string& in_path, const std::string& out_path, const SecretKey& key);

struct SignatureInfo {
  bool present = false;
  std::string key_id_hex;  // of the key that signed (empty when not signed)
};
// What the file's SIGN section says, without verifying it; SignatureError when a SIGN section
// is malformed or not the last section.
SignatureInfo signature_info(const LutFile& file);

// Verifies the file's signature against `trusted`. SignatureError, with a message starting
// with the file's source, when the file is not signed, signed by another key, or altered after
// signing.
void verify_signature(const LutFile& file, const PublicKey& trusted);

}  // namespace brdf::lut
