#include "host/pictures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lut/util/input_error.h"

namespace brdf::host {
namespace {

const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0), kGrey(128, 128, 128), kAxis(60, 60, 60);
constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;

// Blue (negative) - white (0) - red (positive), BGR.
cv::Mat diverging_lut() {
  cv::Mat lut(256, 1, CV_8UC3);
  for (int i = 0; i < 256; ++i) {
    const double t = (i - 127.5) / 127.5;  // -1 .. 1
    const double a = std::min(1.0, std::abs(t));
    const auto hi = static_cast<unsigned char>(255);
    const auto lo = static_cast<unsigned char>(std::lround(255 * (1 - a)));
    const auto mid = static_cast<unsigned char>(std::lround(255 * (1 - 0.6 * a)));
    lut.at<cv::Vec3b>(i) = t < 0 ? cv::Vec3b(hi, mid, lo) : cv::Vec3b(lo, mid, hi);
  }
  return lut;
}

cv::Mat colourize(const cv::Mat& u8, ColorScale scale) {
  cv::Mat out;
  switch (scale) {
    case ColorScale::kInferno: cv::applyColorMap(u8, out, cv::COLORMAP_INFERNO); break;
    case ColorScale::kMagma: cv::applyColorMap(u8, out, cv::COLORMAP_MAGMA); break;
    case ColorScale::kDiverging: cv::applyColorMap(u8, out, diverging_lut()); break;
  }
  return out;
}

std::string tick_text(double v, double span) {
  char buf[32];
  const double a = std::abs(v);
  if (span != 0 && span < 1e-3)
    std::snprintf(buf, sizeof buf, "%.2e", v);
  else if (a >= 1e4 || (a > 0 && a < 1e-3))
    std::snprintf(buf, sizeof buf, "%.2e", v);
  else if (span >= 20)
    std::snprintf(buf, sizeof buf, "%.0f", v);
  else if (span >= 2)
    std::snprintf(buf, sizeof buf, "%.1f", v);
  else if (span >= 0.2)
    std::snprintf(buf, sizeof buf, "%.2f", v);
  else
    std::snprintf(buf, sizeof buf, "%.4f", v);
  return buf;
}

// Round tick values for an axis of whole numbers 0..max_value: multiples of a step of 1, 2 or 5
// times a power of ten (2.5 from 25 up), about n + 1 of them, 0 included.
std::vector<std::size_t> integer_ticks(std::size_t max_value, int n) {
  if (max_value == 0) return {0};
  const double raw = static_cast<double>(max_value) / std::max(1, n);
  std::size_t step = 1;
  for (std::size_t mag = 1; step == 1 || static_cast<double>(step) < raw; mag *= 10) {
    bool found = false;
    for (const double m : {1.0, 2.0, 2.5, 5.0}) {
      if (m == 2.5 && mag < 10) continue;  // keep the step whole
      step = static_cast<std::size_t>(m * static_cast<double>(mag));
      if (static_cast<double>(step) >= raw) {
        found = true;
        break;
      }
    }
    if (found) break;
  }
  std::vector<std::size_t> t;
  for (std::size_t v = 0; v <= max_value; v += step) t.push_back(v);
  return t;
}

void save(const std::string& path, const cv::Mat& img) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot write the PNG (" + e.what() + ")");
  }
  if (!ok) throw InputError(path + ": cannot write the PNG");
}

double percentile(std::vector<float> v, double p) {
  if (v.empty()) return 0.0;
  const auto k =
      static_cast<std::size_t>(std::clamp(p, 0.0, 1.0) * static_cast<double>(v.size() - 1));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(k), v.end());
  return static_cast<double>(v[k]);
}

// The map's steps: the colour range, the raster (rows shown, enlarged), the frame around it
// (measured so that nothing is clipped), then each axis, the colour bar and the captions.

