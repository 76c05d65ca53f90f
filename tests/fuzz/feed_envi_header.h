#pragma once
// Fuzz feed: ENVI headers, both readers: the host harness's (host/envi_header.h, every field)
// and the baker's band list (lut/bake/scene.h parse_envi_bands). Property of a header the host
// reader accepts: format_envi_header writes a header that reads back to the same fields
// (sizes, type, interleave, byte order, lists bit for bit, names, description, extra fields).
#include <cstring>
#include <string>
#include <vector>

#include "host/envi_header.h"
#include "lut/bake/scene.h"
#include "lut/physics/errors.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline bool same_list(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() &&
         (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0);
}

inline Outcome feed_envi_header(Bytes data) {
  const std::string text = as_text(data);
  try {
    (void)bake::parse_envi_bands(text, "fuzz.hdr");
  } catch (const phys::InputError&) {
    // Refused by the baker's reader: documented; the host reader is tried regardless.
  }
  host::EnviHeader h;
  try {
    h = host::parse_envi_header(text, "fuzz.hdr");
  } catch (const phys::InputError&) { return Outcome::kRejected; }
  for (const auto& [key, value] : h.extra) {
    (void)h.line_of(key);
    try {
      (void)host::parse_number_list(value, "fuzz.hdr");
    } catch (const phys::InputError&) {
      // Not a number list: documented refusal.
    }
  }
  (void)h.data_bytes();
  const std::string written = host::format_envi_header(h);
  host::EnviHeader back;
  try {
    back = host::parse_envi_header(written, "fuzz-rewritten.hdr");
  } catch (const phys::InputError& e) {
    property_failed("envi: format_envi_header of an accepted header is refused",
                    std::string(e.what()) + "\n--- written:\n" + written);
  }
  const bool same = back.samples == h.samples && back.lines == h.lines && back.bands == h.bands &&
                    back.header_offset == h.header_offset && back.data_type == h.data_type &&
                    back.interleave == h.interleave && back.byte_order == h.byte_order &&
                    back.description == h.description &&
                    same_list(back.wavelength_um, h.wavelength_um) &&
                    same_list(back.fwhm_um, h.fwhm_um) && same_list(back.data_gain, h.data_gain) &&
                    same_list(back.data_offset, h.data_offset) && back.band_names == h.band_names &&
                    back.extra == h.extra;
  if (!same) property_failed("envi: the written header reads back different fields", written);
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
