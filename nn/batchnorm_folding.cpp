#include "nn/batchnorm_folding.h"

#include <stdexcept>

#include "nn/containers.h"
#include "nn/conv.h"
#include "nn/norm.h"
#include "nn/resnet.h"

namespace rag6d::nn {

namespace {

template <class Conv>
bool fold_pair(Conv& conv, BatchNorm& bn) {
  if (bn.is_folded() || bn.num_features != conv.options.out_channels) return false;
  const auto [scale, shift] = bn.eval_scale_and_shift();
  conv.absorb_output_affine(scale, shift);
  bn.mark_folded();
  return true;
}

bool fold_if_pair(Module& first, Module& second) {
  auto* bn = dynamic_cast<BatchNorm*>(&second);
  if (!bn) return false;
  if (auto* c = dynamic_cast<Conv2d*>(&first)) return fold_pair(*c, *bn);
  if (auto* c = dynamic_cast<Conv1d*>(&first)) return fold_pair(*c, *bn);
  return false;
}

}  // namespace

int fold_batchnorm(Module& root) {
  if (root.is_training()) throw std::logic_error("fold_batchnorm: the module must be in eval mode");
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

}  // namespace rag6d::nn
