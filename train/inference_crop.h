#pragma once
// The deterministic crop of a test image around a box (a detection, or the GT bbox_visib), as the
// network takes it; the same centred crop as validation uses. Poses estimated in the crop camera go
// back to the image camera with camera.to_image().
#include <opencv2/core.hpp>

#include <string>

#include "core/tensor.h"
#include "train/crop.h"
#include "train/crop_window.h"

namespace rag6d {

struct InferenceCrop {
  CropCamera camera;
  cv::Mat rgb;   // CV_32FC3 RGB in [0, 1], size x size
  Tensor image;  // (1, 3, size, size), normalised as training normalised its batches
};

// `angle` rotates the crop camera about its optical axis (a test-time rotation ensemble);
// `input_normalization` is the run's model.input_normalization.
InferenceCrop inference_crop(const cv::Mat& bgr, const Intrinsics& camera, const CropBox& box, double crop_scale,
                             int size, const std::string& input_normalization, double angle = 0);

}  // namespace rag6d
