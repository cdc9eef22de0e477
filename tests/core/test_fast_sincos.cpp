#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "core/fast_sincos.h"

using rag6d::fast_cos;
using rag6d::fast_sin;

namespace {
// Worst absolute error of fast_sin and fast_cos against the float64 functions at x0, x0 + step, ...
double worst_error(float x0, float x1, float step) {
  double worst = 0;
  for (float x = x0; x <= x1; x += step) {
    worst = std::max(worst, std::abs(fast_sin(x) - std::sin(static_cast<double>(x))));
    worst = std::max(worst, std::abs(fast_cos(x) - std::cos(static_cast<double>(x))));
  }
  return worst;
}
}  // namespace

TEST_CASE("fast_sin and fast_cos (float) are within a few float ulps of the exact functions") {
  CHECK(worst_error(-10.0f, 10.0f, 1.0f / 1024) < 2e-7);    // every quadrant, both signs
  CHECK(worst_error(-3000.0f, 3000.0f, 0.0371f) < 2.5e-7);  // a Siren's omega_0 (Wx + b) range
  CHECK(worst_error(1e6f, 1.001e6f, 0.0625f) < 2.5e-7);     // large arguments keep their accuracy
  CHECK(fast_sin(0.0f) == 0.0f);
  CHECK(fast_cos(0.0f) == 1.0f);
  const float inf = std::numeric_limits<float>::infinity(), nan = std::numeric_limits<float>::quiet_NaN();
  CHECK(std::isnan(fast_sin(inf)));
  CHECK(std::isnan(fast_cos(-inf)));
  CHECK(std::isnan(fast_sin(nan)));
  CHECK(fast_sin(0.7) == std::sin(0.7));  // float64 is the exact function
  CHECK(fast_cos(0.7) == std::cos(0.7));
}
