#pragma once
// One training example: the crop of an instance with its targets. The crop is a virtual camera
// (train/crop.h); the ground-truth object coordinates are rendered in it, the visible mask is
// mask_visib warped into it and intersected with the rendered silhouette, and the contrastive samples
// (models/losses.h) are drawn from that mask and from the model surface. With augmentation, the
// occluding patches (train/occluding_patches.h) are taken out of the mask before the samples are drawn.
#include <map>
#include <memory>
#include <optional>
#include <string>

#include "bop/bop_dataset.h"
#include "models/losses.h"
#include "render/renderer.h"
#include "train/augment.h"
#include "train/crop.h"
#include "train/instance_index.h"
#include "train/object_models.h"

namespace rag6d {

struct SampleOptions {
  int crop_size = 64;
  double crop_scale = 1.2;
  int n_pos = 2048, n_neg = 2048;
  bool augment = false;  // random rotated-mask crop and photometric augmentations; else a centred crop
  AugmentConfig augmentation;
};

struct TrainingSample {
  TrainingInstance instance;
  CropCamera crop;
  Pose pose;                   // GT, model to crop camera
  cv::Mat rgb;                 // CV_32FC3, RGB in [0, 1], crop_size^2 (augmented when asked)
  cv::Mat mask;                // CV_8U, 1 = visible object pixel
  cv::Mat whole_mask;          // CV_8U, 1 = pixel of the rendered object, hidden or not
  ContrastiveSamples samples;  // pixels index the crop: y * crop_size + x
};

// Builds samples with its own renderer: one builder per thread (a GL context is current in one thread),
// every model uploaded once. `models` must outlive the builder.
class TrainingSampleBuilder {
 public:
  TrainingSampleBuilder(bop::BopDataset dataset, std::string split, const std::map<int, ObjectModel>& models,
                        SampleOptions options);

  // Everything random comes from `seed`. Empty when no pixel of the object is visible in the crop
  // (an empty mask_visib file, a mask that disagrees with the pose, or occluding patches over all of
  // it). Throws naming a missing or unreadable image.
  std::optional<TrainingSample> build(const TrainingInstance& instance, uint64_t seed);

  const SampleOptions& options() const { return options_; }

 private:
  bop::BopDataset dataset_;
  std::string split_;
  const std::map<int, ObjectModel>& models_;
  SampleOptions options_;
  std::unique_ptr<Renderer> renderer_;
  std::map<int, MeshHandle> handles_;
};

}  // namespace rag6d
