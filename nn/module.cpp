#include "nn/module.h"

#include <stdexcept>

namespace rag6d::nn {

void Module::check_new_name(const std::string& name) const {
  if (name.empty() || name.find('.') != std::string::npos)
    throw std::invalid_argument("Module: invalid entry name '" + name + "' (non-empty, no dots)");
  auto taken = [&](const auto& entries) {
    for (const auto& e : entries)
      if (e.first == name) return true;
    return false;
  };
  if (taken(parameters_) || taken(buffers_) || taken(children_))
    throw std::invalid_argument("Module: the name '" + name + "' is registered twice");
}

void Module::register_parameter(const std::string& name, Tensor* slot) {
  if (!slot->defined()) return;  // an absent optional parameter (PyTorch's None), e.g. bias=False
  check_new_name(name);
  slot->requires_grad_(true);
  parameters_.emplace_back(name, slot);
}

void Module::register_buffer(const std::string& name, Tensor* slot) {
  check_new_name(name);
  if (!slot->defined()) throw std::invalid_argument("Module: buffer '" + name + "' is undefined");
  buffers_.emplace_back(name, slot);
}

void Module::add_child(const std::string& name, std::shared_ptr<Module> module) {
  check_new_name(name);
  if (!module) throw std::invalid_argument("Module: submodule '" + name + "' is null");
  children_.emplace_back(name, std::move(module));
}

void Module::collect_slots(const std::string& prefix, std::vector<Slot>& out) {
  for (auto& [name, slot] : parameters_) out.push_back({prefix + name, slot, true});
  for (auto& [name, slot] : buffers_) out.push_back({prefix + name, slot, false});
  for (auto& [name, child] : children_) child->collect_slots(prefix + name + ".", out);
}

std::vector<Module::Slot> Module::named_slots() {
  std::vector<Slot> out;
  collect_slots("", out);
  return out;
}

namespace {
std::vector<NamedTensor> filtered(const std::vector<Module::Slot>& slots, bool parameters, bool buffers) {
  std::vector<NamedTensor> out;
  for (const auto& s : slots)
    if ((s.is_parameter && parameters) || (!s.is_parameter && buffers)) out.emplace_back(s.name, *s.tensor);
  return out;
}
}  // namespace

// The registry itself is not modified by these; named_slots() is non-const only because it
// hands out writable slots.
std::vector<NamedTensor> Module::named_parameters() const {
  return filtered(const_cast<Module*>(this)->named_slots(), true, false);
}
std::vector<NamedTensor> Module::named_buffers() const {
  return filtered(const_cast<Module*>(this)->named_slots(), false, true);
}
std::vector<NamedTensor> Module::state_dict() const {
  return filtered(const_cast<Module*>(this)->named_slots(), true, true);
}

std::vector<Tensor> Module::parameters() const {
  std::vector<Tensor> out;
  for (auto& [name, t] : named_parameters()) out.push_back(t);
  return out;
}

std::vector<std::pair<std::string, Module*>> Module::named_modules() {
  std::vector<std::pair<std::string, Module*>> out{{"", this}};
  for (auto& [name, child] : children_)
    for (auto& [sub, m] : child->named_modules()) out.emplace_back(sub.empty() ? name : name + "." + sub, m);
  return out;
}

Module& Module::submodule(const std::string& dotted_name) {
  Module* m = this;
  size_t start = 0;
  while (start <= dotted_name.size()) {
    const size_t dot = dotted_name.find('.', start);
    const std::string part = dotted_name.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    Module* next = nullptr;
    for (auto& [name, child] : m->children_)
      if (name == part) next = child.get();
    if (!next) throw std::invalid_argument("Module: no submodule '" + part + "' in '" + dotted_name + "'");
    m = next;
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  return *m;
}

int64_t Module::num_parameters() const {
  int64_t n = 0;
  for (const Tensor& p : parameters()) n += p.numel();
  return n;
}

int64_t Module::num_trainable_parameters() const {
  int64_t n = 0;
  for (const Tensor& p : parameters())
    if (p.requires_grad()) n += p.numel();
  return n;
}

void Module::train(bool on) {
  training_ = on;
  for (auto& [name, child] : children_) child->train(on);
}

void Module::set_requires_grad(bool on) {
  for (auto& [name, p] : named_parameters()) p.requires_grad_(on);
}

void Module::to(DType dtype) {
  for (const Slot& s : named_slots()) {
    if (s.tensor->dtype() == dtype) continue;
    const bool grad = s.tensor->requires_grad();
    *s.tensor = s.tensor->detach().to(dtype);
    if (grad) s.tensor->requires_grad_(true);
  }
}

}  // namespace rag6d::nn
