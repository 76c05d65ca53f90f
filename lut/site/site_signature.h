#pragma once
// Verification of a site pack's Ed25519ph signature (lut/format/signature.h), streamed from the
// file in bounded chunks so that a pack larger than memory (or than lut::LutFile's 4 GiB
// limit) is verified without loading it. Library brdf_site_signature (lut/site + libsodium;
// the firmware links it as it links brdf_signature). The signed message is exactly the one
// lut::sign builds for any container file, so a pack signed by `brdf site --sign` verifies
// here and with lut::verify_signature alike.
#include "lut/format/signature.h"
#include "lut/site/site_pack.h"

namespace brdf::site {

// SignatureError, starting with the pack's path, when it is not signed, signed by another key,
// or altered after signing.
void verify_site_signature(const SiteReader& site, const lut::PublicKey& trusted);

}  // namespace brdf::site
