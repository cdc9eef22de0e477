#pragma once
// The distribution over surface points for every pixel: P(k | x) = softmax_k(q_x . k_k).
// Only the per-pixel log-normaliser logsumexp_k(q_x . k) is stored; a log-probability is one dot
// product away, so memory is O(pixels) however many keys there are.
#include <cmath>
#include <cstdint>
#include <vector>

#include "pose/pose_inputs.h"

namespace rag6d {

// For each listed pixel, log sum_k exp(scale * q_x . k) over all keys, stable (running max per row)
// and computed over chunks of key_chunk keys. Rows with non-finite embeddings give non-finite results.
Eigen::VectorXf log_sum_exp_over_keys(const QueryImage& query, const std::vector<int>& pixels, const RowMatrixXf& keys,
                                      float scale, int key_chunk);

// A 2D-3D match: the pixel index (v * width + u) and the index of the surface point / key.
struct Correspondence {
  int pixel = 0;
  int key = 0;
};

class CorrespondenceDistribution {
 public:
  // Keeps references to query and keys: both must outlive the distribution. Shapes must already be
  // consistent (validate_inputs).
  CorrespondenceDistribution(const QueryImage& query, const RowMatrixXf& keys, int key_chunk = 2048);

  const QueryImage& query() const { return query_; }
  const RowMatrixXf& keys() const { return keys_; }
  int key_chunk() const { return key_chunk_; }
  int width() const { return query_.width; }
  int height() const { return query_.height; }
  int key_count() const { return static_cast<int>(keys_.rows()); }

  // A pixel is usable when its embedding, mask logit and normaliser are all finite.
  bool usable(int pixel) const { return usable_[pixel] != 0; }
  float log_normaliser(int pixel) const { return log_normaliser_[pixel]; }
  float log_prob(int pixel, int key) const {
    return query_.embeddings.row(pixel).dot(keys_.row(key)) - log_normaliser_[pixel];
  }
  float mask_logit(int pixel) const { return query_.mask_logits.ptr<float>()[pixel]; }
  // log p(mask(x) = inside) and its complement, from the logit without overflow.
  float mask_log_prob(int pixel, bool inside) const;
  // log p(the object's whole silhouette does (not) cover the pixel): from the whole-mask logits when
  // the query has them, else the visible mask's.
  float silhouette_log_prob(int pixel, bool inside) const;

  // Usable pixels whose mask probability is at least min_probability, in pixel order.
  std::vector<int> mask_pixels(float min_probability) const;
  // The most likely key of each listed pixel (dense correspondences, e.g. for plain PnP-RANSAC).
  std::vector<Correspondence> most_likely_keys(const std::vector<int>& pixels) const;

 private:
  const QueryImage& query_;
  const RowMatrixXf& keys_;
  int key_chunk_;
  Eigen::VectorXf log_normaliser_;
  std::vector<uint8_t> usable_;
};

// log sigmoid(x), stable for large |x|.
inline float log_sigmoid(float x) { return x >= 0 ? -std::log1p(std::exp(-x)) : x - std::log1p(std::exp(x)); }

}  // namespace rag6d
