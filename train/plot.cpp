#include "train/plot.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <tuple>

namespace rag6d {

namespace {

constexpr int kPanelWidth = 420, kPanelHeight = 360;
constexpr int kLeft = 64, kRight = 24, kTop = 34, kBottom = 46;  // plot area margins inside a panel

std::string tick_label(double v, double step) {
  char text[32];
  const int decimals = std::max(0, static_cast<int>(std::ceil(-std::log10(step) - 1e-9)));
  if (std::abs(v) >= 1e4)
    std::snprintf(text, sizeof text, "%.0fk", v / 1000);
  else
    std::snprintf(text, sizeof text, "%.*f", decimals, v);
  return text;
}

void put_text(cv::Mat& img, const std::string& text, cv::Point at, double scale, const cv::Scalar& colour,
              int thickness = 1) {
  cv::putText(img, text, at, cv::FONT_HERSHEY_SIMPLEX, scale, colour, thickness, cv::LINE_AA);
}

void draw_panel(cv::Mat& img, const PlotPanel& panel) {
  const cv::Scalar black(0, 0, 0), grey(215, 215, 215), dark_grey(110, 110, 110);
  const cv::Scalar colours[] = {{180, 90, 20}, {40, 40, 200}, {40, 150, 40}};
  double x_max = 1, y_lo = 1e300, y_hi = -1e300;
  for (const PlotSeries& s : panel.series)
    for (const auto& [x, y] : s.points)
      if (std::isfinite(y)) {
        x_max = std::max(x_max, x);
        y_lo = std::min(y_lo, y);
        y_hi = std::max(y_hi, y);
      }
  if (panel.reference) {
    y_lo = std::min(y_lo, *panel.reference);
    y_hi = std::max(y_hi, *panel.reference);
  }
  if (y_lo > y_hi) y_lo = 0, y_hi = 1;
  if (panel.y_range) std::tie(y_lo, y_hi) = *panel.y_range;
  if (y_hi - y_lo < 1e-6) y_lo -= 0.5, y_hi += 0.5;
  const std::vector<double> y_ticks = nice_ticks(y_lo, y_hi, 5), x_ticks = nice_ticks(0, x_max, 5);
  const double y_step = y_ticks.size() > 1 ? y_ticks[1] - y_ticks[0] : 1;
  y_lo = std::min(y_lo, y_ticks.front()), y_hi = std::max(y_hi, y_ticks.back());
  x_max = std::max(x_max, x_ticks.back());
  const int w = kPanelWidth - kLeft - kRight, h = kPanelHeight - kTop - kBottom;
  auto px = [&](double x, double y) {
    return cv::Point(kLeft + static_cast<int>(std::lround(w * x / x_max)),
                     kTop + static_cast<int>(std::lround(h * (y_hi - y) / (y_hi - y_lo))));
  };
  for (double y : y_ticks) {
    cv::line(img, px(0, y), px(x_max, y), grey, 1);
    const std::string label = tick_label(y, y_step);
    put_text(img, label, px(0, y) + cv::Point(-8 - 8 * static_cast<int>(label.size()), 5), 0.42, black);
  }
  const double x_step = x_ticks.size() > 1 ? x_ticks[1] - x_ticks[0] : 1;
  for (double x : x_ticks) {
    cv::line(img, px(x, y_lo), px(x, y_lo) + cv::Point(0, 5), black, 1);
    const std::string label = tick_label(x, x_step);
    put_text(img, label, px(x, y_lo) + cv::Point(-4 * static_cast<int>(label.size()), 20), 0.42, black);
  }
  cv::rectangle(img, px(0, y_hi), px(x_max, y_lo), black, 1);
  put_text(img, panel.title, cv::Point(kLeft, 22), 0.55, black, 1);
  put_text(img, panel.x_label, cv::Point(kLeft + w / 2 - 4 * static_cast<int>(panel.x_label.size()), kPanelHeight - 8), 0.48,
           black);
  int legend_y = kTop + 18;
  auto legend = [&](const std::string& name, const cv::Scalar& c) {
    put_text(img, name, cv::Point(kLeft + w - 8 - 8 * static_cast<int>(name.size()), legend_y), 0.42, c);
    legend_y += 17;
  };
  if (panel.reference) {
    for (double x = 0; x < x_max; x += x_max / 60)
      cv::line(img, px(x, *panel.reference), px(std::min(x_max, x + x_max / 120), *panel.reference), dark_grey, 1);
    legend(panel.reference_name, dark_grey);
  }
  for (size_t i = 0; i < panel.series.size(); ++i) {
    const PlotSeries& s = panel.series[i];
    const cv::Scalar c = colours[i % 3];
    std::vector<cv::Point> raw;
    for (const auto& [x, y] : s.points)
      if (std::isfinite(y)) raw.push_back(px(x, y));
    if (raw.empty()) continue;
    if (s.markers) {
      for (const cv::Point& p : raw) cv::circle(img, p, 4, c, cv::FILLED, cv::LINE_AA);
      if (raw.size() > 1) cv::polylines(img, raw, false, c, 1, cv::LINE_AA);
      legend(s.name, c);
      continue;
    }
    const cv::Scalar light = 0.3 * c + 0.7 * cv::Scalar(255, 255, 255);
    cv::polylines(img, raw, false, light, 1, cv::LINE_AA);
    std::vector<cv::Point> smooth;
    const int window = std::max(1, static_cast<int>(s.points.size()) / 20);
    for (const auto& [x, y] : moving_average(s.points, window))
      if (std::isfinite(y)) smooth.push_back(px(x, y));
    cv::polylines(img, smooth, false, c, 2, cv::LINE_AA);
    legend(s.name + (window > 1 ? " (mean of " + std::to_string(window) + " logged)" : ""), c);
  }
}

}  // namespace

std::vector<double> nice_ticks(double lo, double hi, int count) {
  const double span = std::max(hi - lo, 1e-12);
  const double raw = span / std::max(1, count);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * magnitude >= raw) {
      step = m * magnitude;
      break;
    }
  std::vector<double> ticks;
  for (double v = std::floor(lo / step) * step; v <= hi + step * 0.999; v += step)
    ticks.push_back(std::abs(v) < step * 1e-9 ? 0 : v);
  return ticks;
}

std::vector<std::pair<double, double>> moving_average(const std::vector<std::pair<double, double>>& points,
                                                      int window) {
  std::vector<std::pair<double, double>> out;
  double sum = 0;
  for (size_t i = 0; i < points.size(); ++i) {
    sum += points[i].second;
    if (i >= static_cast<size_t>(window)) sum -= points[i - window].second;
    out.emplace_back(points[i].first, sum / std::min<double>(i + 1, window));
  }
  return out;
}

cv::Mat draw_panels(const std::vector<PlotPanel>& panels) {
  const int n = std::max<int>(1, static_cast<int>(panels.size()));
  cv::Mat img(kPanelHeight, kPanelWidth * n, CV_8UC3, cv::Scalar(255, 255, 255));
  for (int i = 0; i < static_cast<int>(panels.size()); ++i) {
    cv::Mat panel = img(cv::Rect(i * kPanelWidth, 0, kPanelWidth, kPanelHeight));
    draw_panel(panel, panels[i]);
  }
  return img;
}

}  // namespace rag6d
