#include "lut/site/site_signature.h"

#include <sodium.h>

#include <algorithm>
#include <array>
#include <vector>

namespace brdf::site {

namespace {

constexpr char kDomain[16] = {'B', 'R', 'D', 'F', '-', 'L', 'U', 'T',
                              '-', 'S', 'I', 'G', 'N', 0,   0,   0};
constexpr std::size_t kChunkBytes = std::size_t{1} << 20;

template <lut::Scalar T>
void put(crypto_sign_state* st, T v) {
  std::uint8_t b[sizeof(T)];
  lut::store_le(b, v);
  crypto_sign_update(st, b, sizeof b);
}

}  // namespace

void verify_site_signature(const SiteReader& site, const lut::PublicKey& trusted) {
  if (sodium_init() < 0) throw lut::SignatureError("libsodium failed to initialize");
  const auto& dir = site.directory();
  const std::string& src = site.path();
  if (dir.empty() || dir.back().tag != lut::kSignTag)
    throw lut::SignatureError(src +
                              ": not signed (no SIGN section); a pack signed by the trusted key " +
                              trusted.id_hex() + " is required");
  std::array<std::uint8_t, lut::kSignSectionBytes> rec{};
  site.read_bytes(dir.back().offset, rec);
  lut::ByteReader r(rec, lut::kSignTag);
  if (r.get<std::uint32_t>("algorithm") != lut::kSignAlgorithmEd25519ph ||
      r.get<std::uint32_t>("reserved") != 0)
    throw lut::SignatureError(src +
                              ": section 'SIGN': unknown algorithm or reserved bytes not zero");
  const auto id = r.get_array<std::uint8_t>(lut::kKeyIdBytes, "key id");
  const auto sig = r.get_array<std::uint8_t>(crypto_sign_BYTES, "signature");
  if (!std::equal(id.begin(), id.end(), trusted.id().begin()))
    throw lut::SignatureError(src + ": signed by key " + lut::hex_lower(id) +
                              ", not by the trusted key " + trusted.id_hex());
  crypto_sign_state st;
  crypto_sign_init(&st);
  crypto_sign_update(&st, reinterpret_cast<const unsigned char*>(kDomain), sizeof kDomain);
  put(&st, lut::kFormatVersionMajor);
  put(&st, site.version_minor());
  put(&st, lut::kSignAlgorithmEd25519ph);
  crypto_sign_update(&st, id.data(), id.size());
  put(&st, static_cast<std::uint32_t>(dir.size() - 1));
  std::vector<std::uint8_t> chunk(kChunkBytes);
  for (std::size_t k = 0; k + 1 < dir.size(); ++k) {
    const lut::SectionInfo& s = dir[k];
    std::uint8_t tag[lut::kTagBytes] = {};
    std::copy(s.tag.begin(), s.tag.end(), tag);
    crypto_sign_update(&st, tag, sizeof tag);
    put(&st, static_cast<std::uint32_t>(s.type));
    put(&st, s.size);
    for (std::uint64_t done = 0; done < s.size;) {
      const std::size_t n =
          static_cast<std::size_t>(std::min<std::uint64_t>(kChunkBytes, s.size - done));
      site.read_bytes(s.offset + done, std::span(chunk.data(), n));
      crypto_sign_update(&st, chunk.data(), n);
      done += n;
    }
  }
  if (crypto_sign_final_verify(&st, sig.data(), trusted.bytes().data()) != 0)
    throw lut::SignatureError(src + ": signature does not verify against the trusted key " +
                              trusted.id_hex() + " (the pack was altered after signing)");
}

}  // namespace brdf::site
