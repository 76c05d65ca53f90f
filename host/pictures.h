#pragma once
// Pictures of replay and validation products, as PNG through OpenCV.
//
// Maps: one value per pixel of the flight line, seen from above with the flight going up the
// picture (line 0 at the bottom; the along-track analogue of "north up"): the sensor's left
// wing (sample 0, or the last sample when the across-track order is flipped) is on the left,
// so the picture is not mirrored. Both axes carry ticks (sample and line numbers of the cube)
// and their names, an arrow gives the flight direction (and the heading when known); a colour
// bar with labelled ticks and the units, a title, a caption; masked or NaN pixels in grey.
// Small rasters are enlarged by an integer factor (nearest neighbour, so a pixel stays a
// pixel); long flight lines are reduced to at most max_rows rows by taking every k-th line
// (the caption says so).
// Spectra: per-band curves against wavelength (um), one colour per series, with a legend right
// of the plot (never over a curve), nice-number ticks and a light grid.
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace brdf::host {

enum class ColorScale {
  kInferno,    // sequential (temperature)
  kMagma,      // sequential (glint fraction)
  kDiverging,  // blue - white - red, centred on 0 (differences, errors)
};

struct MapStyle {
  std::string title;
  std::string units;
  ColorScale scale = ColorScale::kInferno;
  // Colour range; when unset: the 1st-99th percentile of the finite values (sequential) or
  // +-the 99.5th percentile of |v| (diverging).
  std::optional<double> lo, hi;
  std::size_t max_rows = 1200;
  std::string note;  // one extra caption line (e.g. "worst pixel circled")
  // Pixels to circle (sample, line of the cube), e.g. the worst validation errors.
  std::vector<std::pair<std::size_t, std::size_t>> marks;
  // The rows of `values` are every line_step-th line of the cube (the caller reduced them).
  std::size_t line_step = 1;
  bool flight_up = true;              // false: line 0 at the top (recording order)
  bool sample0_right_wing = false;    // the sensor's across-track order is flipped
  std::optional<double> heading_deg;  // mean flight heading, for the direction arrow
};

// values: lines * samples, row-major (value of sample x in row l at l * samples + x; row l is
// cube line l * style.line_step); NaN = no value. mask (same size, optional): non-zero = masked (drawn grey). Throws
// InputError when the file cannot be written. Returns the colour range used.
std::pair<double, double> write_map_png(const std::string& path, const std::vector<float>& values,
                                        std::size_t lines, std::size_t samples,
                                        const MapStyle& style,
                                        const std::vector<std::uint8_t>* mask = nullptr);

struct SpectrumSeries {
  std::string label;
  std::vector<double> values;  // one per band (NaN: gap in the curve)
  int style = 0;               // 0 solid, 1 dashed, 2 markers only
  int colour = -1;             // index into the palette (-1: the series' position)
};

struct SpectrumPlot {
  std::string title, y_label;
  std::vector<double> wavelength_um;
  std::vector<SpectrumSeries> series;
};

void write_spectrum_png(const std::string& path, const SpectrumPlot& plot);

}  // namespace brdf::host
