#include "lut/line/line_correction.h"

#include <algorithm>
#include <stdexcept>
#include <string>

namespace brdf::line {
namespace {

// The kernel's inputs of pixel x besides its radiances.
rt::PixelInputs pixel_inputs(const LineInputs& in, std::uint32_t preset_flags, std::size_t x) {
  rt::PixelInputs p;
  p.geometry = rt::prepare_geometry(in.wi_per_pixel ? in.wi + 3 * x : in.wi, in.ws + 3 * x);
  p.material = in.material.size() == 1 ? in.material[0] : in.material[x];
  p.preset_flags = preset_flags | in.line_flags;
  p.sun_blocked = !in.sun_blocked.empty() && in.sun_blocked[x] != 0;
  return p;
}

}  // namespace

LineCorrector::LineCorrector(std::uint32_t max_pixels, std::uint32_t bands)
    : max_pixels_(max_pixels),
      bands_(bands),
      tile_radiance_(std::size_t{kPixelTile} * bands),
      tile_emission_(tile_radiance_.size()),
      tile_temperature_(tile_radiance_.size()),
      tile_glint_(tile_radiance_.size()),
      tile_delta_(tile_radiance_.size()) {}

void LineCorrector::correct(const rt::Corrector& corrector, std::uint32_t pixels,
                            const LineInputs& in, const LineOutputs& out) {
  const std::size_t samples = std::size_t{pixels} * bands_;
  const bool fits = pixels <= max_pixels_ && corrector.bands() == bands_ &&
                    in.radiance_W_m2_sr_um.size() >= samples && out.emission.size() >= samples &&
                    out.temperature_K.size() >= samples && out.glint.size() >= samples &&
                    out.lambertian_delta_K.size() >= samples && out.flags.size() >= pixels &&
                    in.ws != nullptr && in.wi != nullptr &&
                    (in.material.size() == 1 || in.material.size() >= pixels) &&
                    (in.sun_blocked.empty() || in.sun_blocked.size() >= pixels);
  if (!fits)
    throw std::invalid_argument("LineCorrector::correct: " + std::to_string(pixels) + " pixels x " +
                                std::to_string(bands_) +
                                " bands do not fit the buffers given (max " +
                                std::to_string(max_pixels_) + " pixels)");
  if (in.layout == Layout::kPixelInterleaved)
    correct_bip(corrector, pixels, in, out);
  else
    correct_bil(corrector, pixels, in, out);
}

void LineCorrector::correct_bip(const rt::Corrector& corrector, std::uint32_t pixels,
                                const LineInputs& in, const LineOutputs& out) const {
  const std::size_t nb = bands_;
  for (std::size_t x = 0; x < pixels; ++x) {
    const std::size_t o = x * nb;
    const rt::PixelOutputs outs{out.emission.subspan(o, nb), out.temperature_K.subspan(o, nb),
                                out.glint.subspan(o, nb), out.lambertian_delta_K.subspan(o, nb)};
    out.flags[x] = corrector.correct_pixel(in.radiance_W_m2_sr_um.subspan(o, nb),
                                           pixel_inputs(in, out.flags[x], x), outs);
  }
}

void LineCorrector::correct_bil(const rt::Corrector& corrector, std::uint32_t pixels,
                                const LineInputs& in, const LineOutputs& out) {
  const std::size_t w = pixels, nb = bands_;
  for (std::size_t x0 = 0; x0 < w; x0 += kPixelTile) {
    const std::size_t n = std::min<std::size_t>(kPixelTile, w - x0);
    for (std::size_t b = 0; b < nb; ++b) {
      const float* src = in.radiance_W_m2_sr_um.data() + b * w + x0;
      for (std::size_t p = 0; p < n; ++p) tile_radiance_[p * nb + b] = src[p];
    }
    for (std::size_t p = 0; p < n; ++p) {
      const std::size_t x = x0 + p, o = p * nb;
      const rt::PixelOutputs outs{std::span<float>(tile_emission_.data() + o, nb),
                                  std::span<float>(tile_temperature_.data() + o, nb),
                                  std::span<float>(tile_glint_.data() + o, nb),
                                  std::span<float>(tile_delta_.data() + o, nb)};
      out.flags[x] = corrector.correct_pixel(std::span<const float>(tile_radiance_.data() + o, nb),
                                             pixel_inputs(in, out.flags[x], x), outs);
    }
    for (std::size_t b = 0; b < nb; ++b) {
      float* e = out.emission.data() + b * w + x0;
      float* t = out.temperature_K.data() + b * w + x0;
      float* gl = out.glint.data() + b * w + x0;
      float* d = out.lambertian_delta_K.data() + b * w + x0;
      for (std::size_t p = 0; p < n; ++p) {
        e[p] = tile_emission_[p * nb + b];
        t[p] = tile_temperature_[p * nb + b];
        gl[p] = tile_glint_[p * nb + b];
        d[p] = tile_delta_[p * nb + b];
      }
    }
  }
}

}  // namespace brdf::line
