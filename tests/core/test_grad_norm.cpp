#include <catch2/catch.hpp>
#include <cmath>

#include "core/ops.h"
#include "grad_helpers.h"

using namespace rag6d;
using Catch::Contains;
using test::constant;
using test::leaf;
using test::max_diff;
using Inputs = std::vector<Tensor>;

namespace {

// Layer norm written with the composite ops, as the reference.
Tensor naive_layer_norm(const Tensor& x, const Tensor& w, const Tensor& b, double eps) {
  const Tensor centred = x - mean(x, {-1}, true);
  const Tensor var = mean(centred * centred, {-1}, true);
  return centred / sqrt(var + eps) * w + b;
}

}  // namespace

TEST_CASE("gradcheck: layer_norm with and without affine, non-contiguous input") {
  CHECK_GRADS([](const Inputs& in) { return layer_norm(in[0], in[1], in[2]); },
              {leaf({3, 5}, 1), leaf({5}, 2), leaf({5}, 3)});
  CHECK_GRADS([](const Inputs& in) { return layer_norm(in[0], Tensor(), Tensor()); }, {leaf({2, 3, 4}, 4)});
  CHECK_GRADS(
      [](const Inputs& in) {
        return layer_norm(in[0].permute({1, 0, 2}), in[1], Tensor(), 1e-3);
      },
      {leaf({3, 2, 4}, 5), leaf({4}, 6)});
}

TEST_CASE("gradcheck: group_norm over groups, spatial sizes and affine options") {
  for (int groups : {1, 2, 6}) {
    INFO("groups " << groups);
    CHECK_GRADS([&](const Inputs& in) { return group_norm(in[0], groups, in[1], in[2]); },
                {leaf({2, 6, 3, 2}, 1), leaf({6}, 2), leaf({6}, 3)});
  }
  CHECK_GRADS([](const Inputs& in) { return group_norm(in[0].transpose(2, 3), 2, Tensor(), Tensor()); },
              {leaf({2, 4, 3, 2}, 4)});
  CHECK_GRADS([](const Inputs& in) { return group_norm(in[0], 3, in[1], Tensor()); }, {leaf({3, 6}, 5), leaf({6}, 6)});
}

TEST_CASE("gradcheck: batch_norm in training and eval mode") {
  for (bool training : {true, false}) {
    INFO("training " << training);
    Tensor rm = constant({3}, 7), rv = (constant({3}, 8) * constant({3}, 8) + 0.5).detach();
    CHECK_GRADS([&](const Inputs& in) { return batch_norm(in[0], rm, rv, in[1], in[2], training); },
                {leaf({4, 3, 2}, 1), leaf({3}, 2), leaf({3}, 3)});
    CHECK_GRADS(
        [&](const Inputs& in) { return batch_norm(in[0].transpose(0, 2), rm, rv, Tensor(), Tensor(), training); },
        {leaf({2, 3, 5}, 4)});
  }
  // Training without running buffers (track_running_stats = false), 2-D input.
  CHECK_GRADS([](const Inputs& in) { return batch_norm(in[0], Tensor(), Tensor(), in[1], Tensor(), true); },
              {leaf({6, 3}, 5), leaf({3}, 6)});
}

TEST_CASE("layer_norm and group_norm values match the composite reference") {
  const Tensor x = constant({4, 7}, 1) * 3 + 2, w = constant({7}, 2), b = constant({7}, 3);
  CHECK(max_diff(layer_norm(x, w, b), naive_layer_norm(x, w, b, 1e-5)) < 1e-12);
  // float32 agrees with float64.
  CHECK(max_diff(layer_norm(x.to(DType::F32), w.to(DType::F32), b.to(DType::F32)).to(DType::F64), layer_norm(x, w, b)) <
        1e-5);
  // Group norm without affine is layer norm over each group's values.
  const Tensor g = constant({2, 6, 3}, 4);
  CHECK(max_diff(group_norm(g, 3, Tensor(), Tensor()),
                 layer_norm(g.reshape({2, 3, 6}), Tensor(), Tensor()).reshape({2, 6, 3})) < 1e-12);
}

TEST_CASE("batch_norm statistics and running-buffer update follow PyTorch") {
  // Channel 0 holds 1, 2, 3, 4 and channel 1 holds 0, 0, 2, 2 over (N = 2, L = 2).
  const Tensor x = from_vector({1, 2, 0, 0, 3, 4, 2, 2}, {2, 2, 2}, DType::F64);
  Tensor rm = from_vector({1, -1}, {2}, DType::F64), rv = from_vector({2, 3}, {2}, DType::F64);
  const Tensor y = batch_norm(x, rm, rv, Tensor(), Tensor(), /*training=*/true, /*momentum=*/0.25, /*eps=*/0);
  // Biased variances 1.25 and 1 normalise; the unbiased ones 5/3 and 4/3 enter the running average.
  CHECK(y.at({0, 0, 0}) == Approx((1 - 2.5) / std::sqrt(1.25)));
  CHECK(y.at({1, 1, 1}) == Approx(1.0));
  CHECK(rm.at({0}) == Approx(0.75 * 1 + 0.25 * 2.5));
  CHECK(rm.at({1}) == Approx(0.75 * -1 + 0.25 * 1));
  CHECK(rv.at({0}) == Approx(0.75 * 2 + 0.25 * 5.0 / 3));
  CHECK(rv.at({1}) == Approx(0.75 * 3 + 0.25 * 4.0 / 3));
  // Eval mode uses the running statistics and leaves them alone.
  const Tensor w = from_vector({2, 1}, {2}, DType::F64), b = from_vector({0, 1}, {2}, DType::F64);
  const double rm0 = rm.at({0}), rv0 = rv.at({0});
  const Tensor e = batch_norm(x, rm, rv, w, b, /*training=*/false, 0.25, 1e-5);
  CHECK(e.at({0, 0, 1}) == Approx((2 - rm0) / std::sqrt(rv0 + 1e-5) * 2));
  CHECK(rm.at({0}) == rm0);
  // Running buffers are updated in place: a tensor saved for backward elsewhere notices.
  Tensor saved_user = leaf({2}, 9);
  Tensor out = mul(saved_user, rm);
  batch_norm(x, rm, rv, Tensor(), Tensor(), true);
  REQUIRE_THROWS_WITH(sum(out).backward(), Contains("modified in place"));
}

TEST_CASE("normalisation ops reject bad arguments naming the shapes") {
  const Tensor x = zeros({2, 6, 3});
  REQUIRE_THROWS_WITH(layer_norm(x, zeros({6}), Tensor()),
                      Contains("layer_norm") && Contains("[6]") && Contains("[2, 6, 3]"));
  REQUIRE_THROWS_WITH(group_norm(x, 4, Tensor(), Tensor()), Contains("not divisible into 4 groups"));
  REQUIRE_THROWS_WITH(group_norm(zeros({6}), 1, Tensor(), Tensor()), Contains("expected input (N, C, ...)"));
  REQUIRE_THROWS_WITH(batch_norm(x, Tensor(), Tensor(), Tensor(), Tensor(), false), Contains("eval mode needs"));
  REQUIRE_THROWS_WITH(batch_norm(zeros({1, 6}), Tensor(), Tensor(), Tensor(), Tensor(), true),
                      Contains("more than one value per channel"));
  REQUIRE_THROWS_WITH(batch_norm(x, zeros({3}), zeros({6}), Tensor(), Tensor(), true), Contains("running_mean"));
  REQUIRE_THROWS_WITH(layer_norm(zeros({2, 3}), zeros({3}, DType::F64), Tensor()), Contains("dtypes differ"));
}
