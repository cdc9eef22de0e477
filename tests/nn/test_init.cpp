// Initialisation as PyTorch / the reference implementations, and Dropout's two modes.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>

#include "core/ops.h"
#include "nn/activation.h"
#include "nn/attention.h"
#include "nn/conv.h"
#include "nn/linear.h"
#include "nn/resnet.h"
#include "nn/siren.h"

using namespace rag6d;
using namespace rag6d::nn;

namespace {
double max_abs(const Tensor& t) {
  double m = 0;
  for (double v : t.to_doubles()) m = std::max(m, std::abs(v));
  return m;
}
double stddev(const Tensor& t) {
  const std::vector<double> v = t.to_doubles();
  double s = 0, s2 = 0;
  for (double e : v) s += e, s2 += e * e;
  return std::sqrt(s2 / v.size() - (s / v.size()) * (s / v.size()));
}
}  // namespace

TEST_CASE("init: Linear and Conv use kaiming_uniform(a = sqrt(5)), i.e. U(+-1/sqrt(fan_in)), for weight and bias") {
  Linear linear(64, 200);
  CHECK(max_abs(linear.weight) <= 1 / 8.0);
  CHECK(max_abs(linear.weight) > 0.95 / 8.0);
  CHECK(max_abs(linear.bias) <= 1 / 8.0);
  Conv2d conv(ConvOptions::of(8, 16, 3, 1, 1, 2));  // fan_in = 8 / 2 * 9 = 36
  CHECK(max_abs(conv.weight) <= 1 / 6.0);
  CHECK(max_abs(conv.weight) > 0.9 / 6.0);
  ConvOptions t = ConvOptions::of(4, 32, 2, 2);
  ConvTranspose2d transposed(t);  // weight (4, 32, 2, 2): PyTorch's fan_in is 32 * 4 = 128
  CHECK(max_abs(transposed.weight) <= 1 / std::sqrt(128.0));
}

TEST_CASE("init: MultiheadAttention xavier in_proj, zero biases, ResNet kaiming-normal fan_out") {
  MultiheadAttention mha({16, 4});
  CHECK(max_abs(mha.in_proj_weight) <= std::sqrt(6.0 / (16 + 48)));
  CHECK(max_abs(mha.in_proj_bias) == 0);
  CHECK(max_abs(mha.out_proj->bias) == 0);
  ResNet resnet({18, 1, 64, 1});
  CHECK(stddev(resnet.conv1->weight) == Approx(std::sqrt(2.0 / (64 * 49))).epsilon(0.05));
}

TEST_CASE("init: Siren first layer U(+-1/in), later layers and the final linear U(+-sqrt(6/in)/omega_0)") {
  Siren siren({3, 256, 128, 3, 30.0});
  auto weight = [&](size_t i) { return siren.net->operator[](i).named_parameters()[0].second; };
  CHECK(max_abs(weight(0)) <= 1 / 3.0);
  CHECK(max_abs(weight(0)) > 0.3);
  const double later = std::sqrt(6.0 / 256) / 30;
  for (size_t i : {1, 2, 3}) {
    CHECK(max_abs(weight(i)) <= later);
    CHECK(max_abs(weight(i)) > 0.95 * later);
  }
  CHECK(siren.net->size() == 4);  // 3 sine layers + the final linear
  CHECK(siren.named_parameters()[0].first == "net.0.linear.weight");
  CHECK(siren.named_parameters()[6].first == "net.3.weight");
}

TEST_CASE("Dropout: inverted dropout in training mode, identity in eval mode") {
  Dropout drop(0.25);
  const Tensor x = ones({4000});
  const std::vector<float> y = drop.forward(x).to_floats();
  const auto zeros_count = std::count(y.begin(), y.end(), 0.0f);
  CHECK(zeros_count > 800);
  CHECK(zeros_count < 1200);
  CHECK(std::all_of(y.begin(), y.end(), [](float v) { return v == 0.0f || std::abs(v - 1 / 0.75f) < 1e-6f; }));
  drop.eval();
  CHECK(drop.forward(x).to_floats() == x.to_floats());
}
