#include <catch2/catch.hpp>

#include "core/autograd.h"
#include "core/ops.h"
#include "grad_helpers.h"

using namespace rag6d;

TEST_CASE("gradients accumulate across backward calls and through shared inputs") {
  Tensor x = from_vector({1.0f, 2.0f, 3.0f}, {3});
  x.requires_grad_();
  sum(mul(x, x)).backward();  // d/dx sum x^2 = 2x
  CHECK(x.grad().to_floats() == std::vector<float>{2, 4, 6});
  sum(add(x, x)).backward();  // accumulates 2
  CHECK(x.grad().to_floats() == std::vector<float>{4, 6, 8});
  x.zero_grad();
  CHECK_FALSE(x.grad().defined());
}

TEST_CASE("no-grad guard records nothing, detach cuts the graph") {
  Tensor x = ones({2});
  x.requires_grad_();
  {
    NoGradGuard guard;
    CHECK_FALSE(mul(x, 2.0).requires_grad());
  }
  CHECK(mul(x, 2.0).requires_grad());
  CHECK_FALSE(mul(x, 2.0).detach().requires_grad());
}

TEST_CASE("modifying a saved tensor in place is a clear error") {
  Tensor x = from_vector({1.0f, 2.0f}, {2});
  x.requires_grad_();
  Tensor y = exp(x);  // saves its output
  Tensor z = sum(y);
  y.fill_(0);
  CHECK_THROWS_WITH(z.backward(), Catch::Contains("modified in place"));
}

TEST_CASE("the graph is freed after backward unless retained") {
  Tensor x = ones({2});
  x.requires_grad_();
  Tensor z = sum(exp(x));
  z.backward({}, /*retain_graph=*/true);
  z.backward();
  CHECK(x.grad().at({0}) == Approx(2 * std::exp(1.0)));
  CHECK_THROWS_WITH(z.backward(), Catch::Contains("already freed"));
}

TEST_CASE("backward of a non-scalar needs a gradient of its shape") {
  Tensor x = ones({2});
  x.requires_grad_();
  Tensor y = mul(x, 3.0);
  CHECK_THROWS_WITH(y.backward(), Catch::Contains("non-scalar"));
  y.backward(ones({2}));
  CHECK(x.grad().to_floats() == std::vector<float>{3, 3});
}

TEST_CASE("a deep chain does not overflow the stack") {
  Tensor x = ones({1});
  x.requires_grad_();
  Tensor y = x;
  for (int i = 0; i < 20000; ++i) y = add(y, 0.0);
  sum(y).backward();
  CHECK(x.grad().item() == 1);
}

TEST_CASE("the gradient checker catches a wrong backward") {
  // x^2 with the derivative deliberately wrong (x instead of 2x).
  auto wrong_square = [](const std::vector<Tensor>& in) {
    Tensor x = in[0];
    Tensor out;
    {
      NoGradGuard g;
      out = mul(x, x);
    }
    return record("wrong_square", out, {x}, [x](const Tensor& g) { return std::vector<Tensor>{mul(g, x)}; });
  };
  const auto bad = gradcheck(wrong_square, {test::leaf({4}, 1)});
  CHECK_FALSE(bad.ok);
  CHECK(bad.message.find("analytic") != std::string::npos);

  // A backward that assigns the leaf gradient instead of accumulating is caught by the sentinel.
  auto assigning = [](const std::vector<Tensor>& in) {
    Tensor x = in[0];
    Tensor out;
    {
      NoGradGuard g;
      out = mul(x, 2.0);
    }
    return record("assigning", out, {x}, [x](const Tensor& g) {
      Tensor gx = x;
      gx.set_grad(mul(g, 2.0));  // the correct value, but assigned over what was accumulated
      return std::vector<Tensor>{Tensor()};
    });
  };
  CHECK_FALSE(gradcheck(assigning, {test::leaf({3}, 2)}).ok);

  auto right_square = [](const std::vector<Tensor>& in) { return mul(in[0], in[0]); };
  CHECK(gradcheck(right_square, {test::leaf({4}, 1)}).ok);
}