// Colour range: style.lo/hi, else the 1st-99th percentile of the unmasked values (sequential)
// or +-the 99.5th percentile of |v| (diverging); never empty.
std::pair<double, double> colour_range(const std::vector<float>& finite_values,
                                       const MapStyle& style) {
  std::vector<float> finite = finite_values;
  double lo = 0, hi = 1;
  if (style.scale == ColorScale::kDiverging) {
    for (float& f : finite) f = std::abs(f);
    const double m = finite.empty() ? 1.0 : percentile(finite, 0.995);
    lo = -(m > 0 ? m : 1.0);
    hi = -lo;
  } else if (!finite.empty()) {
    lo = percentile(finite, 0.01);
    hi = percentile(finite, 0.99);
  }
  if (style.lo) lo = *style.lo;
  if (style.hi) hi = *style.hi;
  if (!(hi > lo)) hi = lo + (lo != 0 ? std::abs(lo) * 1e-3 : 1.0);
  return {lo, hi};
}

// Which rows are shown (every step-th row of a long flight), how many cube lines a shown row
// stands for, the enlargement, and where a sample and a row are drawn (view from above, flight
// up, left wing left).
struct MapGrid {
  std::size_t samples = 0, rows = 0, step = 1, line_step = 1, cube_lines = 0;
  int zoom = 1;
  bool flight_up = true, sample0_right_wing = false;
  int col_of(std::size_t x) const {
    return static_cast<int>(sample0_right_wing ? samples - 1 - x : x);
  }
  int row_of(std::size_t r) const { return static_cast<int>(flight_up ? rows - 1 - r : r); }
};

MapGrid map_grid(std::size_t lines, std::size_t samples, const MapStyle& style) {
  MapGrid g;
  g.samples = samples;
  g.step = std::max<std::size_t>(1, (lines + style.max_rows - 1) / style.max_rows);
  g.rows = (lines + g.step - 1) / g.step;
  g.line_step = std::max<std::size_t>(1, style.line_step) * g.step;  // cube lines per row
  g.cube_lines = lines * std::max<std::size_t>(1, style.line_step);
  g.zoom = static_cast<int>(std::clamp<std::size_t>(
      std::min(640 / std::max<std::size_t>(samples, 1), 640 / std::max<std::size_t>(g.rows, 1)), 1,
      8));
  g.flight_up = style.flight_up;
  g.sample0_right_wing = style.sample0_right_wing;
  return g;
}

// The coloured, enlarged raster; masked pixels grey.
cv::Mat map_raster(const std::vector<float>& values, const std::vector<bool>& masked,
                   const MapGrid& g, ColorScale scale, double lo, double hi) {
  cv::Mat u8(static_cast<int>(g.rows), static_cast<int>(g.samples), CV_8UC1);
  cv::Mat grey(static_cast<int>(g.rows), static_cast<int>(g.samples), CV_8UC1, cv::Scalar(0));
  for (std::size_t r = 0; r < g.rows; ++r)
    for (std::size_t x = 0; x < g.samples; ++x) {
      const std::size_t i = r * g.step * g.samples + x;
      const int dr = g.row_of(r), dc = g.col_of(x);
      if (masked[i]) {
        grey.at<unsigned char>(dr, dc) = 1;
        u8.at<unsigned char>(dr, dc) = 0;
        continue;
      }
      const double t = std::clamp((static_cast<double>(values[i]) - lo) / (hi - lo), 0.0, 1.0);
      u8.at<unsigned char>(dr, dc) = static_cast<unsigned char>(std::lround(t * 255));
    }
  cv::Mat colour = colourize(u8, scale);
  colour.setTo(kGrey, grey);
  cv::Mat big;
  cv::resize(colour, big, cv::Size(), g.zoom, g.zoom, cv::INTER_NEAREST);
  return big;
}

// Text sizes and the texts of the frame.
constexpr double kTitleScale = 0.55, kTextScale = 0.42, kTickScale = 0.4;
int text_width(const std::string& t, double scale) {
  int baseline = 0;
  return cv::getTextSize(t, kFont, scale, 1, &baseline).width;
}

struct MapTexts {
  std::string subtitle, along, across;
  std::vector<std::string> bar_ticks;  // five, lo to hi
};

