#include <catch2/catch.hpp>

#include "core/ops.h"
#include "grad_helpers.h"

using namespace rag6d;
using test::leaf;

TEST_CASE("gradcheck: sum, mean, amax, logsumexp over dims") {
  for (bool keepdim : {false, true}) {
    INFO("keepdim " << keepdim);
    CHECK_GRADS([&](const std::vector<Tensor>& in) { return sum(in[0], {1}, keepdim); }, {leaf({2, 3, 4}, 1)});
    CHECK_GRADS([&](const std::vector<Tensor>& in) { return sum(in[0], {0, 2}, keepdim); }, {leaf({2, 3, 4}, 2)});
    CHECK_GRADS([&](const std::vector<Tensor>& in) { return sum(in[0], {0, 1}, keepdim); }, {leaf({2, 3, 4}, 8)});
    CHECK_GRADS([&](const std::vector<Tensor>& in) { return mean(in[0], {-1}, keepdim); }, {leaf({2, 3, 4}, 3)});
    CHECK_GRADS([&](const std::vector<Tensor>& in) { return amax(in[0], {1}, keepdim); }, {leaf({2, 5, 3}, 4)});
    CHECK_GRADS([&](const std::vector<Tensor>& in) { return logsumexp(in[0], {1, 2}, keepdim); }, {leaf({2, 3, 4}, 5)});
  }
  CHECK_GRADS([](const std::vector<Tensor>& in) { return sum(in[0]); }, {leaf({3, 4}, 6)});
  CHECK_GRADS([](const std::vector<Tensor>& in) { return mean(in[0].permute({1, 0}), {0}); }, {leaf({3, 4}, 7)});
}

TEST_CASE("sum over the leading dims of a contiguous input (summed in place) equals the transposed reduction") {
  Generator gen(9);
  const Tensor x = randn({70, 3, 33}, gen);  // float32, 3 x 33 columns over 70 rows
  const Tensor in_place = sum(x, {0});
  const Tensor moved = sum(x.permute({1, 2, 0}), {2});  // not contiguous: reduced as rows
  CHECK(in_place.shape() == Shape{3, 33});
  CHECK(test::max_diff(in_place, moved) < 1e-4);
  CHECK(test::max_diff(sum(x, {0, 1}), sum(x.permute({2, 0, 1}), {1, 2})) < 1e-4);
}

TEST_CASE("gradcheck: softmax and log_softmax") {
  for (int64_t dim : {0, 1, -1}) {
    INFO("dim " << dim);
    CHECK_GRADS([&](const std::vector<Tensor>& in) { return softmax(in[0], dim); }, {leaf({3, 4, 2}, 1)});
    CHECK_GRADS([&](const std::vector<Tensor>& in) { return log_softmax(in[0], dim); }, {leaf({3, 4, 2}, 2)});
  }
}

TEST_CASE("reduction values, ties and stability") {
  Tensor x = from_vector({1.0f, 5.0f, 5.0f, 2.0f}, {2, 2});
  CHECK(sum(x, {0}).to_floats() == std::vector<float>{6, 7});
  CHECK(amax(x, {1}).to_floats() == std::vector<float>{5, 5});
  CHECK(mean(x).item() == Approx(3.25));
  // Ties share the gradient of amax.
  Tensor t = from_vector({3.0f, 3.0f, 1.0f}, {3});
  t.requires_grad_();
  amax(t).backward();
  CHECK(t.grad().to_floats() == std::vector<float>{0.5f, 0.5f, 0});
  // logsumexp does not overflow on large inputs.
  Tensor big = from_vector({1000.0f, 1000.0f}, {2});
  CHECK(logsumexp(big, {0}).item() == Approx(1000 + std::log(2.0)));
  CHECK(softmax(big, 0).to_floats() == std::vector<float>{0.5f, 0.5f});
}
