// Times the convolution and upsampling cases of a benchmark case file (the shared cases.json):
// forward and forward + backward (gradients for input, weight and bias), medians over repeats of
// wall time and of process CPU time. GFLOP/s per core (flops / CPU seconds) stay meaningful on a
// shared machine; they are shown next to those of a plain GEMM doing the same multiply-adds.
//
//   bench_ops_conv CASES.json [--repeat N] [--threads T] [--only NAME]
#include <algorithm>
#include <chrono>
#include <ctime>
#include <cstdio>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>
#include <vector>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/parallel.h"
#include "core/random.h"

using namespace rag6d;
using json = nlohmann::json;

namespace {

struct Timing {
  double wall_ms = 0, cpu_ms = 0;  // medians
};

double cpu_now_ms() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

Timing measure(int repeat, const std::function<void()>& run) {
  run();  // warm-up: page faults, buffer allocation
  std::vector<double> wall, cpu;
  for (int i = 0; i < repeat; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    const double c0 = cpu_now_ms();
    run();
    cpu.push_back(cpu_now_ms() - c0);
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  return {median(wall), median(cpu)};
}

Shape shape_of(const json& j) { return j.get<Shape>(); }

double gflops(double flops, double ms) { return flops / (ms * 1e6); }

struct Result {
  Timing forward, backward;
  double flops = 0, gemm_gflops_per_core = 0;
};

// Forward, and forward + backward with every operand requiring grad.
Result time_op(int repeat, const std::vector<Tensor>& leaves, const std::function<Tensor()>& forward) {
  Result r;
  {
    NoGradGuard no_grad;
    r.forward = measure(repeat, [&] { forward(); });
  }
  Tensor seed;
  r.backward = measure(repeat, [&] {
    for (const Tensor& t : leaves) Tensor(t).zero_grad();
    Tensor y = forward();
    if (!seed.defined()) seed = ones(y.shape());
    y.backward(seed);
  });
  return r;
}

// The GEMM a convolution amounts to: groups x (O/g, K) x (K, N * OH * OW), as one batched matmul.
double gemm_gflops_per_core(int repeat, int64_t groups, int64_t m, int64_t k, int64_t n) {
  Generator gen(2);
  const Tensor a = randn({groups, m, k}, gen), b = randn({groups, k, n}, gen);
  return gflops(2.0 * groups * m * k * n, measure(repeat, [&] { matmul(a, b); }).cpu_ms);
}

Result conv_case(const json& c, int repeat) {
  Generator gen(1);
  const bool is_1d = c["op"] == "conv1d";
  const Shape xs = shape_of(c["x"]), ws = shape_of(c["w"]);
  const int stride = c.value("stride", 1), pad = c.value("pad", 0), groups = c.value("groups", 1);
  Tensor x = randn(xs, gen).requires_grad_(), w = randn(ws, gen).requires_grad_(), b = randn({ws[0]}, gen).requires_grad_();
  auto forward = [&] {
    return is_1d ? conv1d(x, w, b, stride, pad, 1, groups)
                 : conv2d(x, w, b, Conv2dOptions::square(stride, pad, 1, groups));
  };
  Shape ys;
  {
    NoGradGuard no_grad;
    ys = forward().shape();
  }
  const int64_t out_pixels = shape_numel(Shape(ys.begin() + 2, ys.end()));
  const int64_t patch = shape_numel(Shape(ws.begin() + 1, ws.end()));
  Result r = time_op(repeat, {x, w, b}, forward);
  r.flops = 2.0 * xs[0] * ws[0] * out_pixels * patch;
  r.gemm_gflops_per_core = gemm_gflops_per_core(repeat, groups, ws[0] / groups, patch, xs[0] * out_pixels);
  return r;
}

Result upsample_case(const json& c, int repeat) {
  Generator gen(1);
  const Shape xs = shape_of(c["x"]);
  const bool align = c.value("align_corners", false);
  Tensor x = randn(xs, gen).requires_grad_();
  return time_op(repeat, {x}, [&] { return interpolate_bilinear(x, int(2 * xs[2]), int(2 * xs[3]), align); });
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s CASES.json [--repeat N] [--threads T] [--only NAME]\n", argv[0]);
    return 2;
  }
  int repeat = 7;
  std::string only;
  for (int i = 2; i + 1 < argc; i += 2) {
    const std::string flag = argv[i];
    if (flag == "--repeat") repeat = std::max(1, std::atoi(argv[i + 1]));
    else if (flag == "--threads") set_num_threads(std::atoi(argv[i + 1]));
    else if (flag == "--only") only = argv[i + 1];
    else {
      std::fprintf(stderr, "unknown flag %s\n", flag.c_str());
      return 2;
    }
  }
  std::ifstream in(argv[1]);
  if (!in) {
    std::fprintf(stderr, "cannot open %s\n", argv[1]);
    return 1;
  }
  const json cases = json::parse(in);
  std::printf("threads %d, median of %d\n", num_threads(), repeat);
  std::printf("%-16s %18s %18s %28s\n", "", "forward ms", "forward+backward ms", "GFLOP/s per core (CPU time)");
  std::printf("%-16s %9s %8s %9s %8s %9s %9s %8s\n", "case", "wall", "cpu", "wall", "cpu", "fwd", "fwd+bwd", "GEMM");
  for (const json& c : cases) {
    const std::string op = c["op"];
    if (!only.empty() && c["name"] != only) continue;
    if (op == "conv2d" || op == "conv1d") {
      const Result r = conv_case(c, repeat);
      // The backward computes two products of the forward's size (input and weight gradients).
      std::printf("%-16s %9.1f %8.1f %9.1f %8.1f %9.1f %9.1f %8.1f\n", c["name"].get<std::string>().c_str(),
                  r.forward.wall_ms, r.forward.cpu_ms, r.backward.wall_ms, r.backward.cpu_ms,
                  gflops(r.flops, r.forward.cpu_ms), gflops(3 * r.flops, r.backward.cpu_ms), r.gemm_gflops_per_core);
    } else if (op == "upsample_bilinear") {
      const Result r = upsample_case(c, repeat);
      std::printf("%-16s %9.1f %8.1f %9.1f %8.1f\n", c["name"].get<std::string>().c_str(), r.forward.wall_ms,
                  r.forward.cpu_ms, r.backward.wall_ms, r.backward.cpu_ms);
    }
  }
  return 0;
}
