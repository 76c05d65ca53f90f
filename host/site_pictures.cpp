#include "host/site_pictures.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lut/site/georef.h"
#include "lut/util/input_error.h"

namespace brdf::host {
namespace {

constexpr int kFont = cv::FONT_HERSHEY_SIMPLEX;
constexpr double kDegToRad = 0.017453292519943295;
const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0), kText(40, 40, 40);
const cv::Vec3b kNoneColour(215, 215, 215), kHoleColour(0, 0, 0), kNoValue(235, 235, 235);

// Distinct colours (BGR) for materials, in the pack's order.
const cv::Vec3b kMaterialColours[] = {
    {60, 160, 60},  {40, 120, 230}, {200, 80, 40},  {40, 200, 230}, {160, 60, 160},
    {120, 120, 40}, {90, 90, 200},  {200, 170, 90}, {30, 90, 140},  {150, 200, 120},
};

// Cell (i, j) of the site grid at picture pixel (col, row) (row 0 north).
std::pair<std::uint32_t, std::uint32_t> cell_of_pixel(const site::SiteGrid& g,
                                                      const SitePictureGrid& p, std::uint32_t col,
                                                      std::uint32_t row) {
  const std::uint32_t i = std::min(g.nx - 1, col * p.step + p.step / 2);
  const std::uint32_t j_from_north = std::min(g.ny - 1, row * p.step + p.step / 2);
  return {i, g.ny - 1 - j_from_north};
}

// Enlargement so that small sites still make a readable picture (nearest neighbour).
int enlargement(const SitePictureGrid& p) {
  const std::uint32_t side = std::max(p.cols, p.rows);
  return side >= 500 ? 1 : static_cast<int>((500 + side - 1) / side);
}

// A round length (1, 2 or 5 x 10^k m) near a quarter of the picture's width.
double scale_bar_m(double width_m) {
  const double target = 0.25 * width_m;
  const double p = std::pow(10.0, std::floor(std::log10(target)));
  for (const double m : {5.0, 2.0, 1.0})
    if (m * p <= target) return m * p;
  return p;
}

void save_png(const std::string& path, const cv::Mat& img) {
  bool ok = false;
  try {
    ok = cv::imwrite(path, img);
  } catch (const cv::Exception&) { ok = false; }
  if (!ok) throw InputError(path + ": cannot write the picture");
}

// The raster enlarged inside a frame: title above, scale bar and caption below, `right_px`
// columns on the right for a legend or colour bar. Returns the canvas; *origin = the raster's
// top-left corner in it.
cv::Mat framed(const cv::Mat& raster, const site::SiteGrid& g, const SitePictureGrid& p,
               const std::string& title, const std::string& caption, int right_px,
               cv::Point* origin) {
  const int f = enlargement(p);
  cv::Mat big;
  cv::resize(raster, big, cv::Size(), f, f, cv::INTER_NEAREST);
  const int left = 20, top = 44, bottom = 70;
  cv::Mat canvas(big.rows + top + bottom, big.cols + left + right_px + 20, CV_8UC3, kWhite);
  big.copyTo(canvas(cv::Rect(left, top, big.cols, big.rows)));
  cv::rectangle(canvas, cv::Rect(left - 1, top - 1, big.cols + 2, big.rows + 2), kText, 1);
  cv::putText(canvas, title, {left, 28}, kFont, 0.5, kText, 1, cv::LINE_AA);
  // North arrow at the raster's top-right corner.
  const cv::Point n0(left + big.cols - 16, top + 40), n1(left + big.cols - 16, top + 12);
  cv::arrowedLine(canvas, n0, n1, kBlack, 2, cv::LINE_AA, 0, 0.35);
  cv::putText(canvas, "N", {n0.x - 5, n0.y + 16}, kFont, 0.45, kBlack, 1, cv::LINE_AA);
  // Scale bar.
  const double m_per_px = g.cell_m * p.step / f;
  const double bar_m = scale_bar_m(big.cols * m_per_px);
  const int bar_px = static_cast<int>(std::lround(bar_m / m_per_px));
  const int y = top + big.rows + 18;
  cv::rectangle(canvas, cv::Rect(left, y, bar_px, 6), kBlack, cv::FILLED);
  char text[64];
  std::snprintf(text, sizeof text, "%g m", bar_m);
  cv::putText(canvas, text, {left + bar_px + 8, y + 7}, kFont, 0.45, kText, 1, cv::LINE_AA);
  cv::putText(canvas, caption, {left, y + 34}, kFont, 0.4, kText, 1, cv::LINE_AA);
  *origin = {left, top};
  return canvas;
}

std::string grid_caption(const site::SiteGrid& g, const SitePictureGrid& p) {
  char text[200];
  std::snprintf(text, sizeof text, "site grid %u x %u cells of %g m about %.5f, %.5f (north up)%s",
                g.nx, g.ny, g.cell_m, g.lat0_deg, g.lon0_deg,
                p.step > 1 ? (", every " + std::to_string(p.step) + "th cell").c_str() : "");
  return text;
}

// Hypsometric colour of a height in [lo, hi], shaded by `light` in [0, 1].
cv::Vec3b shaded_height_colour(double h, double lo, double hi, double light) {
  static const cv::Mat lut = [] {
    cv::Mat ramp(256, 1, CV_8UC1), out;
    for (int i = 0; i < 256; ++i) ramp.at<unsigned char>(i) = static_cast<unsigned char>(i);
    cv::applyColorMap(ramp, out, cv::COLORMAP_VIRIDIS);
    return out;
  }();
  const double t = hi > lo ? std::clamp((h - lo) / (hi - lo), 0.0, 1.0) : 0.5;
  const cv::Vec3b c = lut.at<cv::Vec3b>(static_cast<int>(std::lround(255 * t)));
  cv::Vec3b out;
  for (int k = 0; k < 3; ++k)
    out[k] = static_cast<unsigned char>(std::lround(c[k] * (0.25 + 0.75 * light)));
  return out;
}

// The cosine of the sun's incidence on the cell, 0 in terrain shadow or facing away.
double cell_light(const site::CellAttributes& c, double sun_azimuth_deg, double sun_elevation_deg) {
  if (site::terrain_shadowed(c, sun_azimuth_deg, sun_elevation_deg)) return 0.0;
  const double el = sun_elevation_deg * kDegToRad, az = sun_azimuth_deg * kDegToRad;
  const double s[3] = {std::cos(el) * std::sin(az), std::cos(el) * std::cos(az), std::sin(el)};
  return std::max(0.0, c.normal_enu[0] * s[0] + c.normal_enu[1] * s[1] + c.normal_enu[2] * s[2]);
}

cv::Mat shaded_dem_raster(const site::SiteReader& pack, const SitePictureGrid& p,
                          double sun_azimuth_deg, double sun_elevation_deg, bool grey) {
  cv::Mat r(static_cast<int>(p.rows), static_cast<int>(p.cols), CV_8UC3);
  for (std::uint32_t row = 0; row < p.rows; ++row)
    for (std::uint32_t col = 0; col < p.cols; ++col) {
      const auto [i, j] = cell_of_pixel(pack.grid(), p, col, row);
      const site::CellAttributes c = pack.cell(i, j);
      cv::Vec3b v = kHoleColour;
      if (std::isfinite(c.height_m)) {
        const double light = cell_light(c, sun_azimuth_deg, sun_elevation_deg);
        v = shaded_height_colour(c.height_m, pack.height_min_m(), pack.height_max_m(), light);
        if (grey) {
          const auto g8 = static_cast<unsigned char>(std::lround(90 + 120 * light));
          v = {g8, g8, g8};
        }
      }
      r.at<cv::Vec3b>(static_cast<int>(row), static_cast<int>(col)) = v;
    }
  return r;
}

}  // namespace

