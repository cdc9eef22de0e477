#pragma once
// Internal: exp for the softmax kernels (attention, cross-entropy), written so that loops over it
// vectorise without -ffast-math. float32 uses range reduction exp(x) = 2^n exp(f), |f| <= ln2 / 2,
// with Cody-Waite splitting of ln 2 and the Cephes degree-6 polynomial (relative error < 2e-7).
// The softmax callers pass x <= 0; results are exact to that error for x <= 88 and +inf above
// (std::exp overflows at 88.72). float64 calls std::exp, so gradient checks see the exact function.
#include <cmath>
#include <cstdint>

namespace rag6d {

inline float fast_exp(float x) {
  // Below -87.3 the result is under the smallest normal float: return 0.
  const bool underflow = x<-87.33654f, overflow = x> 88.0f, nan = x != x;
  // NaN is replaced too: converting a NaN n to int below would be undefined behaviour (UBSan).
  const float xc = (underflow || overflow || nan) ? 0.0f : x;
  // n = round(x / ln 2) by the 1.5 * 2^23 trick (exact without -ffast-math; std::floor does not vectorise).
  const float n = (xc * 1.44269504088896341f + 12582912.0f) - 12582912.0f;
  const float f = (xc - n * 0.693359375f) - n * -2.12194440e-4f;
  float p = 1.9875691500e-4f;
  p = p * f + 1.3981999507e-3f;
  p = p * f + 8.3334519073e-3f;
  p = p * f + 4.1665795894e-2f;
  p = p * f + 1.6666665459e-1f;
  p = p * f + 5.0000001201e-1f;
  p = p * f * f + f + 1.0f;
  // 2^n from its exponent bits, n in [-126, 127]; a bit cast, not memcpy, so the loop vectorises.
  const float scale = __builtin_bit_cast(float, (static_cast<int32_t>(n) + 127) << 23);
  const float r = p * scale;
  return nan ? x : (underflow ? 0.0f : (overflow ? HUGE_VALF : r));
}

inline double fast_exp(double x) { return std::exp(x); }

}  // namespace rag6d
