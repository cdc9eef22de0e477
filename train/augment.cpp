#include "train/augment.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <stdexcept>

namespace rag6d {

namespace {

double jitter_factor(double amount, Generator& rng) { return rng.uniform(1 - amount, 1 + amount); }

// Brightness, contrast and saturation as torchvision's ColorJitter defines them (blends with black,
// with the mean grey level, with the grey image), then a rotation of the hue; in a fixed order.
void color_jitter(cv::Mat& rgb, const AugmentConfig& c, Generator& rng) {
  rgb *= jitter_factor(c.brightness, rng);
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  const double contrast = jitter_factor(c.contrast, rng);
  rgb = rgb * contrast + cv::Scalar::all((1 - contrast) * cv::mean(grey)[0]);
  cv::min(cv::max(rgb, 0.0), 1.0, rgb);
  const double saturation = jitter_factor(c.saturation, rng);
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  cv::Mat grey_rgb;
  cv::cvtColor(grey, grey_rgb, cv::COLOR_GRAY2RGB);
  cv::addWeighted(rgb, saturation, grey_rgb, 1 - saturation, 0, rgb);
  cv::min(cv::max(rgb, 0.0), 1.0, rgb);
  const double hue_degrees = 360 * rng.uniform(-c.hue, c.hue);
  cv::Mat hsv;
  cv::cvtColor(rgb, hsv, cv::COLOR_RGB2HSV);  // float: H in [0, 360)
  for (int y = 0; y < hsv.rows; ++y) {
    cv::Vec3f* row = hsv.ptr<cv::Vec3f>(y);
    for (int x = 0; x < hsv.cols; ++x) {
      float h = row[x][0] + static_cast<float>(hue_degrees);
      row[x][0] = h < 0 ? h + 360 : (h >= 360 ? h - 360 : h);
    }
  }
  cv::cvtColor(hsv, rgb, cv::COLOR_HSV2RGB);
}

void blur(cv::Mat& rgb, const AugmentConfig& c, Generator& rng) {
  const double sigma = rng.uniform(0.3, std::max(0.3, c.max_blur_sigma));
  cv::GaussianBlur(rgb, rgb, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
}

void gaussian_noise(cv::Mat& rgb, const AugmentConfig& c, Generator& rng) {
  cv::Mat noise(rgb.size(), rgb.type());
  cv::RNG cv_rng(rng.engine()());
  cv_rng.fill(noise, cv::RNG::NORMAL, 0.0, rng.uniform(0, c.max_noise_std));
  rgb += noise;
}

void coarse_dropout(cv::Mat& rgb, const AugmentConfig& c, Generator& rng) {
  const int holes = static_cast<int>(rng.randint(1, std::max(1, c.max_dropout_holes) + 1));
  const int max_side = std::max(1, static_cast<int>(c.max_dropout_size * std::min(rgb.rows, rgb.cols)));
  for (int i = 0; i < holes; ++i) {
    const int w = static_cast<int>(rng.randint(1, max_side + 1)), h = static_cast<int>(rng.randint(1, max_side + 1));
    const int x = static_cast<int>(rng.randint(0, rgb.cols - w + 1)),
              y = static_cast<int>(rng.randint(0, rgb.rows - h + 1));
    rgb(cv::Rect(x, y, w, h)).setTo(cv::Scalar::all(0));
  }
}

}  // namespace

void augment_crop(cv::Mat& rgb, const AugmentConfig& config, Generator& rng) {
  if (rgb.type() != CV_32FC3) throw std::invalid_argument("augment_crop: expected a CV_32FC3 image");
  if (rng.uniform() < config.color_probability) color_jitter(rgb, config, rng);
  if (rng.uniform() < config.blur_probability) blur(rgb, config, rng);
  if (rng.uniform() < config.noise_probability) gaussian_noise(rgb, config, rng);
  if (rng.uniform() < config.dropout_probability) coarse_dropout(rgb, config, rng);
  cv::min(cv::max(rgb, 0.0), 1.0, rgb);
}

}  // namespace rag6d
