#pragma once
// Where to crop: a square window around a box or a mask, with crop_scale margin (side = crop_scale x the
// larger side of the box). Deterministic and centred for inference and validation; for training
// optionally SurfEmb's rotated-mask crop: a random in-plane rotation, the mask's tight box in the
// rotated frame, and a random zoom and offset.
#include <array>
#include <nlohmann/json.hpp>
#include <opencv2/core.hpp>

#include "core/random.h"
#include "render/camera.h"
#include "train/crop.h"

namespace rag6d {

// A box in continuous image coordinates (pixel centres at integers): centre and full extents.
struct CropBox {
  Eigen::Vector2d center = Eigen::Vector2d::Zero();
  double width = 0, height = 0;
};

// A BOP box (bbox_visib, bbox_obj): x, y of the first pixel and w = x_max - x_min, in pixel centres.
CropBox box_from_bop_bbox(const std::array<int, 4>& xywh);
// A detection box (BOP-22 / COCO): x, y, w, h with pixel edges at integers (pixel i spans [i, i + 1]).
CropBox box_from_detection(const std::array<double, 4>& xywh);

// The centred window: side = crop_scale x max(width, height); `angle` rotates the crop camera (e.g.
// a test-time rotation ensemble) about the box centre.
CropWindow box_crop_window(const CropBox& box, double crop_scale, double angle = 0);

// The tight box of the mask's pixels seen in a crop camera rotated by `angle` (for angle 0 the same
// window as box_crop_window of the mask's box). Throws when the mask is empty.
CropWindow mask_crop_window(const cv::Mat& mask, const Intrinsics& camera, double angle, double crop_scale);

// SurfEmb's training crop jitter.
struct CropJitter {
  double max_angle_deg = 180;  // rotation uniform in [-max, max]
  double zoom = 0.05;          // side scaled by uniform [1 - zoom, 1 + zoom]
  double offset = 1.0;         // centre moved by up to offset x the crop_scale margin (1: the mask box
                               // may touch the crop border)
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(CropJitter, max_angle_deg, zoom, offset)

CropWindow random_mask_crop_window(const cv::Mat& mask, const Intrinsics& camera, double crop_scale,
                                   const CropJitter& jitter, Generator& rng);

}  // namespace rag6d
