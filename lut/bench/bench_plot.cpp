// `brdf bench --png`: worst recovered-temperature error against throughput, log-log, with the
// direct baselines, the memcpy rate, the budget and the two speed targets (OpenCV).
#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include "lut/bench/bench.h"

namespace brdf::bench {

void write_bench_png(const BenchResult& result, const std::string& path) {
  const std::vector<ConfigurationResult>& rows = result.configurations;
  const double ct_rate = result.direct_ct_samples_per_s, mbk_rate = result.direct_mbk_samples_per_s,
               memcpy_rate = result.memcpy_samples_per_s, budget = result.budget_bt_K;
  const int W = 1000, H = 700, L = 110, R = 40, T = 50, B = 90;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double xmin = std::log10(std::min(mbk_rate, ct_rate)) - 0.3, xmax = std::log10(memcpy_rate) + 0.3;
  double ymin = std::log10(budget) - 2, ymax = std::log10(budget) + 2;
  for (const auto& r : rows) {
    ymin = std::min(ymin, std::log10(std::max(r.worst_bt_error_K, 1e-9)) - 0.3);
    ymax = std::max(ymax, std::log10(std::max(r.worst_bt_error_K, 1e-9)) + 0.3);
  }
  auto X = [&](double v) {
    return L + static_cast<int>((std::log10(v) - xmin) / (xmax - xmin) * (W - L - R));
  };
  auto Y = [&](double v) {
    return T +
           static_cast<int>((ymax - std::log10(std::max(v, 1e-9))) / (ymax - ymin) * (H - T - B));
  };
  const cv::Scalar black(0, 0, 0), grey(200, 200, 200);
  for (int e = static_cast<int>(std::ceil(xmin)); e <= static_cast<int>(std::floor(xmax)); ++e) {
    const int x = X(std::pow(10.0, e));
    cv::line(img, {x, T}, {x, H - B}, grey, 1);
    cv::putText(img, "1e" + std::to_string(e), {x - 20, H - B + 25}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                black, 1);
  }
  for (int e = static_cast<int>(std::ceil(ymin)); e <= static_cast<int>(std::floor(ymax)); ++e) {
    const int y = Y(std::pow(10.0, e));
    cv::line(img, {L, y}, {W - R, y}, grey, 1);
    cv::putText(img, "1e" + std::to_string(e), {L - 60, y + 5}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                black, 1);
  }
  cv::rectangle(img, {L, T}, {W - R, H - B}, black, 1);
  const int yb = Y(budget);
  cv::line(img, {L, yb}, {W - R, yb}, cv::Scalar(0, 0, 220), 1);
  cv::putText(img, "budget", {W - R - 70, yb - 6}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
              cv::Scalar(0, 0, 220), 1);
  const std::pair<double, std::string> lines[] = {
      {ct_rate, "direct CT"}, {mbk_rate, "direct MBK"}, {memcpy_rate, "memcpy"}};
  int label_row = 0;  // staggered: the two direct baselines are often close together
  const int label_right = W - R - 4;
  for (const auto& [rate, label] : lines) {
    const int x = X(rate);
    cv::line(img, {x, T}, {x, H - B}, cv::Scalar(160, 90, 0), 1);
    int base = 0;
    const int w = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.5, 1, &base).width;
    cv::putText(img, label, {std::min(x + 4, label_right - w), T + 18 + 18 * label_row++},
                cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(160, 90, 0), 1);
  }
  // The two speed targets of the default configuration, dashed: 1e8 samples/s and a tenth of
  // the memcpy rate (within 10x of its time).
  const cv::Scalar target(0, 140, 0);
  const std::pair<double, std::string> targets[] = {{1e8, "1e8/s target"},
                                                    {memcpy_rate / 10, "memcpy/10 target"}};
  for (const auto& [rate, label] : targets) {
    const int x = X(rate);
    for (int y = T; y < H - B; y += 12)
      cv::line(img, {x, y}, {x, std::min(y + 6, H - B)}, target, 1);
    int base = 0;
    const int w = cv::getTextSize(label, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base).width;
    cv::putText(img, label, {std::min(x + 4, label_right - w), H - B - 10 - 18 * (label_row++ % 2)},
                cv::FONT_HERSHEY_SIMPLEX, 0.45, target, 1);
  }
  // Points, then their labels where they overlap no other label or point (configurations often
  // lie close together): the first free place of a ring of candidates around the point.
  std::vector<cv::Rect> taken;
  for (const auto& r : rows) {
    const cv::Point pt{X(r.samples_per_s), Y(r.worst_bt_error_K)};
    cv::circle(img, pt, r.is_default ? 7 : 5, r.is_default ? cv::Scalar(0, 140, 0) : black,
               cv::FILLED);
    taken.emplace_back(pt.x - 7, pt.y - 7, 15, 15);
  }
  for (const auto& r : rows) {
    const cv::Point pt{X(r.samples_per_s), Y(r.worst_bt_error_K)};
    int base = 0;
    const cv::Size sz = cv::getTextSize(r.name, cv::FONT_HERSHEY_SIMPLEX, 0.45, 1, &base);
    cv::Point at{pt.x + 8, pt.y - 6};
    bool placed = false;
    for (int ring = 0; ring < 8 && !placed; ++ring)
      for (const int side : {1, -1})
        for (const int dy : {-6 - 16 * ring, 14 + 16 * ring}) {
          const cv::Point p{side > 0 ? pt.x + 8 : pt.x - 8 - sz.width, pt.y + dy};
          const cv::Rect box(p.x, p.y - sz.height, sz.width, sz.height + base);
          const bool inside =
              box.x > L && box.x + box.width < W - R && box.y > T && box.y + box.height < H - B;
          const bool free = std::none_of(taken.begin(), taken.end(),
                                         [&](const cv::Rect& t) { return (t & box).area() > 0; });
          if (!placed && inside && free) {
            at = p;
            taken.push_back(box);
            placed = true;
          }
        }
    if (placed && std::abs(at.y - pt.y) > 16)  // a label moved away: a leader line to its point
      cv::line(img, pt, {at.x + (at.x > pt.x ? 0 : sz.width), at.y - sz.height / 2}, grey, 1);
    cv::putText(img, r.name, at, cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1);
  }
  cv::putText(img, "throughput (pixel-band samples/s, one core)", {W / 2 - 200, H - 30},
              cv::FONT_HERSHEY_SIMPLEX, 0.6, black, 1);
  cv::putText(img, "worst recovered-temperature error (K)", {10, 30}, cv::FONT_HERSHEY_SIMPLEX, 0.6,
              black, 1);
  if (!cv::imwrite(path, img)) throw BenchError("cannot write " + path);
}

}  // namespace brdf::bench