MapTexts map_texts(const MapGrid& g, const MapStyle& style, double lo, double hi) {
  MapTexts t;
  char sub[200];
  std::snprintf(
      sub, sizeof sub, "%zu samples x %zu lines%s; grey = masked / no value", g.samples,
      g.cube_lines,
      g.line_step > 1 ? (", every " + std::to_string(g.line_step) + "th line shown").c_str() : "");
  t.subtitle = sub;
  for (int k = 0; k <= 4; ++k) t.bar_ticks.push_back(tick_text(lo + (hi - lo) * k / 4.0, hi - lo));
  t.along = style.flight_up ? "line (along track), flight up" : "line (along track), flight down";
  if (style.heading_deg) {
    char h[64];
    std::snprintf(h, sizeof h, ", heading %.0f deg", *style.heading_deg);
    t.along += h;
  }
  t.across = "sample (across track): left wing to right wing";
  return t;
}

// Layout: title and caption on top; line axis on the left; sample axis below; colour bar with
// its units on the right; the note at the bottom. Everything is measured, never clipped.
struct MapFrame {
  int margin = 12, left = 0, top = 64, bar_gap = 16, bar_w = 18;
  int map_h = 0, bar_h = 0, width = 0, height = 0;
};

MapFrame map_frame(const cv::Mat& raster, const MapGrid& g, const MapStyle& style,
                   const MapTexts& texts) {
  MapFrame f;
  int tick_w = text_width(style.units, kTextScale);
  for (const auto& t : texts.bar_ticks) tick_w = std::max(tick_w, text_width(t, kTickScale) + 8);
  const int line_label_w =
      std::max(text_width(std::to_string(g.cube_lines - 1), kTickScale), 8) + 8;
  f.left = f.margin + 18 + line_label_w + 6;  // rotated axis name, tick labels, ticks
  f.map_h = raster.rows;
  f.bar_h = std::max(raster.rows, 160);
  const int bottom = 52 + (style.note.empty() ? 0 : 20);
  f.width = std::max({f.left + raster.cols + f.bar_gap + f.bar_w + 6 + tick_w + f.margin,
                      2 * f.margin + text_width(style.title, kTitleScale),
                      2 * f.margin + text_width(texts.subtitle, kTextScale),
                      2 * f.margin + text_width(style.note, kTextScale),
                      f.left + text_width(texts.across, kTextScale) + f.margin});
  f.height = f.top + std::max(f.bar_h, f.map_h) + bottom;
  return f;
}

// Circles around the marked pixels (e.g. the worst validation errors).
void draw_marks(cv::Mat& canvas, const MapFrame& f, const MapGrid& g, const MapStyle& style) {
  for (const auto& [x, l] : style.marks) {
    const std::size_t r = l / g.line_step;
    if (x >= g.samples || r >= g.rows) continue;
    const cv::Point c(f.left + g.col_of(x) * g.zoom + g.zoom / 2,
                      f.top + g.row_of(r) * g.zoom + g.zoom / 2);
    cv::circle(canvas, c, std::max(5, 2 * g.zoom), cv::Scalar(0, 200, 0), 2, cv::LINE_AA);
  }
}

// Sample axis (below the map).
void draw_sample_axis(cv::Mat& canvas, const MapFrame& f, const MapGrid& g,
                      const std::string& across) {
  const int ay = f.top + f.map_h + 1;
  for (const std::size_t x : integer_ticks(g.samples - 1, 4)) {
    const int cx = f.left + g.col_of(x) * g.zoom + g.zoom / 2;
    cv::line(canvas, cv::Point(cx, ay), cv::Point(cx, ay + 4), kAxis, 1);
    const std::string t = std::to_string(x);
    const int tw = text_width(t, kTickScale);
    const int tx = std::clamp(cx - tw / 2, 2, f.width - tw - 2);
    cv::putText(canvas, t, cv::Point(tx, ay + 18), kFont, kTickScale, kBlack, 1, cv::LINE_AA);
  }
  cv::putText(canvas, across, cv::Point(f.left, ay + 38), kFont, kTextScale, kBlack, 1,
              cv::LINE_AA);
}

