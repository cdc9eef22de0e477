#include "pose/pose_inputs.h"

#include <cmath>
#include <stdexcept>
#include <string>

namespace rag6d {
namespace {

std::string shape(Eigen::Index rows, Eigen::Index cols) { return std::to_string(rows) + " x " + std::to_string(cols); }

void require(bool ok, const std::string& message) {
  if (!ok) throw std::invalid_argument("pose estimation input: " + message);
}

// The message is built only for a failure: building it per element cost a fifth of a pose estimate.
template <typename Matrix>
void require_finite(const Matrix& m, const std::string& name) {
  if (m.allFinite()) return;
  for (Eigen::Index c = 0; c < m.cols(); ++c)
    for (Eigen::Index r = 0; r < m.rows(); ++r)
      require(std::isfinite(m(r, c)),
              name + " has a non-finite value at (" + std::to_string(r) + ", " + std::to_string(c) + ")");
}

// A plane of per-pixel logits of the query image.
void require_logit_plane(const cv::Mat& logits, const QueryImage& query, const std::string& name) {
  require(logits.type() == CV_32F && logits.rows == query.height && logits.cols == query.width,
          name + " must be CV_32F " + shape(query.height, query.width) + ", got type " + std::to_string(logits.type()) +
              " " + shape(logits.rows, logits.cols));
}

// Every factor-th pixel of a CV_32F plane, from (0, 0).
cv::Mat every_nth_pixel(const cv::Mat& plane, int factor, int height, int width) {
  cv::Mat out(height, width, CV_32F);
  for (int v = 0; v < height; ++v)
    for (int u = 0; u < width; ++u) out.at<float>(v, u) = plane.at<float>(v * factor, u * factor);
  return out;
}

}  // namespace

Eigen::Vector3d ObjectKeys::centre() const {
  if (points.cols() == 0) return Eigen::Vector3d::Zero();
  return (0.5f * (points.rowwise().minCoeff() + points.rowwise().maxCoeff())).cast<double>();
}

void validate_inputs(const QueryImage& query, const ObjectKeys& object, const Intrinsics& crop) {
  require(query.height > 0 && query.width > 0, "query image is empty (" + shape(query.height, query.width) + ")");
  require(query.embeddings.rows() == query.pixel_count(),
          "query embeddings are " + shape(query.embeddings.rows(), query.embeddings.cols()) +
              ", expected (height * width = " + std::to_string(query.pixel_count()) + ") x E");
  require_logit_plane(query.mask_logits, query, "mask logits");
  if (!query.whole_mask_logits.empty()) require_logit_plane(query.whole_mask_logits, query, "whole-mask logits");
  require(crop.width == query.width && crop.height == query.height,
          "intrinsics are for " + std::to_string(crop.width) + " x " + std::to_string(crop.height) +
              " pixels, the query image is " + std::to_string(query.width) + " x " + std::to_string(query.height));
  require(crop.fx > 0 && crop.fy > 0, "intrinsics need positive focal lengths");
  const Eigen::Index m = object.keys.rows();
  require(m >= 4, "need at least 4 object keys, got " + std::to_string(m));
  require(object.keys.cols() == query.embeddings.cols(),
          "object keys have width " + std::to_string(object.keys.cols()) + ", query embeddings " +
              std::to_string(query.embeddings.cols()));
  require(object.points.cols() == m, "object points are 3 x " + std::to_string(object.points.cols()) +
                                         ", expected 3 x " + std::to_string(m) + " (one per key)");
  require(object.normals.cols() == m, "object normals are 3 x " + std::to_string(object.normals.cols()) +
                                          ", expected 3 x " + std::to_string(m) + " (one per key)");
  require(object.diameter > 0 && std::isfinite(object.diameter), "object diameter must be positive");
  require_finite(object.keys, "object keys");
  require_finite(object.points, "object points");
  require_finite(object.normals, "object normals");
}

QueryImage down_sample(const QueryImage& query, int factor) {
  if (factor < 1) throw std::invalid_argument("down-sampling factor must be >= 1, got " + std::to_string(factor));
  if (factor == 1) return query;
  QueryImage out;
  out.height = (query.height + factor - 1) / factor;
  out.width = (query.width + factor - 1) / factor;
  out.embeddings.resize(out.pixel_count(), query.embeddings.cols());
  for (int v = 0; v < out.height; ++v)
    for (int u = 0; u < out.width; ++u)
      out.embeddings.row(v * out.width + u) = query.embeddings.row(v * factor * query.width + u * factor);
  out.mask_logits = every_nth_pixel(query.mask_logits, factor, out.height, out.width);
  if (!query.whole_mask_logits.empty())
    out.whole_mask_logits = every_nth_pixel(query.whole_mask_logits, factor, out.height, out.width);
  return out;
}

Intrinsics down_sample(const Intrinsics& crop, int factor) {
  if (factor < 1) throw std::invalid_argument("down-sampling factor must be >= 1, got " + std::to_string(factor));
  const double s = 1.0 / factor;
  return {crop.fx * s,
          crop.fy * s,
          crop.cx * s,
          crop.cy * s,
          (crop.width + factor - 1) / factor,
          (crop.height + factor - 1) / factor};
}

}  // namespace rag6d
