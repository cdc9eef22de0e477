#pragma once
// Training losses (SPEC §1.5). InfoNCE over query/key pairs: for pixels sampled in the visible
// mask the positive key is the key at the pixel's ground-truth object coordinate; the negatives
// are keys of points sampled uniformly by area on the surface, shared by the image's queries;
// logits are raw dot products (no temperature) and the positive is class 0. Mask loss: L1 between
// sigmoid(logit) and the visible mask. Total = InfoNCE + alpha * mask.
#include <vector>

#include "core/random.h"
#include "models/key_model.h"
#include "models/respc.h"

namespace rag6d {

// The samples of one image.
struct ContrastiveSamples {
  std::vector<int64_t> pixels;  // n_pos flat indices (y * W + x) into the crop
  Tensor positive_coords;       // (n_pos, 3) ground-truth normalised object coordinates there
  Tensor negative_coords;       // (n_neg, 3) normalised surface samples
};

// queries (B, E, H, W). key_noise: std of the Gaussian noise added to both key coordinates, drawn
// for image b from *noise[b]. One generator per image makes an image's noise independent of the
// others in its batch (data-parallel shards then draw what one process draws); the same generator
// B times draws the images' noise in sequence.
Tensor infonce_loss(const Tensor& queries, KeyModel& keys, const std::vector<int>& obj_ids,
                    const std::vector<ContrastiveSamples>& samples, double key_noise,
                    const std::vector<Generator*>& noise);

// The retrieval loss, a deviation from the paper (docs/design-decisions.md): it teaches ReSPC's
// cross-attention to look up the KB point where the pixel's surface is. For each positive pixel of
// image b, the logits of its F_i cell (f_i (B, C, h, w); the crop's pixel (y, x) is in cell
// (y h / crop, x w / crop)) over the KB points of f_pn (B, N_p, C) meet a cross-entropy whose
// target is the KB point nearest to the pixel's ground-truth coordinate (keys.nearest_kb_points);
// the mean over heads, pixels and images.
Tensor retrieval_loss(Respc& respc, const KeyModel& keys, const Tensor& f_i, const Tensor& f_pn,
                      const std::vector<int>& obj_ids, const std::vector<ContrastiveSamples>& samples, int64_t crop);

// mask_logits (B, 1, H, W), visible_masks (B, 1, H, W) in {0, 1}. L1 on the sigmoid is the paper's
// loss; binary cross-entropy on the logits (SurfEmb's) keeps a gradient where the sigmoid saturates,
// so a mask stuck at all-background can still learn.
enum class MaskLoss { L1, BinaryCrossEntropy };
Tensor mask_loss(const Tensor& mask_logits, const Tensor& visible_masks, MaskLoss kind = MaskLoss::L1);

}  // namespace rag6d