// Line axis (left of the map): ticks at round cube line numbers, placed at the shown row that
// holds that line (row r shows cube line r * line_step); the axis name rotated, with the
// flight direction arrow beside it.
void draw_line_axis(cv::Mat& canvas, const MapFrame& f, const MapGrid& g,
                    const std::string& along) {
  for (const std::size_t v : integer_ticks((g.rows - 1) * g.line_step, 4)) {
    const double r = static_cast<double>(v) / static_cast<double>(g.line_step);
    const double shown = g.flight_up ? static_cast<double>(g.rows - 1) - r : r;
    const int cy = f.top + static_cast<int>(std::lround(shown * g.zoom)) + g.zoom / 2;
    cv::line(canvas, cv::Point(f.left - 5, cy), cv::Point(f.left - 1, cy), kAxis, 1);
    const std::string t = std::to_string(v);
    cv::putText(canvas, t, cv::Point(f.left - 7 - text_width(t, kTickScale), cy + 5), kFont,
                kTickScale, kBlack, 1, cv::LINE_AA);
  }
  cv::Mat label(18, text_width(along, kTextScale) + 4, CV_8UC3, kWhite);
  cv::putText(label, along, cv::Point(2, 13), kFont, kTextScale, kBlack, 1, cv::LINE_AA);
  cv::Mat rotated;
  cv::rotate(label, rotated, cv::ROTATE_90_COUNTERCLOCKWISE);
  // A long name on a short map is scaled down rather than clipped.
  if (rotated.rows > f.map_h - 22 && f.map_h > 40) {
    const double s = static_cast<double>(f.map_h - 22) / rotated.rows;
    cv::resize(rotated, rotated, cv::Size(), s, s, cv::INTER_AREA);
  }
  const int ry = f.top + 22 + std::max(0, (f.map_h - 22 - rotated.rows) / 2);
  const int rw = std::min(rotated.cols, 18), rh = std::min(rotated.rows, f.height - ry);
  rotated(cv::Rect(0, 0, rw, rh)).copyTo(canvas(cv::Rect(f.margin, ry, rw, rh)));
  const int ax = f.margin + 8, a0 = f.top + 18, a1 = f.top + 2;
  cv::arrowedLine(canvas, g.flight_up ? cv::Point(ax, a0) : cv::Point(ax, a1),
                  g.flight_up ? cv::Point(ax, a1) : cv::Point(ax, a0), kBlack, 1, cv::LINE_AA, 0,
                  0.4);
}

// Colour bar right of the map, its five ticks and its units above it.
void draw_colour_bar(cv::Mat& canvas, const MapFrame& f, int raster_cols, const MapStyle& style,
                     const std::vector<std::string>& ticks) {
  const int bx = f.left + raster_cols + f.bar_gap;
  cv::Mat ramp(f.bar_h, 1, CV_8UC1);
  for (int y = 0; y < f.bar_h; ++y)
    ramp.at<unsigned char>(y) =
        static_cast<unsigned char>(std::lround(255.0 * (f.bar_h - 1 - y) / (f.bar_h - 1)));
  cv::Mat ramp_c = colourize(ramp, style.scale), ramp_big;
  cv::resize(ramp_c, ramp_big, cv::Size(f.bar_w, f.bar_h), 0, 0, cv::INTER_NEAREST);
  ramp_big.copyTo(canvas(cv::Rect(bx, f.top, f.bar_w, f.bar_h)));
  cv::rectangle(canvas, cv::Rect(bx, f.top, f.bar_w, f.bar_h), kAxis, 1);
  for (int k = 0; k <= 4; ++k) {
    const int y = f.top + f.bar_h - 1 - static_cast<int>(std::lround((f.bar_h - 1) * k / 4.0));
    cv::line(canvas, cv::Point(bx + f.bar_w, y), cv::Point(bx + f.bar_w + 4, y), kAxis, 1);
    cv::putText(canvas, ticks[static_cast<std::size_t>(k)], cv::Point(bx + f.bar_w + 7, y + 5),
                kFont, kTickScale, kBlack, 1, cv::LINE_AA);
  }
  cv::putText(canvas, style.units, cv::Point(bx, f.top - 6), kFont, kTextScale, kBlack, 1,
              cv::LINE_AA);
}

}  // namespace

