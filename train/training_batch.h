#pragma once
// A batch of training samples as the network and the losses take it (models/rag6d_model.h,
// models/losses.h), with each crop's camera and GT pose for validation and inference-style checks.
#include <string>
#include <vector>

#include "core/tensor.h"
#include "train/training_sample.h"

namespace rag6d {

struct TrainingBatch {
  int64_t index = 0;                        // position in the loader's stream of batches
  int64_t first_position = 0;               // item 0's position in the loader's stream of items
  Tensor images;                            // (B, 3, crop, crop), RGB under model.input_normalization
  Tensor masks;                             // (B, 1, crop, crop), visible mask in {0, 1}
  Tensor whole_masks;                       // (B, 1, crop, crop), whole silhouette in {0, 1}
  std::vector<int> obj_ids;                 // B
  std::vector<ContrastiveSamples> samples;  // B, pixels index the crop (y * crop + x)
  std::vector<CropCamera> crops;            // B: K' (intrinsics), R_z and the image-to-crop map
  std::vector<Pose> poses;                  // B: GT model to crop camera
  std::vector<TrainingInstance> instances;  // B: where each crop comes from

  int64_t size() const { return static_cast<int64_t>(obj_ids.size()); }
};

// (B, 3, S, S) network input from B crops (CV_32FC3 RGB in [0, 1], S x S, as crop_rgb), normalised as
// model.input_normalization says (train/input_normalization.h).
Tensor image_tensor(const std::vector<cv::Mat>& rgb_crops, const std::string& input_normalization);

// Stacks samples of the same crop size (at least one).
TrainingBatch collate(std::vector<TrainingSample> samples, const std::string& input_normalization);

}  // namespace rag6d
