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

TEST_CASE(
    "all_finite finds one inf, -inf or NaN anywhere in long float and double tensors, and large finite values pass") {
  for (const DType dtype : {DType::F32, DType::F64}) {
    for (const double bad : {std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity(),
                             std::numeric_limits<double>::quiet_NaN()})
      for (const int64_t at : {int64_t(0), int64_t(15), int64_t(16), int64_t(1000), int64_t(1036)}) {
        INFO("dtype " << int(dtype) << " value " << bad << " at " << at);
        Tensor t = full({1037}, 1e30, dtype);  // x * 0 must stay 0 for the largest values
        CHECK(nn::all_finite(t));
        if (dtype == DType::F32)
          t.data<float>()[at] = static_cast<float>(bad);
        else
          t.data<double>()[at] = bad;
        CHECK_FALSE(nn::all_finite(t));
      }
  }
}
