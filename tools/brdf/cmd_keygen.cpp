// `brdf keygen`: an Ed25519 key pair for signing correction tables (lut/format/signature.h).
#include <cstdio>
#include <string>

#include "lut/format/signature.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {
namespace {

const char* kHelp =
    "usage: brdf keygen --out KEYBASE\n"
    "\n"
    "Creates an Ed25519 key pair (libsodium, from the operating system's random source) for\n"
    "signing correction tables:\n"
    "  KEYBASE.key  the secret signing key, mode 0600 (for `brdf bake --sign KEYBASE.key`);\n"
    "               keep it off the aircraft\n"
    "  KEYBASE.pub  the public key (for `brdf-sensor --trust-key KEYBASE.pub` and\n"
    "               `brdf lut-info --trust-key KEYBASE.pub`)\n"
    "Both are two-line text files: a header line naming the kind and the key id (the first 8\n"
    "bytes of SHA-512 of the public key, in hex) and the key in base64 (docs/security.md).\n"
    "Existing files are never overwritten. Prints the two paths and the key id, never the\n"
    "secret. Exit status 0, 1 when a file cannot be written, 2 on a usage error.\n";

int run_keygen(int argc, char** argv) {
  Args args(argc, argv, {"out"}, {});
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (!args.positional().empty())
    throw UsageError("unexpected argument '" + args.positional()[0] + "'");
  const std::string base = args.require("out");
  if (base.empty()) throw UsageError("--out needs a path prefix");
  try {
    const lut::SecretKey key = lut::SecretKey::generate();
    const auto paths = lut::write_key_files(key, base);
    std::printf("wrote %s (public) and %s (secret, mode 0600); key id %s\n", paths[0].c_str(),
                paths[1].c_str(), key.public_key().id_hex().c_str());
  } catch (const lut::SignatureError& e) {
    std::fprintf(stderr, "brdf keygen: %s\n", e.what());
    return 1;
  }
  return 0;
}

const Registration reg{
    {"keygen", "create an Ed25519 key pair for signing correction tables", &run_keygen}};

}  // namespace
}  // namespace brdf::cli
