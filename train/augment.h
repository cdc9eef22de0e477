#pragma once
// Training augmentations of a crop (OpenCV), each applied with its probability (0 turns it off), in the
// order a camera would produce them: occluding patches (objects in front), colour (white balance and
// colour temperature, brightness / contrast / saturation / hue jitter, gamma), optics (Gaussian and
// motion blur), sensor (shot and Gaussian noise, Bayer mosaic and demosaicking) and processing (CLAHE,
// unsharp masking, JPEG re-compression); plus the crop jitter of crop_window.h. Everything random comes
// from one Generator, so an augmented crop depends only on its seed.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include <string>
#include <utility>
#include <vector>

#include "core/random.h"
#include "train/crop_window.h"

namespace rag6d {

struct AugmentConfig {
  CropJitter crop;
  // Occluding patches: 1..max_dropout_holes rectangles or ellipses, sides up to max_dropout_size x the
  // crop side, filled with a flat colour, colour noise, a smooth random texture or a copy of another
  // part of the crop. They are occluders: their pixels leave the visible mask.
  double dropout_probability = 0.5;
  int max_dropout_holes = 4;
  double max_dropout_size = 0.3;
  // Per-channel gains uniform in [1 - max_channel_gain, 1 + max_channel_gain], times a colour temperature
  // shift t uniform in [-x, x]: red x (1 + t), blue x (1 - t).
  double white_balance_probability = 0.5;
  double max_channel_gain = 0.1, max_temperature_shift = 0.2;
  double color_probability = 0.8;
  double brightness = 0.4, contrast = 0.4, saturation = 0.4;  // factors uniform in [1 - x, 1 + x]
  double hue = 0.05;                                          // shift uniform in [-x, x] of the hue circle
  double gamma_probability = 0.3;
  double max_gamma = 1.5;  // I^g, g log-uniform in [1 / max_gamma, max_gamma]
  double blur_probability = 0.3;
  double max_blur_sigma = 1.5;  // pixels of the crop
  double motion_blur_probability = 0.2;
  int max_motion_blur_length = 7;  // pixels of the crop: a line kernel of 3..length at a random angle
  double shot_noise_probability = 0.3;
  double max_shot_noise = 0.08;  // std k sqrt(I) per channel, k uniform in [0, x]
  double noise_probability = 0.3;
  double max_noise_std = 0.04;     // intensity in [0, 1]
  double bayer_probability = 0.2;  // mosaic with a random Bayer phase, demosaicked bilinearly or edge-aware
  double clahe_probability = 0.1;
  double max_clahe_clip = 4.0;  // CLAHE of the lightness, clip limit uniform in [1, x]
  double sharpen_probability = 0.2;
  double max_sharpen_amount = 1.0;  // I + a (I - blur(I)), a uniform in [x / 4, x]
  double jpeg_probability = 0.3;
  int min_jpeg_quality = 30;  // quality uniform in [min, 95]
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(
    AugmentConfig, crop, dropout_probability, max_dropout_holes, max_dropout_size, white_balance_probability,
    max_channel_gain, max_temperature_shift, color_probability, brightness, contrast, saturation, hue,
    gamma_probability, max_gamma, blur_probability, max_blur_sigma, motion_blur_probability, max_motion_blur_length,
    shot_noise_probability, max_shot_noise, noise_probability, max_noise_std, bayer_probability, clahe_probability,
    max_clahe_clip, sharpen_probability, max_sharpen_amount, jpeg_probability, min_jpeg_quality)

// The probabilities of AugmentConfig, by key, for validation and tests.
std::vector<std::pair<const char*, double AugmentConfig::*>> augment_probabilities();

// Checks every key's range; throws ConfigError naming `where` (e.g. "run.json: train.augmentation") and the key.
void validate_augment_config(const AugmentConfig& config, const std::string& where);

// Augments a CV_32FC3 RGB crop with values in [0, 1] in place; the result is clamped to [0, 1]. Returns
// the CV_8U mask (crop size) of the pixels the occluding patches cover (all zero when there are none).
cv::Mat augment_crop(cv::Mat& rgb, const AugmentConfig& config, Generator& rng);

}  // namespace rag6d
