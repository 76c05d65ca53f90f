// `brdf lut-info`: what a correction file holds (lut/format + lut/runtime).
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>

#include "lut/format/lut_file.h"
#include "lut/format/signature.h"
#include "lut/runtime/correction_table.h"
#include "tools/brdf/args.h"
#include "tools/brdf/command.h"

namespace brdf::cli {
namespace {

const char* kHelp =
    "usage: brdf lut-info S.lut [--trust-key PUB] [--report] [--scene-text]\n"
    "\n"
    "Validates a correction file completely (magic, version, every section's CRC-32, layout,\n"
    "table invariants) and prints its format version, sections, provenance (tool, scene, model\n"
    "files and their CRC-32, budget and the error achieved at bake time), bands, geometry domain,\n"
    "brightness tables and, per material, how its solar term and emissivity are represented\n"
    "with their sizes. A corrupt, truncated, wrong-version or wrong-checksum file is refused\n"
    "with one line naming the problem (exit status 2). Prints whether the file is signed and\n"
    "by which key id.\n"
    "  --trust-key PUB  verify the Ed25519 signature against the public key file PUB (`brdf\n"
    "                   keygen`): an unsigned, altered or otherwise-signed file is refused (exit\n"
    "                   status 2), exactly as `brdf-sensor --trust-key PUB` refuses it\n"
    "  --report      also print the bake report stored in the file\n"
    "  --scene-text  also print the scene and model files stored in the file\n"
    "Units and conventions of the printout: angles in degrees (theta_i: local sun zenith,\n"
    "theta_s: local view zenith, both from the facet normal), wavelengths and FWHM in um,\n"
    "radiances (L_path, L_down, L_sat, the solar table's floor) in W m^-2 sr^-1 um^-1, E_sun in\n"
    "W m^-2 um^-1 at normal incidence, tau and eps dimensionless, temperatures in K. The solar\n"
    "table's p and q axes are the half-vector slopes (h_x, |h_y|) / h_z in the frame where the\n"
    "sun's azimuth is 0 (0, 0 = the specular direction); sizes are in bytes or KiB of the\n"
    "fixed-point tables (docs/lut-format.md describes every section and Q format).\n";

const char* solar_name(rt::SolarKind k) {
  switch (k) {
    case rt::SolarKind::kNone: return "dropped";
    case rt::SolarKind::kLambertian: return "lambertian (c_b cos theta_i)";
    case rt::SolarKind::kTable: return "log2 table";
  }
  return "?";
}

std::string axis_text(const rt::Axis& a, double scale) {
  char buf[160];
  std::snprintf(buf, sizeof buf, "%u nodes %.6g..%.6g%s", a.n, a.lo * scale, a.hi * scale,
                a.mapping == rt::AxisMapping::kAsinh ? " (asinh)" : "");
  return buf;
}

int run_lut_info(int argc, char** argv) {
  Args args(argc, argv, {"trust-key"}, {"report", "scene-text"});
  if (args.help()) {
    std::fputs(kHelp, stdout);
    return 0;
  }
  if (args.positional().size() != 1) throw UsageError("expected one file name (see --help)");
  const std::string path = args.positional()[0];
  lut::LutFile file;
  rt::CorrectionTable t;
  lut::SignatureInfo signature;
  try {
    std::optional<lut::PublicKey> trusted;
    if (const auto key_path = args.get("trust-key"))
      trusted.emplace(lut::PublicKey::read(*key_path));
    file = lut::LutFile::read(path);
    // As on the board: authenticity first, then the table's content.
    if (trusted) lut::verify_signature(file, *trusted);
    signature = lut::signature_info(file);
    t = rt::load_table(file);
  } catch (const lut::FormatError& e) {
    std::fprintf(stderr, "brdf lut-info: %s\n", e.what());
    return 2;
  }
  constexpr double kDeg = 180.0 / 3.14159265358979323846;
  std::printf(
      "file %s: correction table format %u.%u, %llu bytes, %zu sections (all CRC-32 verified)\n",
      path.c_str(), file.version_major(), file.version_minor(),
      static_cast<unsigned long long>(file.file_bytes()), file.sections().size());
  for (const auto& s : file.sections())
    std::printf("  %-16s %-5s %10llu bytes  crc32 %08x\n", s.tag.c_str(),
                lut::element_type_name(s.type), static_cast<unsigned long long>(s.size), s.crc);
  if (!signature.present)
    std::printf("signature: none (unsigned)\n");
  else if (args.has("trust-key"))
    std::printf("signature: Ed25519ph by key %s, verified against %s\n",
                signature.key_id_hex.c_str(), args.get("trust-key")->c_str());
  else
    std::printf("signature: Ed25519ph by key %s (not verified: no --trust-key)\n",
                signature.key_id_hex.c_str());
  if (file.has("PROV")) std::printf("provenance:\n%s", file.text("PROV").c_str());
  const std::uint32_t nb = t.bands();
  std::printf("bands: %u, %.4g..%.4g um (fwhm %.4g..%.4g um)\n", nb, t.center_um.front(),
              t.center_um.back(), t.fwhm_um.front(), t.fwhm_um.back());
  std::printf("domain: theta_i %.4g..%.4g deg, theta_s %.4g..%.4g deg; glint mask above %.3g\n",
              t.theta_i_lo * kDeg, t.theta_i_hi * kDeg, t.theta_s_lo * kDeg, t.theta_s_hi * kDeg,
              t.glint_threshold);
  std::printf(
      "atmosphere (band 0): tau %.6g, L_path %.6g, L_down %.6g, E_sun %.6g, L_sat %.6g\n",
      t.atmosphere.value(0, rt::kColTransmission), t.atmosphere.value(0, rt::kColPathRadiance),
      t.atmosphere.value(0, rt::kColDownwelling), t.atmosphere.value(0, rt::kColSolarIrradiance),
      t.atmosphere.value(0, rt::kColSaturation));
  std::printf(
      "brightness tables: UQ16.16 K over %.4g..%.4g K, %u segments per octave, %zu nodes (%zu "
      "KiB)\n",
      t.bt.t_lo_K, t.bt.t_hi_K, 1u << (23 - t.bt.segment_shift), t.bt.values.size(),
      t.bt.values.size() * 4 / 1024);
  for (std::size_t m = 0; m < t.materials.size(); ++m) {
    const rt::MaterialTable& mt = t.materials[m];
    std::printf("material %zu '%s': solar term %s", m, mt.name.c_str(), solar_name(mt.solar));
    if (mt.solar == rt::SolarKind::kTable) {
      std::printf(", rank %u, theta_i %s deg, p %s, q %s, floor %.3g W m^-2 sr^-1 um^-1 (%zu KiB)",
                  mt.basis.cols, axis_text(mt.axis_theta_i, kDeg).c_str(),
                  axis_text(mt.axis_p, 1).c_str(), axis_text(mt.axis_q, 1).c_str(),
                  mt.floor_radiance,
                  (mt.basis.raw.size() + mt.weights.raw.size() + mt.offset.raw.size()) * 4 / 1024);
    }
    std::printf("\n  emissivity: %s",
                mt.emissivity == rt::EmissivityKind::kConstant ? "constant" : "table");
    if (mt.emissivity == rt::EmissivityKind::kTable)
      std::printf(" over theta_s %s deg", axis_text(mt.axis_theta_s, kDeg).c_str());
    double lo = 1, hi = 0;
    for (std::uint32_t r = 0; r < mt.eps.rows; ++r)
      for (std::uint32_t b = 0; b < nb; ++b) {
        lo = std::min(lo, mt.eps.value(r, b));
        hi = std::max(hi, mt.eps.value(r, b));
      }
    std::printf(", eps %.4g..%.4g\n", lo, hi);
    if (mt.has_coherent()) {
      double cmax = 0;
      for (std::uint32_t r = 0; r < mt.coherent.rows; ++r)
        for (std::uint32_t b = 0; b < nb; ++b) cmax = std::max(cmax, mt.coherent.value(r, b));
      std::printf(
          "  coherent part: exp(-g_s) F over theta_i %s deg, up to %.4g; the sun's mirror image "
          "(radius %.4g deg) against the pixel's cone (IFOV %.4g mrad)\n",
          axis_text(mt.axis_coherent, kDeg).c_str(), cmax, t.coherent.image_radius_rad() * kDeg,
          t.coherent.ifov_rad * 1e3);
    }
  }
  if (args.has("report") && file.has("REPORT"))
    std::printf("bake report:\n%s", file.text("REPORT").c_str());
  if (args.has("scene-text")) {
    for (const auto& s : file.sections())
      if (s.type == lut::ElementType::kText && (s.tag == "SCENE" || s.tag.rfind("MODEL.", 0) == 0))
        std::printf("--- %s\n%s\n", s.tag.c_str(), file.text(s.tag).c_str());
  }
  return 0;
}

const Registration reg{
    {"lut-info", "print what a correction table file holds (validated)", &run_lut_info}};

}  // namespace
}  // namespace brdf::cli
