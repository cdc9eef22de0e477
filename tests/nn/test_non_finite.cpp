#include <catch2/catch.hpp>

#include <limits>

#include "core/ops.h"
#include "nn/linear.h"
#include "nn/non_finite.h"

using namespace rag6d;

TEST_CASE("the first non-finite gradient and parameter are named in named_parameters order") {
  nn::Linear layer(3, 2);
  CHECK(nn::first_non_finite_gradient(layer).empty());  // no gradients yet
  CHECK(nn::first_non_finite_parameter(layer).empty());
  layer.weight.set_grad(zeros({2, 3}));
  std::vector<float> bias_grad = {0.5f, std::numeric_limits<float>::quiet_NaN()};
  layer.bias.set_grad(from_vector(bias_grad, {2}));
  CHECK(nn::first_non_finite_gradient(layer) == "bias");
  layer.weight.set_grad(full({2, 3}, std::numeric_limits<double>::infinity()));
  CHECK(nn::first_non_finite_gradient(layer) == "weight");

  layer.bias.data<float>()[1] = -std::numeric_limits<float>::infinity();
  CHECK(nn::first_non_finite_parameter(layer) == "bias");
  CHECK_FALSE(nn::all_finite(layer.bias));
  CHECK(nn::all_finite(layer.weight));
  // Views are checked through their own elements only.
  CHECK(nn::all_finite(layer.bias.slice(0, 0, 1)));
}
