#include "train/augment.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <initializer_list>
#include <stdexcept>

#include "core/strict_json.h"
#include "train/image_degradations.h"
#include "train/occluding_patches.h"

namespace rag6d {

namespace {

double jitter_factor(double amount, Generator& rng) { return rng.uniform(1 - amount, 1 + amount); }

void clamp01(cv::Mat& rgb) { cv::min(cv::max(rgb, 0.0), 1.0, rgb); }

// The camera's white balance: a gain per channel and a warm / cool shift.
void white_balance(cv::Mat& rgb, const AugmentConfig& c, Generator& rng) {
  const double t = rng.uniform(-c.max_temperature_shift, c.max_temperature_shift);
  const double r = jitter_factor(c.max_channel_gain, rng), g = jitter_factor(c.max_channel_gain, rng),
               b = jitter_factor(c.max_channel_gain, rng);
  cv::multiply(rgb, cv::Scalar(r * (1 + t), g, b * (1 - t)), rgb);
  clamp01(rgb);
}

// Brightness, contrast and saturation as torchvision's ColorJitter defines them (blends with black,
// with the mean grey level, with the grey image), then a rotation of the hue; in a fixed order.
void color_jitter(cv::Mat& rgb, const AugmentConfig& c, Generator& rng) {
  rgb *= jitter_factor(c.brightness, rng);
  cv::Mat grey;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  const double contrast = jitter_factor(c.contrast, rng);
  rgb = rgb * contrast + cv::Scalar::all((1 - contrast) * cv::mean(grey)[0]);
  clamp01(rgb);
  const double saturation = jitter_factor(c.saturation, rng);
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  cv::Mat grey_rgb;
  cv::cvtColor(grey, grey_rgb, cv::COLOR_GRAY2RGB);
  cv::addWeighted(rgb, saturation, grey_rgb, 1 - saturation, 0, rgb);
  clamp01(rgb);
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

void gamma(cv::Mat& rgb, const AugmentConfig& c, Generator& rng) {
  const double log_max = std::log(std::max(1.0, c.max_gamma));
  clamp01(rgb);
  cv::pow(rgb, std::exp(rng.uniform(-log_max, log_max)), rgb);
}

void blur(cv::Mat& rgb, const AugmentConfig& c, Generator& rng) {
  const double sigma = rng.uniform(0.3, std::max(0.3, c.max_blur_sigma));
  cv::GaussianBlur(rgb, rgb, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
}

}  // namespace

std::vector<std::pair<const char*, double AugmentConfig::*>> augment_probabilities() {
  return {{"dropout_probability", &AugmentConfig::dropout_probability},
          {"white_balance_probability", &AugmentConfig::white_balance_probability},
          {"color_probability", &AugmentConfig::color_probability},
          {"gamma_probability", &AugmentConfig::gamma_probability},
          {"blur_probability", &AugmentConfig::blur_probability},
          {"motion_blur_probability", &AugmentConfig::motion_blur_probability},
          {"shot_noise_probability", &AugmentConfig::shot_noise_probability},
          {"noise_probability", &AugmentConfig::noise_probability},
          {"bayer_probability", &AugmentConfig::bayer_probability},
          {"clahe_probability", &AugmentConfig::clahe_probability},
          {"sharpen_probability", &AugmentConfig::sharpen_probability},
          {"jpeg_probability", &AugmentConfig::jpeg_probability}};
}

void validate_augment_config(const AugmentConfig& a, const std::string& where) {
  auto require = [&](bool ok, const std::string& key, const std::string& what) {
    if (!ok) throw ConfigError(where + "." + key + ": " + what);
  };
  for (const auto& [key, probability] : augment_probabilities())
    require(a.*probability >= 0 && a.*probability <= 1, key, "must be in [0, 1]");
  require(a.crop.zoom >= 0 && a.crop.zoom < 1 && a.crop.offset >= 0, "crop",
          "zoom must be in [0, 1) and offset not negative");
  require(a.max_dropout_holes >= 1, "max_dropout_holes", "must be at least 1");
  require(a.max_dropout_size > 0 && a.max_dropout_size <= 1, "max_dropout_size", "must be in (0, 1]");
  using Value = std::pair<const char*, double>;
  for (const auto& [key, value] : std::initializer_list<Value>{{"max_channel_gain", a.max_channel_gain},
                                                               {"max_temperature_shift", a.max_temperature_shift},
                                                               {"brightness", a.brightness},
                                                               {"contrast", a.contrast},
                                                               {"saturation", a.saturation}})
    require(value >= 0 && value < 1, key, "must be in [0, 1)");
  require(a.hue >= 0 && a.hue <= 0.5, "hue", "must be in [0, 0.5]");
  require(a.max_gamma >= 1, "max_gamma", "must be at least 1");
  require(a.max_clahe_clip >= 1, "max_clahe_clip", "must be at least 1");
  for (const auto& [key, value] : std::initializer_list<Value>{{"max_blur_sigma", a.max_blur_sigma},
                                                               {"max_shot_noise", a.max_shot_noise},
                                                               {"max_noise_std", a.max_noise_std},
                                                               {"max_sharpen_amount", a.max_sharpen_amount}})
    require(value >= 0, key, "must not be negative");
  require(a.max_motion_blur_length >= 3, "max_motion_blur_length", "must be at least 3");
  require(a.min_jpeg_quality >= 1 && a.min_jpeg_quality <= 95, "min_jpeg_quality", "must be in [1, 95]");
}

cv::Mat augment_crop(cv::Mat& rgb, const AugmentConfig& c, Generator& rng) {
  if (rgb.type() != CV_32FC3) throw std::invalid_argument("augment_crop: expected a CV_32FC3 image");
  // Every switch draws its coin in this fixed order, so the draws of one do not shift another's.
  auto on = [&](double probability) { return rng.uniform() < probability; };
  cv::Mat occluded = cv::Mat::zeros(rgb.size(), CV_8U);
  if (on(c.dropout_probability)) occluded = paste_occluding_patches(rgb, c.max_dropout_holes, c.max_dropout_size, rng);
  if (on(c.white_balance_probability)) white_balance(rgb, c, rng);
  if (on(c.color_probability)) color_jitter(rgb, c, rng);
  if (on(c.gamma_probability)) gamma(rgb, c, rng);
  if (on(c.blur_probability)) blur(rgb, c, rng);
  if (on(c.motion_blur_probability)) {
    const int half = static_cast<int>(rng.randint(1, std::max(1, (c.max_motion_blur_length - 1) / 2) + 1));
    motion_blur(rgb, 2 * half + 1, rng.uniform(0, M_PI));
  }
  if (on(c.shot_noise_probability)) shot_noise(rgb, rng.uniform(0, c.max_shot_noise), rng);
  if (on(c.noise_probability)) gaussian_noise(rgb, rng.uniform(0, c.max_noise_std), rng);
  if (on(c.bayer_probability)) {
    const int phase = static_cast<int>(rng.randint(0, 4));
    bayer_demosaic(rgb, phase, on(0.5));
  }
  if (on(c.clahe_probability)) clahe(rgb, rng.uniform(1, std::max(1.0, c.max_clahe_clip)));
  if (on(c.sharpen_probability)) {
    const double sigma = rng.uniform(0.5, 1.5);
    unsharp_mask(rgb, sigma, rng.uniform(0.25, 1) * c.max_sharpen_amount);
  }
  if (on(c.jpeg_probability))
    jpeg_recompress(rgb, static_cast<int>(rng.randint(std::clamp(c.min_jpeg_quality, 1, 95), 96)));
  clamp01(rgb);
  return occluded;
}

}  // namespace rag6d
