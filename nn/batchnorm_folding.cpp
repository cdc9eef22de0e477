#include "nn/batchnorm_folding.h"

#include <stdexcept>

#include "nn/containers.h"
#include "nn/conv.h"
#include "nn/norm.h"
#include "nn/resnet.h"

namespace rag6d::nn {

namespace {

bool fold_pair(Convolution& conv, BatchNorm& bn) {
  if (bn.is_folded() || bn.num_features != conv.options.out_channels) return false;
  if (bn.is_training())
    throw std::logic_error("fold_batchnorm: a batch norm is in training mode (call eval() on the whole network)");
  const auto [scale, shift] = bn.eval_scale_and_shift();
  conv.absorb_output_affine(scale, shift);
  bn.mark_folded();
  return true;
}

bool fold_if_pair(Module& first, Module& second) {
  auto* bn = dynamic_cast<BatchNorm*>(&second);
  if (!bn) return false;
  auto* conv = dynamic_cast<Convolution*>(&first);
  return conv && fold_pair(*conv, *bn);
}

}  // namespace

int fold_batchnorm(Module& root) {
  int folded = 0;
  for (const auto& [name, module] : root.named_modules()) {
    if (auto* seq = dynamic_cast<Sequential*>(module)) {
      for (size_t i = 0; i + 1 < seq->size(); ++i) folded += fold_if_pair((*seq)[i], (*seq)[i + 1]);
    } else if (auto* block = dynamic_cast<ResidualBlock*>(module)) {
      for (const auto& [conv, bn] : block->conv_bn_pairs()) folded += fold_pair(*conv, *bn);
    } else if (auto* resnet = dynamic_cast<ResNet*>(module)) {
      folded += fold_pair(*resnet->conv1, *resnet->bn1);
    }
  }
  return folded;
}

bool has_folded_batchnorm(const Module& root) {
  if (auto* bn = dynamic_cast<const BatchNorm*>(&root); bn && bn->is_folded()) return true;
  for (const auto& [name, child] : root.children())
    if (has_folded_batchnorm(*child)) return true;
  return false;
}

}  // namespace rag6d::nn
