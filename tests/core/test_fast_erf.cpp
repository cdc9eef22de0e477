#include <catch2/catch.hpp>
#include <cmath>
#include <limits>

#include "core/fast_erf.h"

using rag6d::fast_erf;

TEST_CASE("fast_erf (float) is within 1.2e-7 absolute of std::erf everywhere, 2e-7 relative below 1") {
  double worst_abs = 0, worst_rel = 0;
  for (float x = -6.0f; x <= 6.0f; x += 1.0f / 4096) {
    const double exact = std::erf(static_cast<double>(x)), error = std::abs(fast_erf(x) - exact);
    worst_abs = std::max(worst_abs, error);
    if (std::abs(x) <= 1 && x != 0) worst_rel = std::max(worst_rel, error / std::abs(exact));
  }
  for (float x = 1e-30f; x < 1; x *= 1.01f) {  // small values keep their relative precision
    const double exact = std::erf(static_cast<double>(x));
    worst_rel = std::max(worst_rel, std::abs(fast_erf(x) - exact) / exact);
    CHECK(fast_erf(-x) == -fast_erf(x));
  }
  CHECK(worst_abs < 1.2e-7);
  CHECK(worst_rel < 2e-7);
  CHECK(fast_erf(0.0f) == 0.0f);
  CHECK(std::signbit(fast_erf(-0.0f)));
  CHECK(fast_erf(4.0f) == 1.0f);
  CHECK(fast_erf(std::numeric_limits<float>::infinity()) == 1.0f);
  CHECK(fast_erf(-std::numeric_limits<float>::infinity()) == -1.0f);
  CHECK(std::isnan(fast_erf(std::numeric_limits<float>::quiet_NaN())));
  CHECK(fast_erf(0.3) == std::erf(0.3));  // float64 is the exact function
}
