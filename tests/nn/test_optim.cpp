// Optimizer steps against hand-computed PyTorch update rules; schedule; clipping; state round trip.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/ops.h"
#include "core/random.h"
#include "nn/optim.h"

using namespace rag6d;
using namespace rag6d::nn;

namespace {
Tensor param(double value) { return full({1}, value, DType::F64).requires_grad_(); }
void set_grad(Tensor& p, double g) { p.set_grad(full(p.shape(), g, p.dtype())); }
}  // namespace

TEST_CASE("optim: SGD with momentum and weight decay, two steps by hand") {
  Tensor p = param(1.0);
  SGD sgd({{{p}, 0.1, 0.1}}, 0.9);
  set_grad(p, 0.5);
  sgd.step();  // d = 0.5 + 0.1 * 1 = 0.6, buffer = 0.6
  CHECK(p.item() == Approx(0.94).epsilon(1e-12));
  sgd.step();  // d = 0.5 + 0.094 = 0.594, buffer = 0.9 * 0.6 + 0.594 = 1.134
  CHECK(p.item() == Approx(0.94 - 0.1134).epsilon(1e-12));
}

TEST_CASE("optim: Adam bias correction and AdamW decoupled decay, by hand") {
  Tensor p = param(1.0);
  Adam adam({{{p}, 0.1}});
  set_grad(p, 0.5);
  adam.step();  // m = 0.05, v = 2.5e-4, corrected m / sqrt(v) = 1 -> p = 1 - 0.1
  CHECK(p.item() == Approx(0.9).epsilon(1e-7));
  adam.step();  // m = 0.095, v = 4.9975e-4; m / 0.19 = 0.5, sqrt(v / 0.001999) = 0.5 -> p -= 0.1
  CHECK(p.item() == Approx(0.8).epsilon(1e-7));

  Tensor q = param(1.0);
  AdamW adamw({{{q}, 0.1, 0.1}});
  set_grad(q, 0.5);
  adamw.step();  // q = 1 * (1 - 0.1 * 0.1) - 0.1
  CHECK(q.item() == Approx(0.89).epsilon(1e-7));

  Tensor r = param(1.0);
  Adam l2({{{r}, 0.1, 0.1}});  // L2 term folded into the gradient: the first step is still lr
  set_grad(r, 0.5);
  l2.step();
  CHECK(r.item() == Approx(0.9).epsilon(1e-7));
}

TEST_CASE("optim: per-group learning rates, frozen parameters skipped, zero_grad drops gradients") {
  Tensor a = param(1.0), b = param(1.0), frozen = param(1.0);
  SGD sgd({{{a}, 0.1}, {{b, frozen}, 0.01}});
  set_grad(a, 1.0);
  set_grad(b, 1.0);
  sgd.step();
  CHECK(a.item() == Approx(0.9));
  CHECK(b.item() == Approx(0.99));
  CHECK(frozen.item() == 1.0);
  sgd.zero_grad();
  CHECK_FALSE(a.grad().defined());
}

TEST_CASE("optim: warm-up, constant, linear decay, per group, gradient clipping by global norm") {
  const LrSchedule warmup{100, 100000, 0};
  CHECK(lr_factor(0, warmup) == Approx(0.01));
  CHECK(lr_factor(49, warmup) == Approx(0.5));
  CHECK(lr_factor(99, warmup) == 1.0);
  CHECK(lr_factor(99999, warmup) == 1.0);  // no decay: constant to the end
  CHECK(lr_factor(0, LrSchedule{}) == 1.0);
  const LrSchedule decay{100, 1000, 400};  // constant to step 600, then down to 1/400 at step 999
  CHECK(lr_factor(599, decay) == 1.0);
  CHECK(lr_factor(600, decay) == 1.0);
  CHECK(lr_factor(601, decay) == Approx(399.0 / 400));
  CHECK(lr_factor(800, decay) == Approx(0.5));
  CHECK(lr_factor(999, decay) == Approx(1.0 / 400));
  CHECK(lr_factor(5000, decay) == Approx(1.0 / 400));  // past the end (a resumed run): the floor
  CHECK(lr_factor(9, LrSchedule{100, 50, 50}) == Approx(0.1 * 41.0 / 50));  // warm-up and decay overlap
  Tensor a = param(0), b = param(0);
  Adam adam({{{a}, 3e-5}, {{b}, 1e-3}});
  apply_lr_schedule(adam, 9, warmup);
  CHECK(adam.groups()[0].lr == Approx(3e-6));
  CHECK(adam.groups()[1].lr == Approx(1e-4));

  set_grad(a, 3.0);
  set_grad(b, 4.0);
  CHECK(clip_grad_norm({a, b}, 1.0) == Approx(5.0));
  CHECK(a.grad().item() == Approx(0.6).epsilon(1e-6));
  CHECK(b.grad().item() == Approx(0.8).epsilon(1e-6));
  CHECK(clip_grad_norm({a, b}, 10.0) == Approx(1.0).epsilon(1e-5));  // below the limit: unchanged
  CHECK(a.grad().item() == Approx(0.6).epsilon(1e-6));
}

TEST_CASE("optim: state_dict round trip continues exactly where it stopped") {
  auto run = [](Tensor& p, Adam& adam, int steps) {
    for (int i = 0; i < steps; ++i) {
      set_grad(p, 0.3 + 0.1 * i);
      adam.step();
    }
  };
  Tensor p = param(1.0);
  Adam adam({{{p}, 0.05}});
  run(p, adam, 2);
  const auto state = adam.state_dict();
  CHECK(state.count("state.0.0.exp_avg_sq") == 1);
  CHECK(state.at("state.0.0.step").item() == 2);

  Tensor q = full({1}, p.item(), DType::F64).requires_grad_();
  Adam resumed({{{q}, 0.05}});
  resumed.load_state_dict(state);
  set_grad(p, 0.7);
  adam.step();
  set_grad(q, 0.7);
  resumed.step();
  CHECK(q.item() == p.item());
  CHECK(resumed.steps_taken() == 3);
  CHECK_THROWS_WITH(resumed.load_state_dict({{"state.0.5.exp_avg", zeros({1})}}),
                    Catch::Contains("names no parameter"));
}

TEST_CASE("optim: a float32 Adam step over many values (the threaded, vectorised loop) matches a float64 reference") {
  Generator gen(11);
  const int64_t n = 70001;  // several chunks of the pool and a vector tail
  Tensor p = randn({n}, gen).requires_grad_();
  std::vector<double> ref_p = p.to_doubles(), m(n, 0), v(n, 0);
  Adam adam({{{p}, 1e-3}});
  const double b1 = 0.9, b2 = 0.999, eps = 1e-8, lr = 1e-3;
  for (int step = 1; step <= 3; ++step) {
    const Tensor g = randn({n}, gen);
    p.set_grad(g);
    adam.step();
    const std::vector<double> gd = g.to_doubles();
    for (int64_t j = 0; j < n; ++j) {
      m[j] = b1 * m[j] + (1 - b1) * gd[j];
      v[j] = b2 * v[j] + (1 - b2) * gd[j] * gd[j];
      const double denom = std::sqrt(v[j]) / std::sqrt(1 - std::pow(b2, step)) + eps;
      ref_p[j] -= lr / (1 - std::pow(b1, step)) * m[j] / denom;
    }
  }
  const std::vector<double> got = p.to_doubles();
  double worst = 0;
  for (int64_t j = 0; j < n; ++j) worst = std::max(worst, std::abs(got[j] - ref_p[j]));
  CHECK(worst < 1e-6);  // steps of 1e-3, each right to float32 rounding
}
