#pragma once
// Self-supervised pretraining of the run's ViT on renders of its CAD models, for machines without
// DINOv2 weights (docs/weights.md): a dense multi-view contrastive objective. Each step renders
// pairs of views of random objects (train/object_views.h: different pose, lighting, background and
// augmentation); a pixel of one view and the pixel of the other that shows the same surface point
// (from the object-coordinate images) are a positive pair of upsampled patch features, exactly as
// the knowledge base reads them (train/pixel_features.h); every other sampled pixel of the step, of
// any object, is a negative, except pixels of the same object closer than `negative_exclusion` on
// its surface (indistinguishable at a 16-px patch grid). Symmetric InfoNCE on cosine similarities.
// The result is a safetensors file with the ViT's parameter names, loaded like a converted DINOv2
// checkpoint (model.vit.weights). Step s draws from a generator seeded with (seed, s), so a run is
// deterministic per seed and a resumed run continues exactly.
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "core/tensor.h"
#include "nn/vit.h"
#include "train/object_views.h"

namespace rag6d {

struct VitPretrainingOptions {
  int64_t steps = 3000;
  int pairs = 8;                    // view pairs per step (a random object each)
  int pixels_per_pair = 32;         // matched pixels sampled per pair
  double temperature = 0.1;         // of the cosine logits
  double match_distance = 0.05;     // a positive: surface points this close (normalised coordinates)
  double negative_exclusion = 0.3;  // same-object pixels closer than this are not negatives
  double lr = 5e-4;
  int warmup_steps = 50;
  double max_grad_norm = 1.0;
  int checkpoint_every = 100;
  uint64_t seed = 1;
  std::string input_normalization = "per_crop";  // the run's model.input_normalization, as the KB's renders
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(VitPretrainingOptions, steps, pairs, pixels_per_pair, temperature,
                                                match_distance, negative_exclusion, lr, warmup_steps, max_grad_norm,
                                                checkpoint_every, seed, input_normalization)

// A pixel of view a, the pixel of view b showing the nearest surface point, and that point.
struct PixelMatch {
  cv::Point a, b;
  cv::Vec3f point;
};

// Up to `count` distinct random visible pixels of `a` whose surface point `b` shows within
// `max_distance` (normalised object coordinates).
std::vector<PixelMatch> match_pixels(const ObjectView& a, const ObjectView& b, int count, double max_distance,
                                     Generator& rng);

// Two views of one object and their pixel matches.
struct ViewPair {
  ObjectView a, b;
  std::vector<PixelMatch> matches;
};

// The symmetric dense InfoNCE of one step's pairs (the views must share one size).
Tensor dense_contrastive_loss(nn::VisionTransformer& vit, const std::vector<ViewPair>& pairs,
                              const VitPretrainingOptions& options);

struct VitPretrainingFiles {
  std::string weights;     // the ViT's state dict (written at every checkpoint and at the end)
  std::string checkpoint;  // ViT + Adam state + step, for resuming
};

struct VitPretrainingReport {
  int64_t first_step = 0, last_step = 0;  // this invocation trained steps [first_step, last_step)
  double loss = 0;                        // mean loss of the last checkpoint interval
  bool finished = false;                  // reached options.steps (false: stopped by the time limit)
};

// Trains `vit` (from its current weights, or from the checkpoint with `resume`) until options.steps
// or `max_seconds` (0: no limit), checkpointing every options.checkpoint_every steps. Resuming
// needs the same options (except `steps`); throws naming the checkpoint otherwise. `progress` is
// called after every step with (step + 1, loss).
VitPretrainingReport pretrain_vit(nn::VisionTransformer& vit, ObjectViewRenderer& views,
                                  const VitPretrainingOptions& options, const VitPretrainingFiles& files, bool resume,
                                  double max_seconds, const std::function<void(int64_t, double)>& progress = {});

}  // namespace rag6d
