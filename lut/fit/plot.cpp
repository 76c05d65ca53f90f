#include "lut/fit/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lut/util/input_error.h"
#include "lut/physics/geometry.h"

namespace brdf::fit {

namespace {

const cv::Scalar kWhite(255, 255, 255), kBlack(0, 0, 0), kGrid(225, 225, 225), kData(180, 90, 20),
    kModel(40, 40, 210), kBar(220, 170, 120);

struct Point {
  double theta, f, sigma, fit;
};

std::string decade_label(int e) {
  char b[16];
  std::snprintf(b, sizeof b, "1e%d", e);
  return b;
}

// In-plane model curve: a uniform grid plus points packed around the specular direction so a
// lobe a few thousandths of a degree wide is drawn with its peak.
std::vector<std::pair<double, double>> model_curve(const phys::BrdfModel& model, double theta_i,
                                                   double wavelength_um) {
  std::vector<double> ts;
  for (double t = -89.5; t <= 89.5; t += 0.25) ts.push_back(t);
  for (double o = 1e-4; o < 5.0; o *= 1.2) {
    ts.push_back(theta_i + o);
    ts.push_back(theta_i - o);
  }
  ts.push_back(theta_i);
  std::sort(ts.begin(), ts.end());
  std::vector<std::pair<double, double>> out;
  for (double t : ts) {
    if (std::fabs(t) >= 89.9) continue;
    double f = 0;
    try {
      f = model.eval(phys::scatter_geometry_deg(theta_i, 0.0, std::fabs(t), t >= 0 ? 180.0 : 0.0),
                     wavelength_um);
    } catch (const InputError&) { continue; }
    out.push_back({t, f});
  }
  return out;
}

void draw_panel(cv::Mat& img, cv::Rect box, int strip_h, double theta_i,
                const std::vector<Point>& pts,
                const std::vector<std::pair<double, double>>& curve) {
  const int left = 62, right = 12, top = 26, bottom = 34;
  const cv::Rect plot(box.x + left, box.y + top, box.width - left - right,
                      box.height - top - bottom - strip_h);
  const cv::Rect strip(plot.x, plot.y + plot.height + 8, plot.width, strip_h - 14);
  // BRDF range: the data (and their bars) and the model's peak; at most 10 decades down.
  double fmax = 0, fmin = 1e300;
  for (const auto& p : pts) {
    fmax = std::max(fmax, p.f);
    if (p.f > 0) fmin = std::min(fmin, p.f);
  }
  for (const auto& [t, f] : curve) fmax = std::max(fmax, f);
  if (!(fmax > 0)) fmax = 1;
  int e_hi = static_cast<int>(std::ceil(std::log10(fmax)));
  int e_lo = static_cast<int>(std::floor(std::log10(std::max(fmin, fmax * 1e-10))));
  if (e_hi - e_lo < 2) e_lo = e_hi - 2;
  auto X = [&](double t) {
    return plot.x + static_cast<int>(std::lround((t + 90.0) / 180.0 * plot.width));
  };
  auto Y = [&](double f) {
    const double l = std::log10(std::max(f, std::pow(10.0, e_lo)));
    return plot.y + plot.height -
           static_cast<int>(std::lround((l - e_lo) / (e_hi - e_lo) * plot.height));
  };
  auto R = [&](double r) {
    const double c = std::clamp(r, -1.0, 1.0);
    return strip.y + strip.height / 2 - static_cast<int>(std::lround(c * strip.height / 2));
  };
  const auto font = cv::FONT_HERSHEY_SIMPLEX;
  // Grid and axes.
  for (int e = e_lo; e <= e_hi; ++e) {
    cv::line(img, {plot.x, Y(std::pow(10.0, e))}, {plot.x + plot.width, Y(std::pow(10.0, e))},
             kGrid, 1);
    cv::putText(img, decade_label(e), {box.x + 6, Y(std::pow(10.0, e)) + 4}, font, 0.38, kBlack, 1,
                cv::LINE_AA);
  }
  for (int t = -90; t <= 90; t += 30) {
    cv::line(img, {X(t), plot.y}, {X(t), plot.y + plot.height}, kGrid, 1);
    cv::line(img, {X(t), strip.y}, {X(t), strip.y + strip.height}, kGrid, 1);
    cv::putText(img, std::to_string(t), {X(t) - 10, strip.y + strip.height + 14}, font, 0.38,
                kBlack, 1, cv::LINE_AA);
  }
  cv::rectangle(img, plot, kBlack, 1);
  cv::rectangle(img, strip, kBlack, 1);
  cv::line(img, {strip.x, R(0)}, {strip.x + strip.width, R(0)}, kGrid, 1);
  cv::putText(img, "+1", {box.x + 30, R(1) + 8}, font, 0.33, kBlack, 1, cv::LINE_AA);
  cv::putText(img, "-1", {box.x + 30, R(-1)}, font, 0.33, kBlack, 1, cv::LINE_AA);
  char title[96];
  std::snprintf(title, sizeof title, "theta_i = %g deg   (f_r [1/sr] vs theta_s [deg])", theta_i);
  cv::putText(img, title, {plot.x, box.y + 17}, font, 0.45, kBlack, 1, cv::LINE_AA);
  // Model curve.
  std::vector<cv::Point> poly;
  for (const auto& [t, f] : curve) poly.push_back({X(t), Y(f)});
  if (poly.size() > 1) cv::polylines(img, poly, false, kModel, 2, cv::LINE_AA);
  // Data with 1-sigma bars, and residuals.
  for (const auto& p : pts) {
    if (std::isfinite(p.sigma) && p.sigma > 0)
      cv::line(img, {X(p.theta), Y(p.f - p.sigma)}, {X(p.theta), Y(p.f + p.sigma)}, kBar, 1);
    cv::circle(img, {X(p.theta), Y(p.f)}, 2, kData, cv::FILLED, cv::LINE_AA);
    if (p.f > 0)
      cv::circle(img, {X(p.theta), R((p.f - p.fit) / p.f)}, 2, kData, cv::FILLED, cv::LINE_AA);
  }
}

}  // namespace

int plot_in_plane_fit(const std::vector<Measurement>& data, const phys::BrdfModel& model,
                      double wavelength_um, const std::string& path, const std::string& title,
                      const PlotOptions& o) {
  std::map<double, std::vector<Point>> by_theta_i;
  for (const auto& m : data) {
    if (m.wavelength_um != wavelength_um) continue;
    const double t = signed_in_plane_theta_s_deg(m);
    if (std::isnan(t)) continue;
    double fit = 0;
    try {
      fit = model.eval(
          phys::scatter_geometry_deg(m.theta_i_deg, m.phi_i_deg, m.theta_s_deg, m.phi_s_deg),
          m.wavelength_um);
    } catch (const InputError&) { fit = std::nan(""); }
    by_theta_i[m.theta_i_deg].push_back({t, m.brdf_per_sr, m.sigma_per_sr, fit});
  }
  if (by_theta_i.empty())
    throw InputError(path + ": no in-plane data at " + std::to_string(wavelength_um) +
                     " um to plot");
  const int panels = static_cast<int>(by_theta_i.size());
  const int cols = std::min(o.columns, panels), rows = (panels + cols - 1) / cols;
  const int header = 34;
  cv::Mat img(header + rows * o.panel_height_px, cols * o.panel_width_px, CV_8UC3, kWhite);
  cv::putText(img, title, {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.55, kBlack, 1, cv::LINE_AA);
  const int lx = img.cols - 250;
  cv::circle(img, {lx, 17}, 3, kData, cv::FILLED, cv::LINE_AA);
  cv::putText(img, "data", {lx + 8, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kBlack, 1, cv::LINE_AA);
  cv::line(img, {lx + 60, 17}, {lx + 85, 17}, kModel, 2, cv::LINE_AA);
  cv::putText(img, "model", {lx + 90, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.45, kBlack, 1, cv::LINE_AA);
  cv::putText(img, "(f-fit)/f", {lx + 150, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.4, kBlack, 1,
              cv::LINE_AA);
  int k = 0;
  for (const auto& [theta_i, pts] : by_theta_i) {
    const cv::Rect box((k % cols) * o.panel_width_px, header + (k / cols) * o.panel_height_px,
                       o.panel_width_px, o.panel_height_px);
    draw_panel(img, box, o.residual_height_px, theta_i, pts,
               model_curve(model, theta_i, wavelength_um));
    ++k;
  }
  bool ok = false;
  try {
    ok = cv::imwrite(path, img, {cv::IMWRITE_PNG_COMPRESSION, 9});
  } catch (const cv::Exception& e) {
    throw InputError(path + ": cannot write PNG (" + e.what() + ")");
  }
  if (!ok) throw InputError(path + ": cannot write PNG");
  return panels;
}

std::vector<std::string> plot_fit_by_wavelength(const std::vector<Measurement>& data,
                                                const phys::BrdfModel& model,
                                                const std::string& prefix, const std::string& title,
                                                const PlotOptions& o) {
  std::vector<std::string> paths;
  for (double w : distinct_wavelengths(data)) {
    char name[64];
    std::snprintf(name, sizeof name, "_%.4g", w);
    const std::string path = prefix + name + "um.png";
    char t[64];
    std::snprintf(t, sizeof t, "  lambda = %g um", w);
    bool any = false;
    for (const auto& m : data)
      any = any || (m.wavelength_um == w && !std::isnan(signed_in_plane_theta_s_deg(m)));
    if (!any) continue;
    plot_in_plane_fit(data, model, w, path, title + t, o);
    paths.push_back(path);
  }
  return paths;
}

}  // namespace brdf::fit
