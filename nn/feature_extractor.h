#pragma once
// A backbone that maps an image batch (N, 3, H, W) to named feature tensors: what `rag6d forward`
// writes and what the models consume (ResNet: conv1, layer1.., pool; DINOv2: x_norm_clstoken,
// x_norm_patchtokens).
#include <map>
#include <string>

#include "nn/module.h"

namespace rag6d::nn {

class FeatureExtractor : public Module {
 public:
  virtual std::map<std::string, Tensor> named_features(const Tensor& x) = 0;
};

}  // namespace rag6d::nn
