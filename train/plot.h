#pragma once
// Line plots for people to read (OpenCV drawing): panels side by side, each with a title that
// names the quantity and its unit, an x-axis label, labelled "nice" ticks on linear axes, and a
// legend. Long series are drawn thin with a bold moving average; short ones as dots.
#include <opencv2/core.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

namespace rag6d {

struct PlotSeries {
  std::string name;
  std::vector<std::pair<double, double>> points;  // (x, y)
  bool markers = false;                           // few points (validation, recalls): dots, not smoothed
};

struct PlotPanel {
  std::string title;    // the quantity and its unit: "InfoNCE (nats)"
  std::string x_label;  // "training step"
  std::vector<PlotSeries> series;
  std::optional<double> reference;  // a level worth a dashed line (InfoNCE: chance)
  std::string reference_name;
  std::optional<std::pair<double, double>> y_range;  // default: the data's
};

// The trailing moving average over `window` points (fewer at the start).
std::vector<std::pair<double, double>> moving_average(const std::vector<std::pair<double, double>>& points,
                                                      int window);

// "Nice" tick values (1, 2 or 5 times a power of ten apart) covering [lo, hi], about `count` of them.
std::vector<double> nice_ticks(double lo, double hi, int count);

cv::Mat draw_panels(const std::vector<PlotPanel>& panels);

}  // namespace rag6d
