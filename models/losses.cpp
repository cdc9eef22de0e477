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

Tensor retrieval_loss(Respc& respc, const KeyModel& keys, const Tensor& f_i, const Tensor& f_pn,
                      const std::vector<int>& obj_ids, const std::vector<ContrastiveSamples>& samples, int64_t crop) {
  const int64_t B = f_i.size(0), C = f_i.size(1), h = f_i.size(2), w = f_i.size(3);
  if (static_cast<int64_t>(samples.size()) != B || static_cast<int64_t>(obj_ids.size()) != B || f_pn.dim() != 3 ||
      f_pn.size(0) != B)
    throw std::invalid_argument("retrieval_loss: " + std::to_string(samples.size()) + " sample sets, " +
                                std::to_string(obj_ids.size()) + " object ids and F_pn " + shape_str(f_pn.shape()) +
                                " for F_i " + shape_str(f_i.shape()));
  Tensor total;
  for (int64_t b = 0; b < B; ++b) {
    const ContrastiveSamples& s = samples[b];
    std::vector<int64_t> cells(s.pixels.size());
    for (size_t i = 0; i < cells.size(); ++i)
      cells[i] = s.pixels[i] / crop * h / crop * w + s.pixels[i] % crop * w / crop;
    const Tensor pixels = index_select(f_i.select(0, b).reshape({C, h * w}).transpose(0, 1), 0, cells);
    const Tensor logits = respc.retrieval_logits(pixels.unsqueeze(0), f_pn.narrow(0, b, 1));  // (1, H, n, N_p)
    const int64_t heads = logits.size(1);
    const std::vector<int64_t> nearest = keys.nearest_kb_points(obj_ids[b], s.positive_coords);
    std::vector<int64_t> target;
    for (int64_t head = 0; head < heads; ++head) target.insert(target.end(), nearest.begin(), nearest.end());
    const Tensor loss = cross_entropy(logits.reshape({heads * static_cast<int64_t>(cells.size()), -1}), target);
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
