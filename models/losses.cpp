#include "models/losses.h"

#include <stdexcept>

#include "core/ops.h"

namespace rag6d {

namespace {
Tensor noisy(const Tensor& coords, double stddev, Generator& gen) {
  if (stddev <= 0) return coords;
  return add(coords, mul(randn(coords.shape(), gen, coords.dtype()), stddev));
}
}  // namespace

Tensor infonce_loss(const Tensor& queries, KeyModel& keys, const std::vector<int>& obj_ids,
                    const std::vector<ContrastiveSamples>& samples, double key_noise,
                    const std::vector<Generator*>& noise) {
  const int64_t B = queries.size(0), E = queries.size(1);
  if (static_cast<int64_t>(samples.size()) != B || static_cast<int64_t>(obj_ids.size()) != B ||
      static_cast<int64_t>(noise.size()) != B)
    throw std::invalid_argument("infonce_loss: " + std::to_string(samples.size()) + " sample sets, " +
                                std::to_string(obj_ids.size()) + " object ids and " + std::to_string(noise.size()) +
                                " generators for a batch of " + std::to_string(B));
  Tensor total;
  for (int64_t b = 0; b < B; ++b) {
    const ContrastiveSamples& s = samples[b];
    if (s.pixels.empty())
      throw std::invalid_argument("infonce_loss: image " + std::to_string(b) + " has no positive pixels");
    const Tensor pixel_queries = queries.select(0, b).reshape({E, -1}).transpose(0, 1);  // (HW, E)
    const Tensor q = index_select(pixel_queries, 0, s.pixels);                           // (n_pos, E)
    const Tensor k_pos = keys.forward(obj_ids[b], noisy(s.positive_coords, key_noise, *noise[b]));
    const Tensor k_neg = keys.forward(obj_ids[b], noisy(s.negative_coords, key_noise, *noise[b]));
    const Tensor loss = infonce_cross_entropy(sum(mul(q, k_pos), {1}), matmul(q, k_neg.transpose(0, 1)));
    total = total.defined() ? add(total, loss) : loss;
  }
  return mul(total, 1.0 / B);
}

Tensor mask_loss(const Tensor& mask_logits, const Tensor& visible_masks, MaskLoss kind) {
  if (mask_logits.shape() != visible_masks.shape())
    throw std::invalid_argument("mask_loss: logits " + shape_str(mask_logits.shape()) + " and masks " +
                                shape_str(visible_masks.shape()) + " differ");
  return kind == MaskLoss::L1 ? l1_loss(sigmoid(mask_logits), visible_masks)
                              : bce_with_logits(mask_logits, visible_masks);
}

}  // namespace rag6d
