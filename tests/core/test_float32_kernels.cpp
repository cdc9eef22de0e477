// The gradient checks run in float64; these tests run the float32 kernels (forward and backward,
// including the polynomial exp) and compare them with the float64 results.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/ops.h"
#include "core/random.h"
#include "grad_helpers.h"

using namespace rag6d;
using Inputs = std::vector<Tensor>;

namespace {

// Largest |a - b| relative to the largest |b| (1 when b is all zeros).
double relative_diff(const Tensor& a, const Tensor& b) {
  REQUIRE(a.shape() == b.shape());
  const std::vector<double> x = a.to_doubles(), y = b.to_doubles();
  double diff = 0, scale = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    diff = std::max(diff, std::abs(x[i] - y[i]));
    scale = std::max(scale, std::abs(y[i]));
  }
  return diff / (scale > 0 ? scale : 1);
}

// Runs f on float64 and float32 copies of the inputs, back-propagates the same random output
// gradient and checks output and every input gradient agree to `tolerance` (relative).
void check_float32_matches_float64(const std::function<Tensor(const Inputs&)>& f, const Inputs& inputs,
                                   double tolerance = 2e-5) {
  Inputs x64, x32;
  for (const Tensor& in : inputs) {
    x64.push_back(in.detach().to(DType::F64).clone().requires_grad_());
    x32.push_back(in.detach().to(DType::F32).clone().requires_grad_());
  }
  const Tensor y64 = f(x64), y32 = f(x32);
  REQUIRE(y32.dtype() == DType::F32);
  CHECK(relative_diff(y32, y64) < tolerance);
  const Tensor g = test::constant(y64.shape(), 77);
  y64.backward(g);
  y32.backward(g.to(DType::F32));
  for (size_t i = 0; i < inputs.size(); ++i) {
    INFO("input " << i);
    CHECK(x32[i].grad().dtype() == DType::F32);
    CHECK(relative_diff(x32[i].grad(), x64[i].grad()) < tolerance);
  }
}

}  // namespace

TEST_CASE("float32 attention forward and backward agree with float64") {
  // Several tiles at the default sizes; q from a (B, L, H, D) layout.
  check_float32_matches_float64(
      [](const Inputs& in) {
        return scaled_dot_product_attention(in[0].permute({0, 2, 1, 3}), in[1], in[2]);
      },
      {test::constant({2, 150, 2, 16}, 1), test::constant({2, 2, 300, 16}, 2), test::constant({2, 2, 300, 16}, 3)});
}

TEST_CASE("float32 normalisation kernels agree with float64") {
  check_float32_matches_float64([](const Inputs& in) { return layer_norm(in[0], in[1], in[2]); },
                                {test::constant({40, 96}, 1), test::constant({96}, 2), test::constant({96}, 3)});
  check_float32_matches_float64([](const Inputs& in) { return group_norm(in[0], 4, in[1], in[2]); },
                                {test::constant({3, 8, 5, 5}, 4), test::constant({8}, 5), test::constant({8}, 6)});
  check_float32_matches_float64(
      [](const Inputs& in) { return batch_norm(in[0], Tensor(), Tensor(), in[1], in[2], true); },
      {test::constant({6, 4, 7}, 7), test::constant({4}, 8), test::constant({4}, 9)});
  // Statistics in one pass (E[x^2] - E[x]^2 in double): exact enough far from zero, and rows longer
  // than the 16 lanes with a remainder.
  const Tensor offset = add(test::constant({30, 389}, 10), 1000.0);
  check_float32_matches_float64([](const Inputs& in) { return layer_norm(in[0], in[1], in[2]); },
                                {offset, test::constant({389}, 11), test::constant({389}, 12)}, 1e-4);
  check_float32_matches_float64(
      [](const Inputs& in) { return group_norm(in[0], 2, in[1], in[2]); },
      {add(test::constant({2, 6, 9, 11}, 13), -500.0), test::constant({6}, 14), test::constant({6}, 15)}, 1e-4);
}

TEST_CASE("float32 cross_entropy and infonce_cross_entropy agree with float64") {
  std::vector<int64_t> target;
  for (int i = 0; i < 64; ++i) target.push_back((i * 37) % 129);
  check_float32_matches_float64([&](const Inputs& in) { return cross_entropy(in[0] * 4.0, target); },
                                {test::constant({64, 129}, 1)});
  check_float32_matches_float64([&](const Inputs& in) { return infonce_cross_entropy(in[0] * 4.0, in[1] * 4.0); },
                                {test::constant({64}, 2), test::constant({64, 129}, 3)});
}

TEST_CASE("float32 GELU (its polynomial erf and exp) forward and backward agree with float64") {
  // 3 x N(0, 1) covers the three ranges of fast_erf (|x / sqrt 2| below 1, up to 4, beyond).
  check_float32_matches_float64([](const Inputs& in) { return gelu(in[0] * 3.0); }, {test::constant({4096}, 11)}, 1e-6);
}
