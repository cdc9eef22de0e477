// Benchmarks of the fused nn kernels on the shapes of bench/cases.json: attention (self-attention
// over the knowledge base, cross-attention), layer norm and the InfoNCE loss. Prints the median
// time of the forward pass and of forward + backward, and GFLOP/s for attention.
//
//   build/bench/bench_ops_nn [cases.json] [case names...]
// cases.json defaults to ../shared/bench/cases.json (relative to the working directory).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/random.h"

using namespace rag6d;

namespace {

constexpr int kRepeats = 5;

struct Timing {
  double median = 0, min = 0;  // wall seconds; on a shared machine the minimum shows the unloaded speed
  double cpu = 0;              // median CPU seconds of all threads: the work done, whatever the load
};

double cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec + 1e-9 * t.tv_nsec;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Timing time_runs(const std::function<void()>& run) {
  run();  // warm-up: first-touch page faults, thread pool start
  std::vector<double> wall, cpu;
  for (int i = 0; i < kRepeats; ++i) {
    const double cpu_start = cpu_seconds();
    const auto start = std::chrono::steady_clock::now();
    run();
    wall.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    cpu.push_back(cpu_seconds() - cpu_start);
  }
  return {median(wall), *std::min_element(wall.begin(), wall.end()), median(cpu)};
}

void print_timing(const char* what, Timing t, double flops) {
  std::printf("  %s %8.2f ms (min %8.2f, cpu %8.2f)", what, t.median * 1e3, t.min * 1e3, t.cpu * 1e3);
  if (flops > 0) std::printf(" %5.1f GFLOP/s", flops / t.median * 1e-9);
}

Shape shape_of(const nlohmann::json& j) { return j.get<Shape>(); }

Tensor random_leaf(const Shape& shape, uint64_t seed) {
  Generator gen(seed);
  Tensor t = randn(shape, gen);
  t.requires_grad_();
  return t;
}

// Forward under no-grad, and forward + backward with a random output gradient.
void report(const std::string& name, const std::function<Tensor()>& forward, double forward_flops,
            double backward_flops, std::vector<Tensor> leaves) {
  Timing fwd;
  {
    NoGradGuard no_grad;
    fwd = time_runs([&] { forward(); });
  }
  Tensor grad;
  const Timing both = time_runs([&] {
    for (Tensor& leaf : leaves) leaf.zero_grad();
    const Tensor out = forward();
    if (!grad.defined()) {
      Generator gen(99);
      grad = randn(out.shape(), gen, out.dtype());
    }
    out.backward(grad);
  });
  std::printf("%-14s", name.c_str());
  print_timing("forward", fwd, forward_flops);
  print_timing("fwd+bwd", both, forward_flops + backward_flops);
  std::printf("\n");
}

void bench_attention(const nlohmann::json& c) {
  const Shape qs = shape_of(c["q"]), ks = shape_of(c["k"]);
  Tensor q = random_leaf(qs, 1), k = random_leaf(ks, 2), v = random_leaf(ks, 3);
  // Forward: Q K^T and P V, 2 Lq Lk D multiply-adds each. Backward recomputes Q K^T and adds
  // dV, dP, dQ and dK: five products in all.
  const double product = 2.0 * qs[0] * qs[1] * qs[2] * ks[2] * qs[3];
  report(c["name"], [&] { return scaled_dot_product_attention(q, k, v); }, 2 * product, 5 * product, {q, k, v});
}

void bench_layernorm(const nlohmann::json& c) {
  const Shape xs = shape_of(c["x"]);
  Tensor x = random_leaf(xs, 1), w = random_leaf({xs.back()}, 2), b = random_leaf({xs.back()}, 3);
  report(c["name"], [&] { return layer_norm(x, w, b); }, 0, 0, {x, w, b});
}

// InfoNCE over (batch, queries) against (batch, keys): logits = q k^T, cross-entropy with the
// positive of query i at key i. Timed as a whole and for the fused cross-entropy alone.
void bench_infonce(const nlohmann::json& c) {
  const Shape qs = shape_of(c["q"]), ks = shape_of(c["k"]);
  Tensor q = random_leaf(qs, 1), k = random_leaf(ks, 2);
  std::vector<int64_t> target;
  for (int64_t b = 0; b < qs[0]; ++b)
    for (int64_t i = 0; i < qs[1]; ++i) target.push_back(i);
  report(c["name"],
         [&] {
           return cross_entropy(matmul(q, k.transpose(1, 2)).reshape({-1, ks[1]}), target);
         },
         0, 0, {q, k});
  Tensor logits;
  {
    NoGradGuard no_grad;
    logits = matmul(q, k.transpose(1, 2)).reshape({-1, ks[1]}).detach();
  }
  logits.requires_grad_();
  report(std::string(c["name"]) + "_ce", [&] { return cross_entropy(logits, target); }, 0, 0, {logits});
}

}  // namespace

int main(int argc, char** argv) {
  const std::string path = argc > 1 ? argv[1] : "../shared/bench/cases.json";
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "bench_ops_nn: cannot open %s (pass the path of cases.json)\n", path.c_str());
    return 1;
  }
  const nlohmann::json cases = nlohmann::json::parse(in);
  const std::set<std::string> wanted(argv + std::min(argc, 2), argv + argc);
  std::printf(
      "bench_ops_nn: %d threads, float32, %d runs: median wall (min wall, median CPU of all threads);"
      " GFLOP/s from the median wall\n",
      num_threads(), kRepeats);
  for (const auto& c : cases) {
    const std::string name = c["name"], op = c["op"];
    if (!wanted.empty() && !wanted.count(name)) continue;
    if (op == "attention")
      bench_attention(c);
    else if (op == "layernorm")
      bench_layernorm(c);
    else if (op == "infonce")
      bench_infonce(c);
  }
  return 0;
}
