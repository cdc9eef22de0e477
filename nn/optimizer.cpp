#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "core/autograd.h"
#include "core/strided.h"
#include "nn/optim.h"

namespace rag6d::nn {

Optimizer::Optimizer(std::vector<ParamGroup> groups) : groups_(std::move(groups)) {
  for (auto& g : groups_) {
    if (g.base_lr == 0) g.base_lr = g.lr;
    for (const Tensor& p : g.params)
      if (!p.defined() || !p.is_contiguous())
        throw std::invalid_argument("Optimizer: parameters must be defined, contiguous tensors");
    state_.emplace_back(g.params.size());
  }
}

Tensor& Optimizer::buffer(ParamState& state, const std::string& name, const Tensor& like) {
  auto it = state.buffers.find(name);
  if (it == state.buffers.end()) it = state.buffers.emplace(name, zeros(like.shape(), like.dtype())).first;
  return it->second;
}

void Optimizer::step() {
  NoGradGuard no_grad;
  for (size_t g = 0; g < groups_.size(); ++g)
    for (size_t i = 0; i < groups_[g].params.size(); ++i) {
      Tensor& p = groups_[g].params[i];
      const Tensor grad = p.grad();
      if (!grad.defined()) continue;
      ParamState& s = state_[g][i];
      ++s.step;
      update(p, grad.to(p.dtype()).contiguous(), s, groups_[g]);
      ++p.storage()->version;  // an in-place write: tensors saved for backward see it
    }
  ++steps_;
}

void Optimizer::zero_grad() {
  for (auto& g : groups_)
    for (Tensor& p : g.params) p.zero_grad();
}

std::map<std::string, Tensor> Optimizer::state_dict() const {
  std::map<std::string, Tensor> out;
  for (size_t g = 0; g < groups_.size(); ++g) {
    out["group." + std::to_string(g) + ".lr"] = scalar_tensor(groups_[g].lr, DType::F64);
    for (size_t i = 0; i < state_[g].size(); ++i) {
      const ParamState& s = state_[g][i];
      if (s.step == 0) continue;
      const std::string prefix = "state." + std::to_string(g) + "." + std::to_string(i) + ".";
      out[prefix + "step"] = scalar_tensor(static_cast<double>(s.step), DType::F64);
      for (const auto& [name, t] : s.buffers) out[prefix + name] = t;
    }
  }
  out["steps"] = scalar_tensor(static_cast<double>(steps_), DType::F64);
  return out;
}

void Optimizer::load_state_dict(const std::map<std::string, Tensor>& state) {
  auto index = [&](const std::string& key, size_t& pos) {
    const size_t dot = key.find('.', pos);
    if (dot == std::string::npos) throw std::runtime_error("optimizer state: malformed key '" + key + "'");
    const size_t v = std::stoul(key.substr(pos, dot - pos));
    pos = dot + 1;
    return v;
  };
  for (const auto& [key, t] : state) {
    if (key == "steps") {
      steps_ = static_cast<int64_t>(t.item());
    } else if (key.rfind("group.", 0) == 0) {
      size_t pos = 6;
      const size_t g = index(key, pos);
      if (g >= groups_.size() || key.substr(pos) != "lr")
        throw std::runtime_error("optimizer state: unknown key '" + key + "'");
      groups_[g].lr = t.item();
    } else if (key.rfind("state.", 0) == 0) {
      size_t pos = 6;
      const size_t g = index(key, pos);
      const size_t i = g < groups_.size() ? index(key, pos) : 0;
      if (g >= groups_.size() || i >= groups_[g].params.size())
        throw std::runtime_error("optimizer state: key '" + key + "' names no parameter of this optimizer");
      const std::string name = key.substr(pos);
      ParamState& s = state_[g][i];
      if (name == "step") {
        s.step = static_cast<int64_t>(t.item());
      } else {
        const Tensor& p = groups_[g].params[i];
        if (t.shape() != p.shape())
          throw std::runtime_error("optimizer state: '" + key + "' has shape " + shape_str(t.shape()) +
                                   ", the parameter " + shape_str(p.shape()));
        s.buffers[name] = t.to(p.dtype()).contiguous().clone();
      }
    } else {
      throw std::runtime_error("optimizer state: unknown key '" + key + "'");
    }
  }
}

double lr_factor(int64_t step, const LrSchedule& schedule) {
  double f = 1.0;
  if (schedule.warmup_steps > 0)
    f = std::min(1.0, static_cast<double>(step + 1) / static_cast<double>(schedule.warmup_steps));
  const int64_t remaining = schedule.total_steps - step;
  if (schedule.decay_steps > 0 && remaining < schedule.decay_steps)
    f *= static_cast<double>(std::max<int64_t>(remaining, 1)) / static_cast<double>(schedule.decay_steps);
  return f;
}

void apply_lr_schedule(Optimizer& optimizer, int64_t step, const LrSchedule& schedule) {
  const double f = lr_factor(step, schedule);
  for (auto& g : optimizer.groups()) g.lr = g.base_lr * f;
}

double clip_grad_norm(const std::vector<Tensor>& params, double max_norm) {
  NoGradGuard no_grad;
  double total = 0;
  for (const Tensor& p : params) {
    const Tensor g = p.grad();
    if (!g.defined()) continue;
    for (double v : g.to_doubles()) total += v * v;
  }
  total = std::sqrt(total);
  const double coef = max_norm / (total + 1e-6);
  if (coef < 1)
    for (const Tensor& p : params) {
      Tensor g = p.grad();
      if (!g.defined()) continue;
      dispatch(g.dtype(), [&](auto zero) {
        using T = decltype(zero);
        T* d = static_cast<T*>(g.storage()->data);
        for_each_offset(g, [&](int64_t o) { d[o] = static_cast<T>(d[o] * coef); });
      });
      ++g.storage()->version;
    }
  return total;
}

}  // namespace rag6d::nn
