#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "core/fast_exp.h"

using rag6d::fast_exp;

TEST_CASE("fast_exp (float) is within 2e-7 relative of std::exp on the softmax range") {
  double worst = 0;
  for (float x = -87.0f; x <= 20.0f; x += 0.001953125f) {
    const double exact = std::exp(static_cast<double>(x));
    worst = std::max(worst, std::abs(fast_exp(x) - exact) / exact);
  }
  CHECK(worst < 2e-7);
  CHECK(fast_exp(0.0f) == 1.0f);
  CHECK(fast_exp(-100.0f) == 0.0f);
  CHECK(fast_exp(-std::numeric_limits<float>::infinity()) == 0.0f);
  CHECK(std::isinf(fast_exp(100.0f)));
  CHECK(std::isnan(fast_exp(std::numeric_limits<float>::quiet_NaN())));
  CHECK(fast_exp(-1.5) == std::exp(-1.5));  // float64 is the exact function
}
