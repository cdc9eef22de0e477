#include <catch2/catch.hpp>

#include "core/ops.h"
#include "grad_helpers.h"

using namespace rag6d;
using test::leaf;

namespace {
using Fn = std::function<Tensor(const Tensor&)>;
void check_unary(const char* name, const Fn& f, double lo = 0, double hi = 0) {
  INFO(name);
  CHECK_GRADS([&](const std::vector<Tensor>& in) { return f(in[0]); }, {leaf({3, 4}, 11, lo, hi)});
  // Non-contiguous input: a transposed view.
  CHECK_GRADS([&](const std::vector<Tensor>& in) { return f(in[0].transpose(0, 1)); }, {leaf({4, 3}, 12, lo, hi)});
}
}  // namespace

TEST_CASE("gradcheck: unary elementwise ops") {
  check_unary("neg", [](const Tensor& x) { return neg(x); });
  check_unary("exp", [](const Tensor& x) { return exp(x); });
  check_unary(
      "log", [](const Tensor& x) { return log(x); }, 0.5, 2.0);
  check_unary(
      "sqrt", [](const Tensor& x) { return sqrt(x); }, 0.5, 2.0);
  check_unary(
      "abs", [](const Tensor& x) { return abs(x); }, 0.1, 1.0);
  check_unary(
      "abs (negative side)", [](const Tensor& x) { return abs(x); }, -1.0, -0.1);
  check_unary("sin", [](const Tensor& x) { return sin(x); });
  check_unary("cos", [](const Tensor& x) { return cos(x); });
  check_unary("tanh", [](const Tensor& x) { return tanh(x); });
  check_unary("sigmoid", [](const Tensor& x) { return sigmoid(x); });
  check_unary("relu", [](const Tensor& x) { return relu(x); });
  check_unary("gelu", [](const Tensor& x) { return gelu(x); });
  check_unary("softplus", [](const Tensor& x) { return softplus(x, 2.0, 20.0); });
  check_unary(
      "softplus above threshold", [](const Tensor& x) { return softplus(x, 1.0, 0.5); }, 1.0, 2.0);
  check_unary("clamp", [](const Tensor& x) { return clamp(x, -0.5, 0.5); });
  check_unary(
      "pow scalar", [](const Tensor& x) { return pow(x, 2.5); }, 0.5, 2.0);
  check_unary("add scalar", [](const Tensor& x) { return add(x, 3.0); });
  check_unary("mul scalar", [](const Tensor& x) { return mul(x, -1.5); });
}

TEST_CASE("gradcheck: binary elementwise ops with broadcasting") {
  using Fn2 = std::function<Tensor(const Tensor&, const Tensor&)>;
  const std::vector<std::pair<const char*, Fn2>> ops = {
      {"add", [](const Tensor& a, const Tensor& b) { return add(a, b); }},
      {"sub", [](const Tensor& a, const Tensor& b) { return sub(a, b); }},
      {"mul", [](const Tensor& a, const Tensor& b) { return mul(a, b); }},
      {"div", [](const Tensor& a, const Tensor& b) { return div(a, b); }},
      {"pow", [](const Tensor& a, const Tensor& b) { return pow(a, b); }},
      {"maximum", [](const Tensor& a, const Tensor& b) { return maximum(a, b); }},
  };
  for (const auto& [name, op] : ops) {
    INFO(name);
    const auto& f = op;  // C++17 lambdas cannot capture a structured binding (clang refuses)
    auto fn = [&](const std::vector<Tensor>& in) { return f(in[0], in[1]); };
    CHECK_GRADS(fn, {leaf({2, 3}, 1, 0.5, 2), leaf({2, 3}, 2, 0.5, 2)});
    CHECK_GRADS(fn, {leaf({2, 1, 4}, 3, 0.5, 2), leaf({3, 1}, 4, 0.5, 2)});  // both broadcast
    CHECK_GRADS(fn, {leaf({4}, 5, 0.5, 2), leaf({3, 4}, 6, 0.5, 2)});        // leading dims
    auto permuted = [&](const std::vector<Tensor>& in) { return f(in[0].permute({1, 0}), in[1]); };
    CHECK_GRADS(permuted, {leaf({3, 2}, 7, 0.5, 2), leaf({2, 3}, 8, 0.5, 2)});
  }
}

TEST_CASE("elementwise values") {
  Tensor x = from_vector({-1.0f, 0.0f, 2.0f}, {3});
  CHECK(relu(x).to_floats() == std::vector<float>{0, 0, 2});
  CHECK(gelu(x).at({2}) == Approx(1.9544997).epsilon(1e-6));  // 2 * Phi(2)
  CHECK(sigmoid(x).at({1}) == Approx(0.5));
  CHECK(softplus(from_vector({30.0f}, {1})).item() == Approx(30));  // above the threshold: identity
  CHECK(add(x, from_vector({1.0f}, {1})).to_floats() == std::vector<float>{0, 1, 3});
}
