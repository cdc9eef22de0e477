#pragma once
// How a crop's RGB becomes the network's input (model.input_normalization), the same for training
// batches (train/training_batch.h) and inference crops (train/inference_crop.h):
//   "imagenet": (x - ImageNet mean) / ImageNet std per channel, what pretrained trunks expect;
//   "per_crop": each channel of each crop standardised by that crop's own mean and std, so that a global
//               gain, offset or colour cast of the camera (a dim, blue-tinted sensor) leaves the input
//               nearly unchanged; the std is floored at kMinCropStd so flat crops are not blown up.
#include <string>

#include "core/tensor.h"
#include "models/model_config.h"

namespace rag6d {

constexpr float kMinCropStd = 0.01f;  // intensity in [0, 1]

// (B, 3, H, W) RGB in [0, 1] -> (B, 3, H, W) network input.
Tensor normalize_input(const Tensor& rgb01, const std::string& input_normalization);

// Throws naming `where` (a checkpoint) when the checkpoint's stored run config (JSON) was trained with a
// different model.input_normalization than `model` asks for; a config without the key (checkpoints
// from before the option) was trained with "imagenet".
void check_input_normalization(const std::string& checkpoint_config_json, const ModelConfig& model,
                               const std::string& where);

}  // namespace rag6d
