#include "train/loss_curve.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "bop/bop_images.h"

namespace rag6d {

void write_loss_curve(const std::string& path, const std::vector<LossSeries>& series) {
  const int W = 900, H = 500, left = 80, right = 20, top = 30, bottom = 50;
  cv::Mat img(H, W, CV_8UC3, cv::Scalar(255, 255, 255));
  double x_max = 1, y_min = 1e300, y_max = -1e300;
  for (const auto& s : series)
    for (const auto& [x, y] : s.points)
      if (y > 0 && std::isfinite(y)) {
        x_max = std::max(x_max, x);
        y_min = std::min(y_min, std::log10(y));
        y_max = std::max(y_max, std::log10(y));
      }
  if (y_min > y_max) y_min = y_max = 0;
  y_min = std::floor(y_min * 2) / 2;
  y_max = std::max(y_min + 0.5, std::ceil(y_max * 2) / 2);
  auto px = [&](double x, double ly) {
    return cv::Point(left + static_cast<int>((W - left - right) * x / x_max),
                     top + static_cast<int>((H - top - bottom) * (y_max - ly) / (y_max - y_min)));
  };
  const cv::Scalar grey(200, 200, 200), black(0, 0, 0);
  for (double ly = y_min; ly <= y_max + 1e-9; ly += 0.5) {
    cv::line(img, px(0, ly), px(x_max, ly), grey, 1);
    char label[32];
    std::snprintf(label, sizeof(label), "%.3g", std::pow(10.0, ly));
    cv::putText(img, label, px(0, ly) + cv::Point(-75, 5), cv::FONT_HERSHEY_SIMPLEX, 0.45, black, 1, cv::LINE_AA);
  }
  cv::rectangle(img, cv::Point(left, top), cv::Point(W - right, H - bottom), black, 1);
  char label[64];
  std::snprintf(label, sizeof(label), "step (0 .. %.0f)", x_max);
  cv::putText(img, label, cv::Point(W / 2 - 60, H - 15), cv::FONT_HERSHEY_SIMPLEX, 0.5, black, 1, cv::LINE_AA);
  const cv::Scalar colours[] = {{200, 80, 30}, {30, 30, 200}, {40, 160, 40}, {160, 40, 160}};
  for (size_t i = 0; i < series.size(); ++i) {
    const cv::Scalar c = colours[i % 4];
    std::vector<cv::Point> line;
    for (const auto& [x, y] : series[i].points)
      if (y > 0 && std::isfinite(y)) line.push_back(px(x, std::log10(y)));
    if (line.empty()) continue;
    cv::polylines(img, line, false, c, 2, cv::LINE_AA);
    cv::putText(img, series[i].name, cv::Point(W - right - 200, top + 20 + 20 * static_cast<int>(i)),
                cv::FONT_HERSHEY_SIMPLEX, 0.5, c, 1, cv::LINE_AA);
  }
  bop::write_rgb(path, img);
}

}  // namespace rag6d