std::pair<double, double> write_map_png(const std::string& path, const std::vector<float>& values,
                                        std::size_t lines, std::size_t samples,
                                        const MapStyle& style,
                                        const std::vector<std::uint8_t>* mask) {
  if (values.size() != lines * samples || lines == 0 || samples == 0)
    throw std::invalid_argument("write_map_png: values do not match lines x samples");
  std::vector<bool> masked(values.size());
  std::vector<float> finite;
  finite.reserve(values.size());
  for (std::size_t i = 0; i < values.size(); ++i) {
    masked[i] = (mask && (*mask)[i] != 0) || !std::isfinite(values[i]);
    if (!masked[i]) finite.push_back(values[i]);
  }
  const auto [lo, hi] = colour_range(finite, style);
  const MapGrid grid = map_grid(lines, samples, style);
  const cv::Mat raster = map_raster(values, masked, grid, style.scale, lo, hi);
  const MapTexts texts = map_texts(grid, style, lo, hi);
  const MapFrame frame = map_frame(raster, grid, style, texts);

  cv::Mat canvas(frame.height, frame.width, CV_8UC3, kWhite);
  raster.copyTo(canvas(cv::Rect(frame.left, frame.top, raster.cols, raster.rows)));
  cv::rectangle(canvas, cv::Rect(frame.left - 1, frame.top - 1, raster.cols + 2, raster.rows + 2),
                kAxis, 1);
  draw_marks(canvas, frame, grid, style);
  cv::putText(canvas, style.title, cv::Point(frame.margin, 22), kFont, kTitleScale, kBlack, 1,
              cv::LINE_AA);
  cv::putText(canvas, texts.subtitle, cv::Point(frame.margin, 42), kFont, kTextScale, kAxis, 1,
              cv::LINE_AA);
  draw_sample_axis(canvas, frame, grid, texts.across);
  draw_line_axis(canvas, frame, grid, texts.along);
  if (!style.note.empty())
    cv::putText(canvas, style.note, cv::Point(frame.margin, frame.height - 12), kFont, kTextScale,
                kAxis, 1, cv::LINE_AA);
  draw_colour_bar(canvas, frame, raster.cols, style, texts.bar_ticks);
  save(path, canvas);
  return {lo, hi};
}

// "Nice" tick values (1, 2, 2.5 or 5 times a power of ten) covering [lo, hi], about n of them.
static std::vector<double> nice_ticks(double lo, double hi, int n) {
  const double raw = (hi - lo) / std::max(1, n);
  if (!(raw > 0) || !std::isfinite(raw)) return {lo};
  const double mag = std::pow(10.0, std::floor(std::log10(raw)));
  double step = mag;
  for (double m : {1.0, 2.0, 2.5, 5.0, 10.0})
    if (m * mag >= raw) {
      step = m * mag;
      break;
    }
  std::vector<double> t;
  for (double v = std::ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step)
    t.push_back(std::abs(v) < 1e-12 * step ? 0.0 : v);
  return t;
}

