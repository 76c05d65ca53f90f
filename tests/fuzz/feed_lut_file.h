#pragma once
// Fuzz feed: correction files, the board's loading path end to end: the container
// (lut/format: magic, version, checksums, directory), the table (lut/runtime load_table: every
// section and invariant), the kernel built on an accepted table (Corrector) run on a few pixels
// inside, at the edge of and outside the domain, with in-range, saturated and invalid radiances,
// and the firmware's LutHolder loading the same bytes from a file.
// Property: a table that load_table accepts also passes validate_table (nothing reaches the kernel
// unchecked) and LutHolder publishes it.
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "firmware/pipeline/lut_holder.h"
#include "lut/format/errors.h"
#include "lut/format/lut_file.h"
#include "lut/runtime/correction_table.h"
#include "lut/runtime/kernel.h"
#include "tests/fuzz/fuzz_support.h"

namespace brdf::fuzz {

inline void run_kernel(const rt::CorrectionTable& t) {
  const rt::Corrector c(t);
  const std::uint32_t nb = c.bands();
  std::vector<float> e(nb), temp(nb), glint(nb), delta(nb), scratch(nb);
  const rt::PixelOutputs out{e, temp, glint, delta};
  constexpr double kDeg = 57.29577951308232;
  const double ti[] = {t.theta_i_lo * kDeg, 0.5 * (t.theta_i_lo + t.theta_i_hi) * kDeg,
                       t.theta_i_hi * kDeg, 89.0, 95.0};
  const double ts[] = {t.theta_s_lo * kDeg, t.theta_s_hi * kDeg, 60.0};
  const double dphi[] = {180.0, 90.0, 0.0};
  // Radiances: the middle node of each band's brightness table, a saturated value, invalid ones.
  std::vector<float> mid(nb), high(nb, 1e30f), bad(nb);
  for (std::uint32_t b = 0; b < nb; ++b) {
    mid[b] = rt::bt_node_radiance(t.bt, b, t.bt.count[b] / 2);
    bad[b] = b % 3 == 0 ? std::numeric_limits<float>::quiet_NaN() : (b % 3 == 1 ? -1.0f : 0.0f);
  }
  const std::uint32_t materials = static_cast<std::uint32_t>(t.materials.size());
  for (std::uint32_t m = 0; m <= materials && m < 8; ++m) {  // m == materials: unknown index
    for (double a : ti)
      for (double s : ts)
        for (double d : dphi) {
          const rt::PixelGeometry g = rt::geometry_from_angles_deg(a, s, d);
          for (const auto* L : {&mid, &high, &bad}) (void)c.correct_pixel(*L, g, m, out);
          if (m < materials) {
            c.solar_radiance(g, m, scratch);
            c.emissivity(g, m, scratch);
          }
        }
  }
  for (std::uint32_t b = 0; b < nb && b < 16; ++b) {
    bool outside = false;
    (void)c.brightness_temperature(b, mid[b], &outside);
    (void)c.brightness_temperature(b, 0.0f, &outside);
    (void)fw::radiance_for_temperature(t, b, 0.5 * (t.bt.t_lo_K + t.bt.t_hi_K));
  }
}

inline Outcome feed_lut_file(Bytes data) {
  rt::CorrectionTable table;
  try {
    const lut::LutFile file =
        lut::LutFile::parse(std::vector<std::uint8_t>(data.begin(), data.end()), "fuzz.lut");
    (void)file.has("META");
    table = rt::load_table(file);
  } catch (const lut::FormatError&) { return Outcome::kRejected; }
  try {
    rt::validate_table(table, "fuzz.lut");
  } catch (const lut::FormatError& e) {
    property_failed("lut: load_table accepted a table that validate_table refuses", e.what());
  }
  run_kernel(table);

  MemFile file;
  file.assign(data);
  fw::LutHolder holder(fw::LutRequirements{});
  std::string message;
  if (!holder.load(file.path(), message))
    property_failed("lut: LutHolder refuses a table that load_table accepts", message);
  const fw::LoadedLut* loaded = holder.acquire();
  if (loaded == nullptr || loaded->corrector == nullptr) property_failed("lut: nothing published");
  return Outcome::kAccepted;
}

}  // namespace brdf::fuzz
