#pragma once
// Internal: normalisation kernels as forward/backward pairs (core/kernels_norm.cpp) on a contiguous
// x viewed as (A, C, S): A outer items, C channels, S spatial positions per channel.
//   group norm: statistics per (a, group of C/G channels) over (C/G) x S values. Layer norm is the
//               case G = 1, S = 1 (one row of C values per a).
//   batch norm: statistics per channel over A x S values.
// weight/bias (C) may be null (identity affine); gradient outputs may be null (not wanted).
// Forward caches exactly what backward needs: mean and rstd = 1 / sqrt(var + eps).
#include <cstdint>

namespace rag6d {

struct NormLayout {
  int64_t A = 1, C = 1, S = 1;
};

template <class T>
void group_norm_forward(T* y, T* mean, T* rstd, const T* x, const T* weight, const T* bias, NormLayout l,
                        int64_t groups, T eps);
template <class T>
void group_norm_backward(T* dx, T* dweight, T* dbias, const T* dy, const T* x, const T* weight, const T* mean,
                         const T* rstd, NormLayout l, int64_t groups);

// Per-channel batch statistics: mean and the biased variance (what the normalisation uses).
template <class T>
void batch_norm_stats(T* mean, T* var, const T* x, NormLayout l);
// y = (x - mean[c]) * rstd[c] * weight[c] + bias[c]
template <class T>
void batch_norm_forward(T* y, const T* x, const T* mean, const T* rstd, const T* weight, const T* bias, NormLayout l);
// With batch_stats the statistics depend on x (training mode), adding the two mean terms of dx.
template <class T>
void batch_norm_backward(T* dx, T* dweight, T* dbias, const T* dy, const T* x, const T* weight, const T* mean,
                         const T* rstd, NormLayout l, bool batch_stats);
// dx = weight rstd (dy - mean_dy[c] - xhat mean_dy_xhat[c]) with the means of dy and dy xhat given:
// the input gradient when the statistics came from a larger batch than x (sync_batch_norm).
template <class T>
void batch_norm_input_grad(T* dx, const T* dy, const T* x, const T* weight, const T* mean, const T* rstd,
                           const T* mean_dy, const T* mean_dy_xhat, NormLayout l);

}  // namespace rag6d
