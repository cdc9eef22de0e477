#include "nn/resnet.h"

#include <stdexcept>

#include "core/ops.h"
#include "core/random.h"
#include "nn/init.h"

namespace rag6d::nn {

namespace {
// torchvision's convolutions: "same" padding, no bias (a BatchNorm follows).
ConvOptions conv(int64_t in, int64_t out, int kernel, int stride = 1, int groups = 1) {
  return ConvOptions::of(in, out, kernel, stride, kernel / 2, groups, false);
}

std::shared_ptr<Conv2d> make_conv(const ConvOptions& o) {
  auto c = std::make_shared<Conv2d>(o);
  init::kaiming_normal_fan_out_relu_(c->weight, default_generator());
  return c;
}

bool is_bottleneck(int depth) { return depth >= 50; }

std::vector<int> blocks_per_stage(int depth) {
  switch (depth) {
    case 18:
      return {2, 2, 2, 2};
    case 34:
      return {3, 4, 6, 3};
    case 50:
      return {3, 4, 6, 3};
    case 101:
      return {3, 4, 23, 3};
    case 152:
      return {3, 8, 36, 3};
    default:
      throw std::invalid_argument("ResNet: depth " + std::to_string(depth) + " is not one of 18, 34, 50, 101, 152");
  }
}
}  // namespace

void ResidualBlock::add_conv_bn(int index, const ConvOptions& o) {
  auto c = register_module("conv" + std::to_string(index), make_conv(o));
  auto bn = register_module("bn" + std::to_string(index), std::make_shared<BatchNorm2d>(o.out_channels));
  convs_.emplace_back(c, bn);
}

void ResidualBlock::set_downsample(int64_t in_channels, int64_t out_channels, int stride) {
  if (stride == 1 && in_channels == out_channels) return;
  downsample_ = register_module("downsample", std::make_shared<Sequential>());
  downsample_->push_back(make_conv(conv(in_channels, out_channels, 1, stride)));
  downsample_->push_back(std::make_shared<BatchNorm2d>(out_channels));
}

Tensor ResidualBlock::forward(const Tensor& x) {
  Tensor y = x;
  for (size_t i = 0; i < convs_.size(); ++i) {
    y = convs_[i].second->forward(convs_[i].first->forward(y));
    if (i + 1 < convs_.size()) y = relu(y);
  }
  return relu(add(y, downsample_ ? downsample_->forward(x) : x));
}

BasicBlock::BasicBlock(int64_t in_channels, int64_t planes, int stride, int groups, int width_per_group) {
  if (groups != 1 || width_per_group != 64)
    throw std::invalid_argument("BasicBlock: only groups = 1 and width_per_group = 64 (as torchvision)");
  add_conv_bn(1, conv(in_channels, planes, 3, stride));
  add_conv_bn(2, conv(planes, planes, 3));
  set_downsample(in_channels, planes * expansion, stride);
}

Bottleneck::Bottleneck(int64_t in_channels, int64_t planes, int stride, int groups, int width_per_group) {
  const int64_t width = planes * width_per_group / 64 * groups;
  add_conv_bn(1, conv(in_channels, width, 1));
  add_conv_bn(2, conv(width, width, 3, stride, groups));
  add_conv_bn(3, conv(width, planes * expansion, 1));
  set_downsample(in_channels, planes * expansion, stride);
}

ResNet::ResNet(const ResNetOptions& o) : options(o) {
  const std::vector<int> blocks = blocks_per_stage(o.depth);
  if (o.stages < 1 || o.stages > 4) throw std::invalid_argument("ResNet: stages must be 1..4");
  conv1 = register_module("conv1", make_conv(conv(3, 64, 7, 2)));
  bn1 = register_module("bn1", std::make_shared<BatchNorm2d>(64));
  int64_t in_channels = 64;
  for (int s = 0; s < o.stages; ++s) {
    const int64_t planes = 64 << s;
    auto stage = register_module("layer" + std::to_string(s + 1), std::make_shared<Sequential>());
    for (int b = 0; b < blocks[s]; ++b) {
      const int stride = (b == 0 && s > 0) ? 2 : 1;
      if (is_bottleneck(o.depth)) {
        stage->push_back(std::make_shared<Bottleneck>(in_channels, planes, stride, o.groups, o.width_per_group));
        in_channels = planes * Bottleneck::expansion;
      } else {
        stage->push_back(std::make_shared<BasicBlock>(in_channels, planes, stride, o.groups, o.width_per_group));
        in_channels = planes * BasicBlock::expansion;
      }
    }
    stages.push_back(stage);
  }
}

int64_t ResNet::stage_channels(int stage) const {
  if (stage < 1 || stage > options.stages) throw std::invalid_argument("ResNet: no stage " + std::to_string(stage));
  return (64 << (stage - 1)) * (is_bottleneck(options.depth) ? Bottleneck::expansion : BasicBlock::expansion);
}

std::vector<std::string> ResNet::absent_checkpoint_prefixes() const {
  std::vector<std::string> prefixes{"fc."};
  for (int s = options.stages + 1; s <= 4; ++s) prefixes.push_back("layer" + std::to_string(s) + ".");
  return prefixes;
}

ResNetFeatures ResNet::forward(const Tensor& x) {
  if (x.dim() != 4 || x.size(1) != 3)
    throw std::invalid_argument("ResNet: expected input (N, 3, H, W), got " + shape_str(x.shape()));
  ResNetFeatures f;
  f.conv1 = relu(bn1->forward(conv1->forward(x)));
  Tensor y = max_pool2d(f.conv1, 3, 2, 1);
  for (const auto& stage : stages) {
    y = stage->forward(y);
    f.layers.push_back(y);
  }
  f.pool = mean(y, {2, 3});
  return f;
}

std::map<std::string, Tensor> ResNet::named_features(const Tensor& x) {
  ResNetFeatures f = forward(x);
  std::map<std::string, Tensor> out{{"conv1", f.conv1}, {"pool", f.pool}};
  for (size_t i = 0; i < f.layers.size(); ++i) out["layer" + std::to_string(i + 1)] = f.layers[i];
  return out;
}

}  // namespace rag6d::nn