SitePictureGrid site_picture_grid(const site::SiteGrid& grid, std::uint32_t max_side) {
  SitePictureGrid p;
  const std::uint32_t side = std::max(grid.nx, grid.ny);
  p.step = std::max(1u, (side + max_side - 1) / std::max(1u, max_side));
  p.cols = (grid.nx + p.step - 1) / p.step;
  p.rows = (grid.ny + p.step - 1) / p.step;
  return p;
}

void write_site_material_png(const std::string& path, const site::SiteReader& pack,
                             std::uint32_t max_side) {
  const site::SiteGrid& g = pack.grid();
  const SitePictureGrid p = site_picture_grid(g, max_side);
  cv::Mat r(static_cast<int>(p.rows), static_cast<int>(p.cols), CV_8UC3);
  const std::size_t palette = std::size(kMaterialColours);
  for (std::uint32_t row = 0; row < p.rows; ++row)
    for (std::uint32_t col = 0; col < p.cols; ++col) {
      const auto [i, j] = cell_of_pixel(g, p, col, row);
      const site::CellAttributes c = pack.cell(i, j);
      cv::Vec3b v =
          c.material == site::kMaterialNone ? kNoneColour : kMaterialColours[c.material % palette];
      if (!std::isfinite(c.height_m)) v = kHoleColour;
      r.at<cv::Vec3b>(static_cast<int>(row), static_cast<int>(col)) = v;
    }
  cv::Point o;
  cv::Mat canvas = framed(r, g, p, "Materials of the site", grid_caption(g, p), 190, &o);
  const int x = canvas.cols - 190;
  int y = o.y + 10;
  auto legend = [&](const cv::Vec3b& colour, const std::string& name) {
    cv::rectangle(canvas, cv::Rect(x, y, 16, 16), cv::Scalar(colour[0], colour[1], colour[2]),
                  cv::FILLED);
    cv::rectangle(canvas, cv::Rect(x, y, 16, 16), kText, 1);
    cv::putText(canvas, name, {x + 24, y + 13}, kFont, 0.45, kText, 1, cv::LINE_AA);
    y += 26;
  };
  const auto& names = pack.material_names();
  for (std::size_t m = 0; m < names.size(); ++m) legend(kMaterialColours[m % palette], names[m]);
  legend(kNoneColour, "none");
  legend(kHoleColour, "DEM hole");
  save_png(path, canvas);
}

