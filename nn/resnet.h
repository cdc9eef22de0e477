#pragma once
// torchvision's ResNet / ResNeXt (v1.5: the stride sits on the 3x3 convolution) with its exact
// parameter names, so torchvision checkpoints load by name: conv1, bn1, layer<s>.<b>.conv1/bn1/...,
// layer<s>.<b>.downsample.{0 (1x1 conv), 1 (BatchNorm2d)}. There is no `fc`: the network is a
// feature extractor returning the stem after bn1 + relu (stride 2), every stage's output and the
// global average pool. Initialisation as torchvision: kaiming_normal(fan_out, relu) convolutions,
// BatchNorm weight 1 and bias 0.
#include <memory>
#include <string>
#include <vector>

#include "nn/containers.h"
#include "nn/conv.h"
#include "nn/feature_extractor.h"
#include "nn/norm.h"

namespace rag6d::nn {

struct ResNetOptions {
  int depth = 18;                        // 18, 34 (BasicBlock), 50, 101, 152 (Bottleneck)
  int groups = 1, width_per_group = 64;  // ResNeXt-101 32x8d: depth 101, groups 32, width 8
  int stages = 4;                        // build layer1..layer<stages> only (a trunk "up to stride 8" is stages = 2)
};

// conv 3x3 / 1x1 + BatchNorm2d pair shared by both block kinds.
class ResidualBlock : public Layer {
 public:
  Tensor forward(const Tensor& x) override;
  // Each convolution with the batch norm applied to its output.
  const std::vector<std::pair<std::shared_ptr<Conv2d>, std::shared_ptr<BatchNorm2d>>>& conv_bn_pairs() const {
    return convs_;
  }

 protected:
  // Adds conv<i> + bn<i> (torchvision's names).
  void add_conv_bn(int index, const ConvOptions& conv);
  void set_downsample(int64_t in_channels, int64_t out_channels, int stride);

 private:
  std::vector<std::pair<std::shared_ptr<Conv2d>, std::shared_ptr<BatchNorm2d>>> convs_;
  std::shared_ptr<Sequential> downsample_;
};

class BasicBlock : public ResidualBlock {
 public:
  static constexpr int expansion = 1;
  BasicBlock(int64_t in_channels, int64_t planes, int stride, int groups, int width_per_group);
};

class Bottleneck : public ResidualBlock {
 public:
  static constexpr int expansion = 4;
  Bottleneck(int64_t in_channels, int64_t planes, int stride, int groups, int width_per_group);
};

struct ResNetFeatures {
  Tensor conv1;                // (N, 64, H/2, W/2) after bn1 + relu
  std::vector<Tensor> layers;  // layer1.. (strides 4, 8, 16, 32)
  Tensor pool;                 // (N, C_last) global average of the last stage
};

class ResNet : public FeatureExtractor {
 public:
  explicit ResNet(const ResNetOptions& options);
  ResNetFeatures forward(const Tensor& x);
  // "conv1", "layer1".."layer<stages>", "pool".
  std::map<std::string, Tensor> named_features(const Tensor& x) override;
  // Output channels of layer<stage> (1-based).
  int64_t stage_channels(int stage) const;
  // Checkpoint keys this backbone does not have (`fc.`, stages not built): pass to LoadOptions.
  std::vector<std::string> absent_checkpoint_prefixes() const;

  ResNetOptions options;
  std::shared_ptr<Conv2d> conv1;
  std::shared_ptr<BatchNorm2d> bn1;
  std::vector<std::shared_ptr<Sequential>> stages;
};

}  // namespace rag6d::nn
