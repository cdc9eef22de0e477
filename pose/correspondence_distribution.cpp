#include "pose/correspondence_distribution.h"

#include <cmath>
#include <limits>
#include <numeric>

#include "pose/logit_tiles.h"

namespace rag6d {

Eigen::VectorXf log_sum_exp_over_keys(const QueryImage& query, const std::vector<int>& pixels, const RowMatrixXf& keys,
                                      float scale, int key_chunk) {
  const int n = static_cast<int>(pixels.size());
  // Running max and sum of exp(logit - max) per row: the sum never overflows and the max is exact.
  Eigen::ArrayXf run_max = Eigen::ArrayXf::Constant(n, -std::numeric_limits<float>::infinity());
  Eigen::ArrayXd run_sum = Eigen::ArrayXd::Zero(n);
  for_each_logit_tile(query.embeddings, pixels, keys, scale, key_chunk, [&](const LogitTile& tile) {
    const auto rows = tile.logits.rows();
    auto max = run_max.segment(tile.first_row, rows);
    auto sum = run_sum.segment(tile.first_row, rows);
    const Eigen::ArrayXf new_max = max.max(tile.logits.rowwise().maxCoeff().array());
    const Eigen::ArrayXf rescale = (max - new_max).exp();  // exp(-inf) = 0 on the first chunk
    Eigen::ArrayXf chunk_sum(rows);
    for (Eigen::Index i = 0; i < rows; ++i)  // row by row: contiguous, so exp vectorises
      chunk_sum[i] = (tile.logits.row(i).array() - new_max[i]).exp().sum();
    sum = sum * rescale.cast<double>() + chunk_sum.cast<double>();
    max = new_max;
  });
  return (run_max + run_sum.log().cast<float>()).matrix();
}

CorrespondenceDistribution::CorrespondenceDistribution(const QueryImage& query, const RowMatrixXf& keys, int key_chunk)
    : query_(query), keys_(keys), key_chunk_(key_chunk) {
  std::vector<int> all(query.pixel_count());
  std::iota(all.begin(), all.end(), 0);
  log_normaliser_ = log_sum_exp_over_keys(query, all, keys, 1.0f, key_chunk);
  usable_.resize(all.size());
  for (int p : all)
    usable_[p] =
        std::isfinite(log_normaliser_[p]) && std::isfinite(mask_logit(p)) && query.embeddings.row(p).allFinite() &&
        (query.whole_mask_logits.empty() || std::isfinite(query.whole_mask_logits.ptr<float>()[p]));
}

float CorrespondenceDistribution::mask_log_prob(int pixel, bool inside) const {
  const float logit = mask_logit(pixel);
  return log_sigmoid(inside ? logit : -logit);
}

float CorrespondenceDistribution::silhouette_log_prob(int pixel, bool inside) const {
  if (query_.whole_mask_logits.empty()) return mask_log_prob(pixel, inside);
  const float logit = query_.whole_mask_logits.ptr<float>()[pixel];
  return log_sigmoid(inside ? logit : -logit);
}

std::vector<int> CorrespondenceDistribution::mask_pixels(float min_probability) const {
  std::vector<int> pixels;
  const float min_log = std::log(min_probability);
  for (int p = 0; p < query_.pixel_count(); ++p)
    if (usable(p) && mask_log_prob(p, true) >= min_log) pixels.push_back(p);
  return pixels;
}

std::vector<Correspondence> CorrespondenceDistribution::most_likely_keys(const std::vector<int>& pixels) const {
  std::vector<Correspondence> best(pixels.size());
  std::vector<float> best_logit(pixels.size(), -std::numeric_limits<float>::infinity());
  for_each_logit_tile(query_.embeddings, pixels, keys_, 1.0f, key_chunk_, [&](const LogitTile& tile) {
    for (Eigen::Index i = 0; i < tile.logits.rows(); ++i) {
      Eigen::Index k;
      const float value = tile.logits.row(i).maxCoeff(&k);
      const size_t row = tile.first_row + i;
      if (value > best_logit[row]) best_logit[row] = value, best[row] = {pixels[row], tile.first_key + int(k)};
    }
  });
  return best;
}

}  // namespace rag6d
