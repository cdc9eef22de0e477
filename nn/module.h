#pragma once
// Module: the registry of parameters, buffers and submodules by name (as the PyTorch C++
// frontend). named_parameters() yields PyTorch's dotted names (`blocks.3.attn.qkv.weight`) in
// PyTorch's order — a module's own entries first, then each child in registration order — so a
// converted checkpoint loads by name (nn/state_dict.h).
//
// A layer keeps its tensors as members and registers their addresses; the registry can then
// swap a tensor (dtype conversion, gradient checks) without the layer noticing. Modules are
// therefore neither copyable nor movable; hold them by shared_ptr.
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "core/tensor.h"

namespace rag6d::nn {

using NamedTensor = std::pair<std::string, Tensor>;

class Module {
 public:
  Module() = default;
  virtual ~Module() = default;
  Module(const Module&) = delete;
  Module& operator=(const Module&) = delete;

  std::vector<NamedTensor> named_parameters() const;
  std::vector<NamedTensor> named_buffers() const;
  std::vector<Tensor> parameters() const;
  // Parameters and buffers together, in PyTorch's state_dict order (per module: parameters,
  // then buffers, then children).
  std::vector<NamedTensor> state_dict() const;
  // Every registered tensor slot, with its name; changing *slot replaces the tensor everywhere.
  struct Slot {
    std::string name;
    Tensor* tensor;
    bool is_parameter;
  };
  std::vector<Slot> named_slots();
  // This module ("") and every descendant, depth first.
  std::vector<std::pair<std::string, Module*>> named_modules();
  const std::vector<std::pair<std::string, std::shared_ptr<Module>>>& children() const { return children_; }
  // A descendant by dotted name ("layer1.0.downsample"); throws naming the missing part.
  Module& submodule(const std::string& dotted_name);

  int64_t num_parameters() const;
  int64_t num_trainable_parameters() const;

  // Training mode for this module and all descendants (dropout, batch statistics).
  void train(bool on = true);
  void eval() { train(false); }
  bool is_training() const { return training_; }

  // requires_grad false (frozen) or true for every parameter of this subtree.
  void set_requires_grad(bool on);
  void freeze() { set_requires_grad(false); }

  // Converts every parameter and buffer (float64 for gradient checks); keeps requires_grad.
  void to(DType dtype);

 protected:
  // `slot` must be a member of the derived layer; a parameter is made a leaf requiring grad.
  // An undefined parameter is an absent optional one (PyTorch's None) and is not registered.
  void register_parameter(const std::string& name, Tensor* slot);
  void register_buffer(const std::string& name, Tensor* slot);
  template <class M>
  std::shared_ptr<M> register_module(const std::string& name, std::shared_ptr<M> module) {
    add_child(name, module);
    return module;
  }

 private:
  void add_child(const std::string& name, std::shared_ptr<Module> module);
  void check_new_name(const std::string& name) const;
  void collect_slots(const std::string& prefix, std::vector<Slot>& out);

  std::vector<std::pair<std::string, Tensor*>> parameters_, buffers_;
  std::vector<std::pair<std::string, std::shared_ptr<Module>>> children_;
  bool training_ = true;
};

// A module mapping one tensor to one tensor: what Sequential chains.
class Layer : public Module {
 public:
  virtual Tensor forward(const Tensor& x) = 0;
};

}  // namespace rag6d::nn
