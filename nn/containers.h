#pragma once
// ModuleList and Sequential name their entries by index ("0", "1", ...), as PyTorch does, so
// `blocks.3.attn.qkv.weight` and `layer1.0.downsample.1.running_mean` come out right.
#include <memory>
#include <vector>

#include "nn/module.h"

namespace rag6d::nn {

template <class M = Module>
class ModuleList : public Module {
 public:
  std::shared_ptr<M> push_back(std::shared_ptr<M> module) {
    items_.push_back(register_module(std::to_string(items_.size()), std::move(module)));
    return items_.back();
  }
  size_t size() const { return items_.size(); }
  M& operator[](size_t i) const { return *items_.at(i); }
  typename std::vector<std::shared_ptr<M>>::const_iterator begin() const { return items_.begin(); }
  typename std::vector<std::shared_ptr<M>>::const_iterator end() const { return items_.end(); }

 private:
  std::vector<std::shared_ptr<M>> items_;
};

// Applies its layers in order.
class Sequential : public Layer {
 public:
  std::shared_ptr<Layer> push_back(std::shared_ptr<Layer> layer) {
    layers_.push_back(register_module(std::to_string(layers_.size()), std::move(layer)));
    return layers_.back();
  }
  size_t size() const { return layers_.size(); }
  Layer& operator[](size_t i) const { return *layers_.at(i); }

  Tensor forward(const Tensor& x) override {
    Tensor y = x;
    for (const auto& l : layers_) y = l->forward(y);
    return y;
  }

 private:
  std::vector<std::shared_ptr<Layer>> layers_;
};

}  // namespace rag6d::nn
