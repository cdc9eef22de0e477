#include "pose/correspondence_sampling.h"

#include <algorithm>
#include <random>
#include <stdexcept>

#include "core/parallel.h"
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

// Keys per block of the two-level draw: a draw first picks its block from the block sums of the
// first pass, then its key among the block's keys, so only the blocks that draws land in are
// recomputed (a second pass over every sampled pixel's keys had been half the sampling time).
constexpr int kBlockKeys = 64;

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
  const RowMatrixXf& keys = distribution.keys();
  const int key_count = distribution.key_count(), key_chunk = distribution.key_chunk();

  // Blocks never straddle a logit tile: every chunk of keys but the last is full, so a tile's first
  // block is its chunk index times the blocks per chunk.
  const int blocks_per_chunk = (key_chunk + kBlockKeys - 1) / kBlockKeys;
  const int full_chunks = key_count / key_chunk, rest = key_count % key_chunk;
  const int block_count = full_chunks * blocks_per_chunk + (rest + kBlockKeys - 1) / kBlockKeys;
  const auto block_start = [&](int b) { return b / blocks_per_chunk * key_chunk + b % blocks_per_chunk * kBlockKeys; };
  const auto block_end = [&](int b) {
    return std::min({block_start(b) + kBlockKeys, (b / blocks_per_chunk + 1) * key_chunk, key_count});
  };

  // First pass: log sum_k exp(a l) of every block of every candidate pixel.
  RowMatrixXf block_log_sum(n, block_count);
  for_each_logit_tile(distribution.query().embeddings, candidate_pixels, keys, a, key_chunk, [&](const LogitTile& tile) {
    const int first_block = tile.first_key / key_chunk * blocks_per_chunk;
    const auto cols = tile.logits.cols();
    for (Eigen::Index i = 0; i < tile.logits.rows(); ++i) {
      const auto row = tile.logits.row(i);
      const float max = row.maxCoeff();
      for (Eigen::Index j0 = 0, b = first_block; j0 < cols; j0 += kBlockKeys, ++b) {
        const auto block = row.segment(j0, std::min<Eigen::Index>(kBlockKeys, cols - j0)).array();
        block_log_sum(tile.first_row + i, b) = max + std::log((block - max).exp().sum());
      }
    }
  });

  // Pixel marginal: p_mask^a * sum_k P(k|x)^a = exp(a log p_mask + lse(a l) - a lse(l)).
  Eigen::VectorXf sharpened_normaliser(n), log_marginal(n);
  for (int i = 0; i < n; ++i) {
    const auto row = block_log_sum.row(i).array();
    const float max = row.maxCoeff();
    sharpened_normaliser[i] = max + static_cast<float>(std::log((row - max).cast<double>().exp().sum()));
    const int p = candidate_pixels[i];
    log_marginal[i] =
        a * distribution.mask_log_prob(p, true) + sharpened_normaliser[i] - a * distribution.log_normaliser(p);
  }
  const DiscreteSampler pick_pixel(log_marginal);

  // Pixels first (one sequential stream, so the result does not depend on threads), then each
  // pixel's sorted uniforms are resolved against its CDF, block by block.
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::vector<std::vector<PendingDraw>> draws(n);
  std::vector<Correspondence> out(count);
  for (int slot = 0; slot < count; ++slot) {
    const int row = pick_pixel(uniform(rng));
    out[slot].pixel = candidate_pixels[row];
    draws[row].push_back({uniform(rng), slot});
  }
  std::vector<int> sampled_rows;
  for (int row = 0; row < n; ++row)
    if (!draws[row].empty()) sampled_rows.push_back(row);

  const auto dim = keys.cols();
  parallel_for(static_cast<int64_t>(sampled_rows.size()), 16 * kBlockKeys * dim, [&](int64_t begin, int64_t end) {
    Eigen::VectorXf logits(kBlockKeys);
    Eigen::ArrayXf block_weights(block_count), key_weights(kBlockKeys);
    for (int64_t s = begin; s < end; ++s) {
      const int row = sampled_rows[s];
      std::vector<PendingDraw>& pending = draws[row];
      std::sort(pending.begin(), pending.end());
      const Eigen::VectorXf query = a * distribution.query().embeddings.row(candidate_pixels[row]).transpose();
      const float normaliser = sharpened_normaliser[row];
      block_weights = (block_log_sum.row(row).array() - normaliser).exp();  // vectorised; sums in double
      size_t next = 0;
      double cum = 0;
      for (int b = 0; b < block_count && next < pending.size(); ++b) {
        const double block = block_weights[b];
        if (pending[next].uniform >= cum + block) {
          cum += block;
          continue;
        }
        const int k0 = block_start(b), len = block_end(b) - k0;
        logits.head(len).noalias() = keys.middleRows(k0, len) * query;
        key_weights.head(len) = (logits.head(len).array() - normaliser).exp();
        double inner = cum;
        for (int j = 0; j < len && next < pending.size(); ++j) {
          inner += key_weights[j];
          while (next < pending.size() && pending[next].uniform < inner) out[pending[next++].slot].key = k0 + j;
        }
        // The keys' sum can fall a hair short of the block's: such draws take its last key.
        cum += block;
        while (next < pending.size() && pending[next].uniform < cum) out[pending[next++].slot].key = k0 + len - 1;
      }
      // Rounding can leave the CDF a hair below 1: such draws take the last key.
      while (next < pending.size()) out[pending[next++].slot].key = key_count - 1;
    }
  });
  return out;
}

}  // namespace rag6d
