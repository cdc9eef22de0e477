#pragma once
// Internal: sin and cos for the elementwise ops, written so that loops over them vectorise without
// -ffast-math (libm's sinf is a scalar call: it bounded the Siren key MLPs, which take the sine of
// every hidden unit). float32: x = n pi/2 + r with |r| <= pi/4, reduced in double so that the
// reduction stays accurate for every |x| < 2^50 (the sine of a float that large is noise anyway),
// then the Cephes minimax polynomials of sin and cos on [-pi/4, pi/4] in float (about 1 ulp) and
// the quadrant n mod 4 picks and signs one of them. Inf gives NaN, NaN stays NaN, as with libm.
// float64 calls std::sin / std::cos, so gradient checks see the exact functions.
#include <cmath>
#include <cstdint>

namespace rag6d {

namespace sincos_detail {

// sin(r) and cos(r) for |r| <= pi/4.
inline float sin_poly(float r) {
  const float r2 = r * r;
  float p = -1.9515295891e-4f;
  p = p * r2 + 8.3321608736e-3f;
  p = p * r2 + -1.6666654611e-1f;
  return p * r2 * r + r;
}
inline float cos_poly(float r) {
  const float r2 = r * r;
  float p = 2.443315711809948e-5f;
  p = p * r2 + -1.388731625493765e-3f;
  p = p * r2 + 4.166664568298827e-2f;
  return p * r2 * r2 - 0.5f * r2 + 1.0f;
}

struct Reduced {
  float r;
  int32_t quadrant;  // n mod 4
};

inline Reduced reduce(float x) {
  const double xd = x;
  // n = round(x 2/pi) by the 1.5 * 2^52 trick; the low bits of the shifted value are n's low bits.
  const double shifted = xd * 0.63661977236758134308 + 6755399441055744.0;
  const double n = shifted - 6755399441055744.0;
  const double r = (xd - n * 1.5707963267341256) - n * 6.077100506506192e-11;  // pi/2 in two parts
  return {static_cast<float>(r), static_cast<int32_t>(__builtin_bit_cast(int64_t, shifted) & 3)};
}

}  // namespace sincos_detail

inline float fast_sin(float x) {
  const sincos_detail::Reduced q = sincos_detail::reduce(x);
  const float s = sincos_detail::sin_poly(q.r), c = sincos_detail::cos_poly(q.r);
  const float v = (q.quadrant & 1) ? c : s;  // sin(r + n pi/2) = sin r, cos r, -sin r, -cos r
  return (q.quadrant & 2) ? -v : v;
}

inline float fast_cos(float x) {
  const sincos_detail::Reduced q = sincos_detail::reduce(x);
  const float s = sincos_detail::sin_poly(q.r), c = sincos_detail::cos_poly(q.r);
  const float v = (q.quadrant & 1) ? s : c;  // cos(r + n pi/2) = cos r, -sin r, -cos r, sin r
  return ((q.quadrant + 1) & 2) ? -v : v;
}

inline double fast_sin(double x) { return std::sin(x); }
inline double fast_cos(double x) { return std::cos(x); }

}  // namespace rag6d
