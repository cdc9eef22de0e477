// sync_batch_norm over a batch split between two threads standing in for two processes: the output,
// the running statistics and the gradients must be those of batch_norm on the whole batch.
#include <catch2/catch.hpp>

#include <cmath>
#include <condition_variable>
#include <mutex>
#include <thread>

#include "core/ops.h"
#include "core/random.h"
#include "grad_helpers.h"

using namespace rag6d;
using test::max_diff;

namespace {

// An all-sum between two threads: each call waits for the other thread's matching call (Catch2's
// assertions are not thread-safe, so the threads assert nothing).
class TwoThreadSum {
 public:
  void operator()(double* values, int64_t n) {
    std::unique_lock<std::mutex> lock(mutex_);
    const int round = round_;
    if (arrived_ == 0) {
      partial_.assign(values, values + n);
    } else {
      for (int64_t i = 0; i < n; ++i) partial_[i] += values[i];
    }
    if (++arrived_ == 2) {
      total_ = partial_;
      arrived_ = 0;
      ++round_;
      done_.notify_all();
    } else {
      done_.wait(lock, [&] { return round_ != round; });
    }
    std::copy(total_.begin(), total_.end(), values);
  }

 private:
  std::mutex mutex_;
  std::condition_variable done_;
  std::vector<double> partial_, total_;
  int arrived_ = 0, round_ = 0;
};

struct Part {
  Tensor x, weight, bias, running_mean, running_var, y;
};

}  // namespace

TEST_CASE("sync_batch_norm over two parts equals batch_norm over the whole batch") {
  Generator gen(7);
  const Tensor x = randn({5, 3, 4}, gen, DType::F64), w = randn({3}, gen, DType::F64), b = randn({3}, gen, DType::F64);
  const Tensor dy = randn({5, 3, 4}, gen, DType::F64);

  // The reference: one process, the whole batch.
  Tensor rx = x.clone().requires_grad_(), rw = w.clone().requires_grad_(), rb = b.clone().requires_grad_();
  Tensor rm = zeros({3}, DType::F64), rv = ones({3}, DType::F64);
  const Tensor ry = batch_norm(rx, rm, rv, rw, rb, true);
  sum(mul(ry, dy)).backward();

  // Two parts of unequal size (3 and 2 items), each in its own thread.
  TwoThreadSum all_sum;
  Part parts[2];
  const int64_t bounds[3] = {0, 3, 5};
  std::vector<std::thread> threads;
  for (int k = 0; k < 2; ++k)
    threads.emplace_back([&, k] {
      Part& p = parts[k];
      p.x = x.slice(0, bounds[k], bounds[k + 1]).clone().requires_grad_();
      p.weight = w.clone().requires_grad_();
      p.bias = b.clone().requires_grad_();
      p.running_mean = zeros({3}, DType::F64);
      p.running_var = ones({3}, DType::F64);
      p.y = sync_batch_norm(p.x, p.running_mean, p.running_var, p.weight, p.bias,
                            [&](double* v, int64_t n) { all_sum(v, n); });
      sum(mul(p.y, dy.slice(0, bounds[k], bounds[k + 1]))).backward();
    });
  for (std::thread& t : threads) t.join();

  CHECK(max_diff(cat({parts[0].y, parts[1].y}, 0), ry) < 1e-12);
  CHECK(max_diff(cat({parts[0].x.grad(), parts[1].x.grad()}, 0), rx.grad()) < 1e-12);
  // Weight and bias gradients are per part: their sum is the whole batch's.
  CHECK(max_diff(add(parts[0].weight.grad(), parts[1].weight.grad()), rw.grad()) < 1e-12);
  CHECK(max_diff(add(parts[0].bias.grad(), parts[1].bias.grad()), rb.grad()) < 1e-12);
  for (const Part& p : parts) {
    CHECK(max_diff(p.running_mean, rm) < 1e-12);
    CHECK(max_diff(p.running_var, rv) < 1e-12);
  }
}

TEST_CASE("sync_batch_norm with a single process is batch_norm") {
  Generator gen(3);
  const Tensor x = randn({4, 2, 3, 3}, gen);
  Tensor rm1 = zeros({2}), rv1 = ones({2}), rm2 = zeros({2}), rv2 = ones({2});
  const Tensor y1 = batch_norm(x, rm1, rv1, Tensor(), Tensor(), true);
  const Tensor y2 = sync_batch_norm(x, rm2, rv2, Tensor(), Tensor(), [](double*, int64_t) {});
  CHECK(max_diff(y1, y2) < 1e-5);
  CHECK(max_diff(rv1, rv2) < 1e-6);
}
