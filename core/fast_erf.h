#pragma once
// Internal: erf for GELU, written so that loops over it vectorise without -ffast-math (libm's erff
// is a scalar call: 14% of a ViT block's forward). float32:
//   |x| <= 1:     erf(x) = x p(x^2)
//   1 < |x| < 4:  erf(x) = 1 - exp(-x^2) q(1 / |x|), q approximating erfc(x) exp(x^2)
//   |x| >= 4:     erf(x) = 1 (erfc(4) = 1.5e-8 is below half a float ulp of 1)
// with the sign of x; p (degree 5) and q (degree 8) are least-squares fits on Chebyshev nodes made
// for this file. Within 1.1e-7 absolute, and 1.7e-7 relative for |x| <= 1, of the exact function
// (tested). float64 calls std::erf, so gradient checks see the exact function.
#include <cmath>
#include <cstdint>

#include "core/fast_exp.h"

namespace rag6d {

inline float fast_erf(float x) {
  const float ax = std::fabs(x), u = ax * ax;
  float p = -5.6541058599e-04f;
  p = p * u + 4.9232776652e-03f;
  p = p * u - 2.6716385097e-02f;
  p = p * u + 1.1280364408e-01f;
  p = p * u - 3.7612349785e-01f;
  p = p * u + 1.1283791274e+00f;
  const float t = 1.0f / (ax > 1.0f ? ax : 1.0f);  // NaN gives 1: the result below is x itself
  float q = -7.1066187852e-03f;
  q = q * t + 1.6843014161e-02f;
  q = q * t + 4.8705415564e-02f;
  q = q * t - 2.7146091707e-01f;
  q = q * t + 5.1817472856e-01f;
  q = q * t - 4.8105914126e-01f;
  q = q * t + 4.4517581971e-02f;
  q = q * t + 5.5867687502e-01f;
  q = q * t + 2.9262614994e-04f;
  // Both branches computed, then selected: a call inside a conditional would keep the loop scalar.
  const float small = ax * p, large = 1.0f - fast_exp(-u) * q;
  const float magnitude = ax <= 1.0f ? small : (ax < 4.0f ? large : 1.0f);
  // The sign of x by its bit (a bit cast, so the loop vectorises); NaN passes through.
  const uint32_t sign = __builtin_bit_cast(uint32_t, x) & 0x80000000u;
  const float r = __builtin_bit_cast(float, __builtin_bit_cast(uint32_t, magnitude) | sign);
  return x != x ? x : r;
}

inline double fast_erf(double x) { return std::erf(x); }

}  // namespace rag6d
