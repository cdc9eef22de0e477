#pragma once
// The plain-data inputs of SurfEmb-style pose estimation: what the network predicts for one crop
// (a query embedding and a mask logit per pixel) and what is known about the object (surface
// points with normals and their keys). No tensor engine is involved, so the pose code can be used
// and tested on its own.
#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "render/camera.h"

namespace rag6d {

using RowMatrixXf = Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Network output for one crop. Non-finite embeddings or logits mark a pixel as unusable.
struct QueryImage {
  int height = 0, width = 0;
  RowMatrixXf embeddings;  // (height * width) x E; pixel (u, v) is row v * width + u
  cv::Mat mask_logits;     // height x width, CV_32F: the visible mask
  // Optional (model.whole_mask), height x width CV_32F: the whole silhouette, hidden parts included.
  // The pose score compares renders with it instead of the visible mask (hypothesis_scoring.h).
  cv::Mat whole_mask_logits;

  int pixel_count() const { return height * width; }
};

// M surface points of the object in model coordinates (mm) with outward unit normals and keys.
struct ObjectKeys {
  RowMatrixXf keys;          // M x E
  Eigen::Matrix3Xf points;   // 3 x M
  Eigen::Matrix3Xf normals;  // 3 x M
  double diameter = 0;       // mm, as in models_info.json

  int size() const { return static_cast<int>(keys.rows()); }
  // Centre of the points' bounding box: the point the depth range and the refinement pivot refer to.
  Eigen::Vector3d centre() const;
};

// Throws std::invalid_argument naming the field whose shape or values are wrong. Non-finite query
// pixels are allowed (they are skipped); non-finite object data is not.
void validate_inputs(const QueryImage& query, const ObjectKeys& object, const Intrinsics& crop);

// SurfEmb's down-sampling: keep pixels (factor * i, factor * j). With pixel centres at integers the
// kept pixel u maps to u / factor exactly, so fx, fy, cx, cy all divide by the factor.
QueryImage down_sample(const QueryImage& query, int factor);
Intrinsics down_sample(const Intrinsics& crop, int factor);

}  // namespace rag6d
