#pragma once
// Training losses (SPEC §1.5). InfoNCE over query/key pairs: for pixels sampled in the visible
// mask the positive key is the key at the pixel's ground-truth object coordinate; the negatives
// are keys of points sampled uniformly by area on the surface, shared by the image's queries;
// logits are raw dot products (no temperature) and the positive is class 0. Mask loss: L1 between
// sigmoid(logit) and the visible mask. Total = InfoNCE + alpha * mask.
#include <vector>

#include "core/random.h"
#include "models/key_model.h"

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

// mask_logits (B, 1, H, W), visible_masks (B, 1, H, W) in {0, 1}. L1 on the sigmoid is the paper's
// loss; binary cross-entropy on the logits (SurfEmb's) keeps a gradient where the sigmoid saturates,
// so a mask stuck at all-background can still learn.
enum class MaskLoss { L1, BinaryCrossEntropy };
Tensor mask_loss(const Tensor& mask_logits, const Tensor& visible_masks, MaskLoss kind = MaskLoss::L1);

}  // namespace rag6d
