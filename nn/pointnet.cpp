#include "nn/pointnet.h"

#include <stdexcept>

#include "nn/activation.h"
#include "nn/conv.h"
#include "nn/norm.h"

namespace rag6d::nn {

PointNet::PointNet(const std::vector<int64_t>& widths) : layers(std::make_shared<Sequential>()) {
  if (widths.size() < 2) throw std::invalid_argument("PointNet: needs at least an input and an output width");
  register_module("layers", layers);
  for (size_t i = 0; i + 1 < widths.size(); ++i) {
    layers->push_back(std::make_shared<Conv1d>(ConvOptions::of(widths[i], widths[i + 1], 1)));
    if (i + 2 < widths.size()) {
      layers->push_back(std::make_shared<BatchNorm1d>(widths[i + 1]));
      layers->push_back(std::make_shared<ReLU>());
    }
  }
}

}  // namespace rag6d::nn