void write_spectrum_png(const std::string& path, const SpectrumPlot& plot) {
  const auto& wl = plot.wavelength_um;
  if (wl.empty()) throw std::invalid_argument("write_spectrum_png: no wavelengths");
  int baseline = 0;
  auto width_of = [&](const std::string& t, double f) {
    return cv::getTextSize(t, kFont, f, 1, &baseline).width;
  };
  // The legend sits right of the plot, outside it, so it never hides a curve.
  int legend_w = 0;
  for (const auto& ser : plot.series) legend_w = std::max(legend_w, width_of(ser.label, 0.42));
  const int L = 78, T = 58, B = 62, R = legend_w + 60;
  const int W = std::max(L + 520 + R, 2 * 12 + width_of(plot.title, 0.55)), H = 460;
  cv::Mat img(H, W, CV_8UC3, kWhite);
  double ylo = INFINITY, yhi = -INFINITY;
  for (const auto& s : plot.series)
    for (double v : s.values)
      if (std::isfinite(v)) {
        ylo = std::min(ylo, v);
        yhi = std::max(yhi, v);
      }
  if (!std::isfinite(ylo)) {
    ylo = 0;
    yhi = 1;
  }
  const double pad = std::max((yhi - ylo) * 0.08, 1e-6 + std::abs(yhi) * 1e-6);
  ylo -= pad;
  yhi += pad;
  const double xspan = wl.back() - wl.front();
  const double xpad = xspan > 0 ? 0.05 * xspan : 0.1;
  const double xlo = wl.front() - xpad, xhi = wl.back() + xpad;
  const int pw = W - L - R;
  auto px = [&](double x) {
    return L + static_cast<int>(std::lround((x - xlo) / (xhi - xlo) * pw));
  };
  auto py = [&](double y) {
    return H - B - static_cast<int>(std::lround((y - ylo) / (yhi - ylo) * (H - T - B)));
  };
  const cv::Scalar grid(225, 225, 225);
  const std::vector<double> yt = nice_ticks(ylo, yhi, 6), xt = nice_ticks(xlo, xhi, 8);
  for (double y : yt) {
    cv::line(img, cv::Point(L, py(y)), cv::Point(L + pw, py(y)), grid, 1);
    cv::line(img, cv::Point(L - 4, py(y)), cv::Point(L, py(y)), kAxis, 1);
    const std::string t = tick_text(y, yhi - ylo);
    cv::putText(img, t, cv::Point(L - 8 - width_of(t, 0.4), py(y) + 5), kFont, 0.4, kBlack, 1,
                cv::LINE_AA);
  }
  for (double x : xt) {
    cv::line(img, cv::Point(px(x), T), cv::Point(px(x), H - B), grid, 1);
    cv::line(img, cv::Point(px(x), H - B), cv::Point(px(x), H - B + 4), kAxis, 1);
    char t[16];
    std::snprintf(t, sizeof t, "%g", x);
    cv::putText(img, t, cv::Point(px(x) - width_of(t, 0.4) / 2, H - B + 20), kFont, 0.4, kBlack, 1,
                cv::LINE_AA);
  }
  cv::rectangle(img, cv::Point(L, T), cv::Point(L + pw, H - B), kAxis, 1);
  cv::putText(img, plot.title, cv::Point(12, 24), kFont, 0.55, kBlack, 1, cv::LINE_AA);
  const std::string xl = "wavelength (um)";
  cv::putText(img, xl, cv::Point(L + pw / 2 - width_of(xl, 0.45) / 2, H - 18), kFont, 0.45, kBlack,
              1, cv::LINE_AA);
  cv::putText(img, plot.y_label, cv::Point(12, T - 10), kFont, 0.45, kBlack, 1, cv::LINE_AA);
  static const cv::Scalar palette[] = {{40, 40, 200},  {200, 90, 30},  {40, 150, 40},
                                       {150, 40, 150}, {20, 140, 200}, {90, 90, 90}};
  int legend_y = T + 14;
  const int lx = L + pw + 14;
  for (std::size_t s = 0; s < plot.series.size(); ++s) {
    const auto& ser = plot.series[s];
    const cv::Scalar c = palette[(ser.colour >= 0 ? static_cast<std::size_t>(ser.colour) : s) % 6];
    for (std::size_t i = 1; i < wl.size() && i < ser.values.size(); ++i) {
      if (!std::isfinite(ser.values[i - 1]) || !std::isfinite(ser.values[i])) continue;
      if (ser.style == 1 && i % 2 == 0) continue;  // dashed: every other segment
      if (ser.style == 2) continue;                // markers only
      cv::line(img, cv::Point(px(wl[i - 1]), py(ser.values[i - 1])),
               cv::Point(px(wl[i]), py(ser.values[i])), c, 2, cv::LINE_AA);
    }
    if (ser.style == 2 || wl.size() == 1)
      for (std::size_t i = 0; i < wl.size() && i < ser.values.size(); ++i)
        if (std::isfinite(ser.values[i]))
          cv::circle(img, cv::Point(px(wl[i]), py(ser.values[i])), 3, c, -1);
    // Legend sample drawn in the series' own style.
    if (ser.style == 1) {
      cv::line(img, cv::Point(lx, legend_y - 4), cv::Point(lx + 10, legend_y - 4), c, 2);
      cv::line(img, cv::Point(lx + 16, legend_y - 4), cv::Point(lx + 26, legend_y - 4), c, 2);
    } else if (ser.style == 2) {
      for (int k = 0; k < 3; ++k)
        cv::circle(img, cv::Point(lx + 3 + 10 * k, legend_y - 4), 3, c, -1);
    } else {
      cv::line(img, cv::Point(lx, legend_y - 4), cv::Point(lx + 26, legend_y - 4), c, 2);
    }
    cv::putText(img, ser.label, cv::Point(lx + 34, legend_y), kFont, 0.42, kBlack, 1, cv::LINE_AA);
    legend_y += 20;
  }
  save(path, img);
}

}  // namespace brdf::host
