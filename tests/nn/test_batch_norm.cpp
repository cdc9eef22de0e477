// BatchNorm semantics: batch statistics and running-stat updates in training, running stats in eval.
#include <catch2/catch.hpp>
#include <cmath>

#include "core/ops.h"
#include "core/random.h"
#include "nn/norm.h"

using namespace rag6d;
using namespace rag6d::nn;

TEST_CASE("BatchNorm2d: training normalises by the batch and updates running stats with momentum 0.1") {
  BatchNorm2d bn(2);
  Generator gen(3);
  const Tensor x = add(mul(randn({4, 2, 3, 3}, gen), 2.0), 5.0);
  const Tensor y = bn.forward(x);
  for (int64_t c = 0; c < 2; ++c) {
    const std::vector<double> xc = x.select(1, c).to_doubles(), yc = y.select(1, c).to_doubles();
    double m = 0, v = 0, ym = 0, yv = 0;
    for (double e : xc) m += e / xc.size();
    for (double e : xc) v += (e - m) * (e - m);
    for (double e : yc) ym += e / yc.size();
    for (double e : yc) yv += e * e / yc.size();
    CHECK(ym == Approx(0).margin(1e-5));
    CHECK(yv == Approx(1).epsilon(1e-3));  // biased batch variance (eps 1e-5)
    CHECK(bn.running_mean.at({c}) == Approx(0.1 * m).epsilon(1e-5));
    CHECK(bn.running_var.at({c}) == Approx(0.9 + 0.1 * v / (xc.size() - 1)).epsilon(1e-5));  // unbiased
  }
  CHECK(bn.num_batches_tracked.item() == 1);
}

TEST_CASE("BatchNorm1d: eval mode uses the running statistics and leaves them unchanged") {
  BatchNorm1d bn(2);
  bn.running_mean.copy_(from_vector({1.0f, -2.0f}, {2}));
  bn.running_var.copy_(from_vector({4.0f, 0.25f}, {2}));
  bn.weight.copy_(from_vector({2.0f, 1.0f}, {2}));
  bn.bias.copy_(from_vector({0.5f, 0.0f}, {2}));
  bn.eval();
  const Tensor y = bn.forward(from_vector({3.0f, -1.0f, 1.0f, -2.0f}, {2, 2}));
  CHECK(y.at({0, 0}) == Approx(2.0 * (3 - 1) / std::sqrt(4 + 1e-5) + 0.5));
  CHECK(y.at({0, 1}) == Approx((-1 + 2) / std::sqrt(0.25 + 1e-5)));
  CHECK(y.at({1, 0}) == Approx(0.5));
  CHECK(bn.running_mean.at({0}) == 1.0);
  CHECK(bn.num_batches_tracked.item() == 0);
  CHECK_THROWS_WITH(bn.forward(zeros({2, 3})), Catch::Contains("expected 2 features"));
}
