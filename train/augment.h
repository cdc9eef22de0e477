#pragma once
// Training augmentations of a crop (OpenCV): colour jitter (brightness, contrast, saturation, hue),
// Gaussian blur, Gaussian noise and coarse dropout, each applied with its probability (0 turns it
// off), plus the crop jitter of crop_window.h. Everything random comes from one Generator, so an
// augmented crop depends only on its seed.
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/random.h"
#include "train/crop_window.h"

namespace rag6d {

struct AugmentConfig {
  CropJitter crop;
  double color_probability = 0.8;
  double brightness = 0.3, contrast = 0.3, saturation = 0.3;  // factors uniform in [1 - x, 1 + x]
  double hue = 0.05;                                          // shift uniform in [-x, x] of the hue circle
  double blur_probability = 0.3;
  double max_blur_sigma = 1.5;  // pixels of the crop
  double noise_probability = 0.3;
  double max_noise_std = 0.04;  // intensity in [0, 1]
  double dropout_probability = 0.3;
  int max_dropout_holes = 4;
  double max_dropout_size = 0.25;  // hole side, fraction of the crop side
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(AugmentConfig, crop, color_probability, brightness, contrast,
                                                saturation, hue, blur_probability, max_blur_sigma, noise_probability,
                                                max_noise_std, dropout_probability, max_dropout_holes, max_dropout_size)

// Augments a CV_32FC3 RGB crop with values in [0, 1] in place; the result is clamped to [0, 1].
void augment_crop(cv::Mat& rgb, const AugmentConfig& config, Generator& rng);

}  // namespace rag6d
