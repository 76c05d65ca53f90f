#pragma once
// Per-pixel flags written to the `flags` product (uint32): the correction kernel's bits
// (lut/runtime/kernel.h, bits 0-8) and the firmware's own (bits 9-14; docs/per-pixel-inputs.md).
#include <cstdint>

namespace brdf::fw {

enum FirmwareFlag : std::uint32_t {
  kFwSaturatedCounts = 1u << 9,    // a band read 0xFFFF: radiance +FLT_MAX, corrected NaN
  kFwBadPixel = 1u << 10,          // some band is a bad detector element (calibration): NaN
  kFwNavStale = 1u << 11,          // the line's navigation is stale or absent (not within reach)
  kFwTimeNotLocked = 1u << 12,     // the line's time is in PPS holdover or free-running
  kFwNavExtrapolated = 1u << 13,   // the pose is extrapolated beyond nav_extrapolation_limit_s
  kFwTriggerUnmatched = 1u << 14,  // no trigger edge inside the pairing window
};

// Bits of a pixel that mean "do not trust these numbers" (docs/per-pixel-inputs.md): bits 0-8
// but glint (8) and sun below the horizon (6), and the pixels with no correction at all:
// off site (16), no material (17), a DEM hole (20); terrain shadow (18) and coherent glint (19)
// are information (the bands the coherent glint saturates carry bit 1).
inline constexpr std::uint32_t kMaskingFlags =
    (0x1FFu & ~(1u << 8) & ~(1u << 6)) | (1u << 16) | (1u << 17) | (1u << 20);

}  // namespace brdf::fw
