#include <catch2/catch.hpp>

#include "core/ops.h"
#include "grad_helpers.h"

using namespace rag6d;
using test::leaf;

TEST_CASE("gradcheck: matmul, bmm, linear including transposed and broadcast operands") {
  auto mm = [](const std::vector<Tensor>& in) { return matmul(in[0], in[1]); };
  CHECK_GRADS(mm, {leaf({3, 4}, 1), leaf({4, 5}, 2)});
  CHECK_GRADS(mm, {leaf({2, 3, 4}, 3), leaf({4, 5}, 4)});        // batch x 2-D (folded)
  CHECK_GRADS(mm, {leaf({2, 1, 3, 4}, 5), leaf({3, 4, 2}, 6)});  // broadcast batch dims
  auto transposed = [](const std::vector<Tensor>& in) {
    return matmul(in[0].transpose(-1, -2), in[1].transpose(0, 1));
  };
  CHECK_GRADS(transposed, {leaf({2, 4, 3}, 7), leaf({5, 4}, 8)});
  auto sliced = [](const std::vector<Tensor>& in) { return matmul(in[0].slice(1, 1, 5, 2), in[1]); };
  CHECK_GRADS(sliced, {leaf({3, 6}, 9), leaf({2, 3}, 10)});
  CHECK_GRADS([](const std::vector<Tensor>& in) { return bmm(in[0], in[1]); },
              {leaf({2, 3, 4}, 11), leaf({2, 4, 2}, 12)});
  CHECK_GRADS([](const std::vector<Tensor>& in) { return linear(in[0], in[1], in[2]); },
              {leaf({2, 3, 4}, 13), leaf({5, 4}, 14), leaf({5}, 15)});
  CHECK_GRADS([](const std::vector<Tensor>& in) { return linear(in[0], in[1]); }, {leaf({4}, 16), leaf({2, 4}, 17)});
}

TEST_CASE("matmul values: a large product matches a naive loop") {
  Generator gen(3);
  Tensor a = randn({67, 130}, gen), b = randn({130, 45}, gen);
  Tensor c = matmul(a, b);
  for (int64_t i : {0, 33, 66})
    for (int64_t j : {0, 20, 44}) {
      double s = 0;
      for (int64_t k = 0; k < 130; ++k) s += a.at({i, k}) * b.at({k, j});
      CHECK(c.at({i, j}) == Approx(s).epsilon(1e-4));
    }
}

TEST_CASE("gradcheck: views, cat, stack, split, chunk") {
  CHECK_GRADS(
      [](const std::vector<Tensor>& in) {
        return in[0].permute({2, 0, 1}).reshape({4, 6});
      },
      {leaf({2, 3, 4}, 1)});
  CHECK_GRADS([](const std::vector<Tensor>& in) { return in[0].slice(1, 1, 4, 2).select(0, 1); }, {leaf({2, 5}, 2)});
  CHECK_GRADS([](const std::vector<Tensor>& in) { return in[0].expand({3, 2, 4}); }, {leaf({2, 1}, 3)});
  CHECK_GRADS([](const std::vector<Tensor>& in) { return in[0].unsqueeze(1).squeeze(1).flatten(); }, {leaf({2, 3}, 4)});
  CHECK_GRADS([](const std::vector<Tensor>& in) { return in[0].clone(); }, {leaf({2, 3}, 5)});
  CHECK_GRADS(
      [](const std::vector<Tensor>& in) {
        return cat({in[0], in[1].transpose(0, 1)}, 1);
      },
      {leaf({2, 3}, 6), leaf({4, 2}, 7)});
  CHECK_GRADS(
      [](const std::vector<Tensor>& in) {
        return stack({in[0], in[1]}, 1);
      },
      {leaf({2, 3}, 8), leaf({2, 3}, 9)});
  CHECK_GRADS(
      [](const std::vector<Tensor>& in) {
        auto parts = split(in[0], {1, 3}, 1);
        return mul(parts[0], sum(parts[1], {1}, true));
      },
      {leaf({2, 4}, 10)});
  CHECK_GRADS(
      [](const std::vector<Tensor>& in) {
        auto parts = chunk(in[0], 2, 0);
        return sub(parts[0], parts[1]);
      },
      {leaf({4, 3}, 11)});
}

TEST_CASE("linear with a bias (one fused GEMM) equals matmul + add, forward and backward") {
  Generator gen(21);
  for (const Shape& shape : {Shape{7}, Shape{3, 7}, Shape{2, 5, 7}}) {
    Tensor x = randn(shape, gen).requires_grad_(true), w = randn({6, 7}, gen).requires_grad_(true);
    Tensor b = randn({6}, gen).requires_grad_(true);
    Tensor x2 = x.detach().requires_grad_(true), w2 = w.detach().requires_grad_(true),
           b2 = b.detach().requires_grad_(true);
    Tensor fused = linear(x, w, b);
    Tensor reference = add(matmul(x2.dim() == 1 ? x2.unsqueeze(0) : x2, w2.transpose(0, 1)), b2);
    if (x.dim() == 1) reference = reference.squeeze(0);
    REQUIRE(fused.shape() == reference.shape());
    CHECK(test::max_diff(fused, reference) < 1e-5);
    sum(mul(fused, fused)).backward();
    sum(mul(reference, reference)).backward();
    CHECK(test::max_diff(x.grad(), x2.grad()) < 1e-4);
    CHECK(test::max_diff(w.grad(), w2.grad()) < 1e-4);
    CHECK(test::max_diff(b.grad(), b2.grad()) < 1e-4);
  }
}
