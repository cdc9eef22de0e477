#pragma once
// Optimizers with PyTorch's update rules (torch.optim, defaults foreach=False, maximize=False):
//   SGD:   g += wd p; b = momentum b + (1 - dampening) g (b = g on the first step); p -= lr b
//   Adam:  g += wd p; m = b1 m + (1 - b1) g; v = b2 v + (1 - b2) g^2;
//          p -= lr / (1 - b1^t) * m / (sqrt(v) / sqrt(1 - b2^t) + eps)
//   AdamW: p *= 1 - lr wd first (decoupled decay), then Adam without the wd term.
// Parameters come in groups, each with its own learning rate and weight decay. Parameters without
// a gradient are skipped (frozen, or unused in this step). The per-parameter state is exposed by
// name so a trainer can checkpoint and restore it.
#include <map>
#include <string>
#include <vector>

#include "core/tensor.h"

namespace rag6d::nn {

struct ParamGroup {
  std::vector<Tensor> params;
  double lr = 1e-3;
  double weight_decay = 0;
  double base_lr = 0;  // the lr schedules scale; 0 = take `lr` at construction
};

class Optimizer {
 public:
  explicit Optimizer(std::vector<ParamGroup> groups);
  virtual ~Optimizer() = default;

  void step();
  // Drops every gradient (PyTorch's set_to_none = true).
  void zero_grad();
  std::vector<ParamGroup>& groups() { return groups_; }
  int64_t steps_taken() const { return steps_; }

  // "state.<group>.<index>.<buffer>" for every buffer, "state.<group>.<index>.step" and
  // "group.<group>.lr"; load_state_dict restores them (throws on unknown or mis-shaped keys).
  std::map<std::string, Tensor> state_dict() const;
  void load_state_dict(const std::map<std::string, Tensor>& state);

 protected:
  struct ParamState {
    int64_t step = 0;
    std::map<std::string, Tensor> buffers;  // exp_avg, exp_avg_sq, momentum_buffer
  };
  // Updates one contiguous parameter in place from its (contiguous) gradient.
  virtual void update(Tensor& param, const Tensor& grad, ParamState& state, const ParamGroup& group) = 0;
  // The state buffer `name` of a parameter, created as zeros on first use.
  static Tensor& buffer(ParamState& state, const std::string& name, const Tensor& like);

 private:
  std::vector<ParamGroup> groups_;
  std::vector<std::vector<ParamState>> state_;
  int64_t steps_ = 0;
};

class SGD : public Optimizer {
 public:
  SGD(std::vector<ParamGroup> groups, double momentum = 0, double dampening = 0, bool nesterov = false);

 private:
  void update(Tensor& param, const Tensor& grad, ParamState& state, const ParamGroup& group) override;
  double momentum_, dampening_;
  bool nesterov_;
};

class Adam : public Optimizer {
 public:
  Adam(std::vector<ParamGroup> groups, double beta1 = 0.9, double beta2 = 0.999, double eps = 1e-8);

 protected:
  Adam(std::vector<ParamGroup> groups, double beta1, double beta2, double eps, bool decoupled_weight_decay);

 private:
  void update(Tensor& param, const Tensor& grad, ParamState& state, const ParamGroup& group) override;
  double beta1_, beta2_, eps_;
  bool decoupled_weight_decay_;
};

// Adam with decoupled weight decay; give each group its weight_decay (PyTorch's default is 0.01).
class AdamW : public Adam {
 public:
  AdamW(std::vector<ParamGroup> groups, double beta1 = 0.9, double beta2 = 0.999, double eps = 1e-8)
      : Adam(std::move(groups), beta1, beta2, eps, true) {}
};

// Warm-up, constant, then an optional linear decay (warmup-stable-decay): the factor on base_lr is
// min(1, (step + 1) / warmup_steps) (step 0 already uses 1 / warmup_steps; warmup_steps <= 0: no
// warm-up), times (total_steps - step) / decay_steps over the last decay_steps steps before
// total_steps (decay_steps <= 0: constant to the end). The decay ends at 1 / decay_steps on the last
// step, never 0, so every step trains.
struct LrSchedule {
  int64_t warmup_steps = 0;
  int64_t total_steps = 0;
  int64_t decay_steps = 0;
};
double lr_factor(int64_t step, const LrSchedule& schedule);
// Sets every group's lr to base_lr * lr_factor(step, schedule).
void apply_lr_schedule(Optimizer& optimizer, int64_t step, const LrSchedule& schedule);

// Scales all gradients so that their global L2 norm is at most max_norm (as
// torch.nn.utils.clip_grad_norm_, coefficient max_norm / (norm + 1e-6)); returns the norm before.
double clip_grad_norm(const std::vector<Tensor>& params, double max_norm);

}  // namespace rag6d::nn
