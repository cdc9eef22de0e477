#pragma once
// PointNet-style shared per-point MLP on (N, C, P): Conv1d(k=1) + BatchNorm1d + ReLU for every
// width but the last, then a plain Conv1d(k=1). Names layers.<i>.* (Sequential indices).
#include <memory>
#include <vector>

#include "nn/containers.h"

namespace rag6d::nn {

class PointNet : public Layer {
 public:
  // widths = {in, hidden..., out}, at least two entries.
  explicit PointNet(const std::vector<int64_t>& widths);
  Tensor forward(const Tensor& x) override { return layers->forward(x); }

  std::shared_ptr<Sequential> layers;
};

}  // namespace rag6d::nn
