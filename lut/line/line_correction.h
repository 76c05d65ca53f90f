#pragma once
// The per-line correction: one push-broom line of band radiances, its per-pixel geometry and
// materials, through the per-pixel kernel (lut/runtime/kernel.h), with the kernel's flags merged
// into the flags the caller already set (calibration, navigation and time quality).
//
// One implementation for the board (firmware/pipeline: band-interleaved lines, one w_i per
// line) and the host replay (host/replay: pixel-interleaved blocks, w_i per pixel), so that the
// two cannot drift: for the same radiances, directions, materials and kernel path both produce
// the same bits (the kernel is a pure function of one pixel's inputs; the layout changes only
// where the values are read and written).
//
// Layouts of the radiance and the four spectral outputs (pixels x bands float32):
//   kBandInterleaved  value (b, x) at b * pixels + x (a BIL line, as the board's sink writes):
//                     tiles of kPixelTile pixels are transposed into scratch allocated at
//                     construction, corrected pixel by pixel and transposed back, so reads and
//                     writes of the line stay contiguous runs of the tile's width;
//   kPixelInterleaved value (b, x) at x * bands + b (BIP): the kernel reads and writes in place.
// Per pixel the kernel gets one rt::PixelInputs (docs/per-pixel-inputs.md): the geometry from
// w_i and w_s, the material, the flags already known (LineOutputs::flags on entry: calibration,
// navigation, off site, no data) as preset_flags, and the terrain shadow as sun_blocked.
// No allocation per line: every buffer is sized by the constructor's max_pixels and bands.
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "lut/runtime/kernel.h"

namespace brdf::line {

enum class Layout { kBandInterleaved, kPixelInterleaved };

// Directions are unit vectors in each pixel's surface frame (z = the facet normal, the frame
// of rt::prepare_geometry): w_i towards the sun, w_s towards the sensor.
struct LineInputs {
  std::span<const float> radiance_W_m2_sr_um;  // pixels * bands, in `layout`
  Layout layout = Layout::kPixelInterleaved;
  const double* wi = nullptr;  // 3 per pixel, or 3 for the whole line (wi_per_pixel = false)
  bool wi_per_pixel = true;
  const double* ws = nullptr;  // 3 per pixel
  // Table material index per pixel, or one value for the whole line (size 1); rt::kNoMaterial:
  // no correction (the site's `none`, off site, no data: NaN products, rt::kFlagNoMaterial).
  std::span<const std::uint32_t> material;
  // Per pixel, nonzero where the terrain hides the sun (L_S = 0, rt::kFlagTerrainShadow); empty:
  // the sun is seen by every pixel.
  std::span<const std::uint8_t> sun_blocked;
  // Flags every pixel of the line carries (the board's nav and trigger quality, the replay's
  // nav and time quality), OR-ed into each pixel's presets.
  std::uint32_t line_flags = 0;
};

struct LineOutputs {
  // pixels * bands each, in the inputs' layout.
  std::span<float> emission, temperature_K, glint, lambertian_delta_K;
  // pixels: in, the flags already known per pixel (the kernel's preset_flags); out, the
  // kernel's result (those OR its own).
  std::span<std::uint32_t> flags;
};

class LineCorrector {
 public:
  static constexpr std::uint32_t kPixelTile = 16;

  LineCorrector(std::uint32_t max_pixels, std::uint32_t bands);

  std::uint32_t max_pixels() const { return max_pixels_; }
  std::uint32_t bands() const { return bands_; }

  // Corrects `pixels` pixels (<= max_pixels; the corrector's bands() == bands()). A size that
  // does not fit is a programmer error: std::invalid_argument.
  void correct(const rt::Corrector& corrector, std::uint32_t pixels, const LineInputs& in,
               const LineOutputs& out);

 private:
  void correct_bip(const rt::Corrector& corrector, std::uint32_t pixels, const LineInputs& in,
                   const LineOutputs& out) const;
  void correct_bil(const rt::Corrector& corrector, std::uint32_t pixels, const LineInputs& in,
                   const LineOutputs& out);

  std::uint32_t max_pixels_, bands_;
  // Scratch of the band-interleaved layout: kPixelTile pixels, each with its bands contiguous.
  std::vector<float> tile_radiance_, tile_emission_, tile_temperature_, tile_glint_, tile_delta_;
};

}  // namespace brdf::line
