#pragma once
// Batch-norm folding for inference: an eval-mode BatchNorm applied to a convolution's output is
// an affine map per channel, so it can go into that convolution's weight and bias, saving a pass
// over every feature map. Folds the pairs whose data flow is known: adjacent (Conv, BatchNorm)
// entries of a Sequential (PointNet, ResNet downsample), each ResidualBlock's conv<i>/bn<i> and a
// ResNet's stem. The folded network computes the same function in eval mode (to float rounding)
// and can no longer train. Fold after the last load: its convolutions gain biases the unfolded
// network does not have, so nn::load_state_dict and save_state_dict refuse a folded network.
#include "nn/module.h"

namespace rag6d::nn {

// Folds every such pair under `root` (every batch norm must be in eval mode); returns how many
// were folded.
int fold_batchnorm(Module& root);

// Whether a batch norm under `root` has been folded.
bool has_folded_batchnorm(const Module& root);

}  // namespace rag6d::nn
