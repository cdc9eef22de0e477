#include "pose/correspondence_sampling.h"

#include <algorithm>
#include <random>
#include <stdexcept>

#include "pose/logit_tiles.h"

namespace rag6d {
namespace {

// Index i drawn with probability proportional to exp(log_weights[i]).
class DiscreteSampler {
 public:
  explicit DiscreteSampler(const Eigen::VectorXf& log_weights) : cdf_(log_weights.size()) {
    const double max = log_weights.maxCoeff();
    double total = 0;
    for (Eigen::Index i = 0; i < log_weights.size(); ++i) cdf_[i] = total += std::exp(log_weights[i] - max);
  }
  int operator()(double uniform) const {
    const auto it = std::upper_bound(cdf_.begin(), cdf_.end(), uniform * cdf_.back());
    return static_cast<int>(std::min<size_t>(it - cdf_.begin(), cdf_.size() - 1));
  }

 private:
  std::vector<double> cdf_;
};

// Keys summed at once while looking for the key a draw falls on.
constexpr Eigen::Index kScanBlock = 64;

struct PendingDraw {
  double uniform;
  int slot;
  bool operator<(const PendingDraw& o) const { return uniform < o.uniform; }
};

}  // namespace

std::vector<Correspondence> sample_correspondences(const CorrespondenceDistribution& distribution,
                                                   const std::vector<int>& candidate_pixels, int count, double alpha,
                                                   uint64_t seed) {
  if (candidate_pixels.empty()) throw std::invalid_argument("sample_correspondences: no candidate pixels");
  if (!(alpha > 0)) throw std::invalid_argument("sample_correspondences: alpha must be positive");
  const auto a = static_cast<float>(alpha);
  const int n = static_cast<int>(candidate_pixels.size());

  // Pixel marginal: p_mask^a * sum_k P(k|x)^a = exp(a log p_mask + lse(a l) - a lse(l)).
  const Eigen::VectorXf sharpened_normaliser =
      log_sum_exp_over_keys(distribution.query(), candidate_pixels, distribution.keys(), a, distribution.key_chunk());
  Eigen::VectorXf log_marginal(n);
  for (int i = 0; i < n; ++i) {
    const int p = candidate_pixels[i];
    log_marginal[i] =
        a * distribution.mask_log_prob(p, true) + sharpened_normaliser[i] - a * distribution.log_normaliser(p);
  }
  const DiscreteSampler pick_pixel(log_marginal);

  // Pixels first (one sequential stream, so the result does not depend on threads), then for each
  // pixel its sorted uniforms are resolved against the running CDF over the key chunks.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<std::vector<PendingDraw>> draws(n);
  std::vector<Correspondence> out(count);
  for (int slot = 0; slot < count; ++slot) {
    const int row = pick_pixel(uniform(rng));
    out[slot].pixel = candidate_pixels[row];
    draws[row].push_back({uniform(rng), slot});
  }
  std::vector<int> sampled_rows, sampled_pixels;
  for (int row = 0; row < n; ++row)
    if (!draws[row].empty()) {
      std::sort(draws[row].begin(), draws[row].end());
      sampled_rows.push_back(row);
      sampled_pixels.push_back(candidate_pixels[row]);
    }

  std::vector<double> cumulative(sampled_rows.size(), 0.0);
  std::vector<size_t> resolved(sampled_rows.size(), 0);
  const auto resolve_draws = [&](const LogitTile& tile) {
    const auto rows = tile.logits.rows();
    // exp row by row (contiguous, so it vectorises); only the running sum is scalar.
    RowMatrixXf weights(rows, tile.logits.cols());
    for (Eigen::Index i = 0; i < rows; ++i) {
      const float normaliser = sharpened_normaliser[sampled_rows[tile.first_row + i]];
      weights.row(i) = (tile.logits.row(i).array() - normaliser).exp().matrix();
    }
    const Eigen::Index cols = weights.cols();
    for (Eigen::Index i = 0; i < rows; ++i) {
      const size_t s = tile.first_row + i;
      const auto& pending = draws[sampled_rows[s]];
      double& cum = cumulative[s];
      // Block by block: a block's sum (vectorised) steps over it unless the next draw falls inside;
      // only then key by key. A running sum key by key is a chain of dependent adds, which had
      // been a fifth of the whole inference.
      for (Eigen::Index j0 = 0; j0 < cols && resolved[s] < pending.size(); j0 += kScanBlock) {
        const Eigen::Index len = std::min<Eigen::Index>(kScanBlock, cols - j0);
        const double block = weights.row(i).segment(j0, len).cast<double>().sum();
        if (pending[resolved[s]].uniform >= cum + block) {
          cum += block;
          continue;
        }
        for (Eigen::Index j = j0; j < j0 + len && resolved[s] < pending.size(); ++j) {
          cum += weights(i, j);
          while (resolved[s] < pending.size() && pending[resolved[s]].uniform < cum)
            out[pending[resolved[s]++].slot].key = tile.first_key + int(j);
        }
      }
    }
  };
  for_each_logit_tile(distribution.query().embeddings, sampled_pixels, distribution.keys(), a, distribution.key_chunk(),
                      resolve_draws);
  // Rounding can leave the CDF a hair below 1: such draws take the last key.
  for (size_t s = 0; s < sampled_rows.size(); ++s)
    for (auto& pending = draws[sampled_rows[s]]; resolved[s] < pending.size(); ++resolved[s])
      out[pending[resolved[s]].slot].key = distribution.key_count() - 1;
  return out;
}

}  // namespace rag6d