void write_shaded_dem_png(const std::string& path, const site::SiteReader& pack,
                          double sun_azimuth_deg, double sun_elevation_deg,
                          std::uint32_t max_side) {
  const site::SiteGrid& g = pack.grid();
  const SitePictureGrid p = site_picture_grid(g, max_side);
  const cv::Mat r = shaded_dem_raster(pack, p, sun_azimuth_deg, sun_elevation_deg, false);
  cv::Point o;
  char title[160];
  std::snprintf(title, sizeof title,
                "Shaded DEM (WGS-84 ellipsoidal height; light az %.0f, el %.0f)", sun_azimuth_deg,
                sun_elevation_deg);
  cv::Mat canvas = framed(r, g, p, title, grid_caption(g, p), 120, &o);
  // Height colour bar (unshaded).
  const int x = canvas.cols - 110, h = std::min(300, r.rows * enlargement(p));
  for (int k = 0; k < h; ++k) {
    const double t = 1.0 - static_cast<double>(k) / std::max(1, h - 1);
    const cv::Vec3b c = shaded_height_colour(t, 0.0, 1.0, 1.0);
    cv::line(canvas, {x, o.y + k}, {x + 18, o.y + k}, cv::Scalar(c[0], c[1], c[2]));
  }
  char text[32];
  std::snprintf(text, sizeof text, "%.0f m", static_cast<double>(pack.height_max_m()));
  cv::putText(canvas, text, {x + 24, o.y + 10}, kFont, 0.4, kText, 1, cv::LINE_AA);
  std::snprintf(text, sizeof text, "%.0f m", static_cast<double>(pack.height_min_m()));
  cv::putText(canvas, text, {x + 24, o.y + h}, kFont, 0.4, kText, 1, cv::LINE_AA);
  save_png(path, canvas);
}

SiteGriddedValues grid_pixels_on_site(const site::SiteReader& pack,
                                      const std::vector<double>& lat_deg,
                                      const std::vector<double>& lon_deg,
                                      const std::vector<float>& values, std::uint32_t max_side) {
  if (lat_deg.size() != lon_deg.size() || lat_deg.size() != values.size())
    throw InputError("georeferenced map: " + std::to_string(lat_deg.size()) + " latitudes, " +
                     std::to_string(lon_deg.size()) + " longitudes and " +
                     std::to_string(values.size()) + " values (one each per pixel)");
  const site::SiteGrid& g = pack.grid();
  SiteGriddedValues out;
  out.picture = site_picture_grid(g, max_side);
  const std::size_t cells = std::size_t{out.picture.rows} * out.picture.cols;
  std::vector<double> sum(cells, 0.0);
  out.count.assign(cells, 0);
  for (std::size_t k = 0; k < values.size(); ++k) {
    if (!std::isfinite(lat_deg[k]) || !std::isfinite(lon_deg[k])) {
      ++out.no_ground_point;
      continue;
    }
    const auto xy = pack.frame().grid_of(lat_deg[k], lon_deg[k]);
    // The cell whose square holds the point (nearest centre).
    const double fi = std::floor((xy[0] - g.x0_m) / g.cell_m + 0.5);
    const double fj = std::floor((xy[1] - g.y0_m) / g.cell_m + 0.5);
    if (!(fi >= 0 && fj >= 0 && fi < g.nx && fj < g.ny)) {
      ++out.off_site;
      continue;
    }
    if (!std::isfinite(values[k])) {
      ++out.no_value;
      continue;
    }
    const auto i = static_cast<std::uint32_t>(fi), j = static_cast<std::uint32_t>(fj);
    const std::uint32_t col = i / out.picture.step, row = (g.ny - 1 - j) / out.picture.step;
    const std::size_t c = std::size_t{row} * out.picture.cols + col;
    sum[c] += static_cast<double>(values[k]);
    ++out.count[c];
    ++out.placed;
  }
  out.mean.assign(cells, std::numeric_limits<float>::quiet_NaN());
  for (std::size_t c = 0; c < cells; ++c)
    if (out.count[c] > 0) out.mean[c] = static_cast<float>(sum[c] / out.count[c]);
  return out;
}

std::pair<double, double> write_georeferenced_map_png(const std::string& path,
                                                      const site::SiteReader& pack,
                                                      const SiteGriddedValues& values,
                                                      const MapStyle& style) {
  const site::SiteGrid& g = pack.grid();
  const SitePictureGrid& p = values.picture;
  std::vector<float> finite;
  for (const float v : values.mean)
    if (std::isfinite(v)) finite.push_back(v);
  std::sort(finite.begin(), finite.end());
  auto at = [&](double q) {
    return finite.empty()
               ? 0.0
               : static_cast<double>(
                     finite[static_cast<std::size_t>(q * static_cast<double>(finite.size() - 1))]);
  };
  const double lo = style.lo.value_or(at(0.01));
  double hi = style.hi.value_or(at(0.99));
  if (!(hi > lo)) hi = lo + 1.0;
  // Background: the shaded DEM in grey, lit from the south-west at 45 deg.
  cv::Mat r = shaded_dem_raster(pack, p, 225.0, 45.0, true);
  const int colormap =
      style.scale == ColorScale::kMagma ? cv::COLORMAP_MAGMA : cv::COLORMAP_INFERNO;
  cv::Mat ramp(256, 1, CV_8UC1), lut;
  for (int i = 0; i < 256; ++i) ramp.at<unsigned char>(i) = static_cast<unsigned char>(i);
  cv::applyColorMap(ramp, lut, colormap);
  for (std::uint32_t row = 0; row < p.rows; ++row)
    for (std::uint32_t col = 0; col < p.cols; ++col) {
      const float v = values.mean[std::size_t{row} * p.cols + col];
      if (!std::isfinite(v)) continue;
      const double t = std::clamp((static_cast<double>(v) - lo) / (hi - lo), 0.0, 1.0);
      r.at<cv::Vec3b>(static_cast<int>(row), static_cast<int>(col)) =
          lut.at<cv::Vec3b>(static_cast<int>(std::lround(255 * t)));
    }
  char caption[300];
  std::snprintf(caption, sizeof caption,
                "%llu pixels placed by their ground points (igm), %llu off site, %llu without "
                "a ground point",
                static_cast<unsigned long long>(values.placed),
                static_cast<unsigned long long>(values.off_site),
                static_cast<unsigned long long>(values.no_ground_point));
  cv::Point o;
  cv::Mat canvas = framed(r, g, p, style.title, caption, 130, &o);
  const int x = canvas.cols - 120, h = std::min(300, r.rows * enlargement(p));
  for (int k = 0; k < h; ++k) {
    const int idx = static_cast<int>(std::lround(255.0 * (1.0 - k / std::max(1.0, h - 1.0))));
    const cv::Vec3b c = lut.at<cv::Vec3b>(idx);
    cv::line(canvas, {x, o.y + k}, {x + 18, o.y + k}, cv::Scalar(c[0], c[1], c[2]));
  }
  char text[64];
  std::snprintf(text, sizeof text, "%.4g %s", hi, style.units.c_str());
  cv::putText(canvas, text, {x + 24, o.y + 10}, kFont, 0.4, kText, 1, cv::LINE_AA);
  std::snprintf(text, sizeof text, "%.4g %s", lo, style.units.c_str());
  cv::putText(canvas, text, {x + 24, o.y + h}, kFont, 0.4, kText, 1, cv::LINE_AA);
  save_png(path, canvas);
  return {lo, hi};
}

}  // namespace brdf::host
