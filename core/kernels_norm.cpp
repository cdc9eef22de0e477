// Normalisation kernels (see core/kernels_norm.h). Sums are accumulated in double so that float32
// statistics over large groups keep their precision; the elementwise work stays in T.
#include "core/kernels_norm.h"

#include <algorithm>
#include <cmath>
#include <tuple>
#include <vector>

#include "core/lane_sum.h"
#include "core/parallel.h"

namespace rag6d {

namespace {
using Acc = double;

// weight[c] or 1, bias[c] or 0.
template <class T>
T weight_at(const T* weight, int64_t c) {
  return weight ? weight[c] : T(1);
}
template <class T>
T bias_at(const T* bias, int64_t c) {
  return bias ? bias[c] : T(0);
}
// dx = rstd (dy w - mean_g - xhat mean_g_xhat) over n values of one row: with one weight for all
// (a group-norm channel), or one per value (a layer-norm row; null: all 1). The pointers are
// restrict so that the loops vectorise: otherwise each store could change the next loads.
template <class T>
void norm_input_grad(T* __restrict dx, const T* __restrict dy, const T* __restrict x, T w, int64_t n, T mean, T rstd,
                     T mean_g, T mean_g_xhat) {
  for (int64_t j = 0; j < n; ++j) dx[j] = rstd * (dy[j] * w - mean_g - (x[j] - mean) * rstd * mean_g_xhat);
}
template <class T>
void norm_input_grad(T* __restrict dx, const T* __restrict dy, const T* __restrict x, const T* __restrict w, int64_t n,
                     T mean, T rstd, T mean_g, T mean_g_xhat) {
  if (!w) return norm_input_grad(dx, dy, x, T(1), n, mean, rstd, mean_g, mean_g_xhat);
  for (int64_t j = 0; j < n; ++j) dx[j] = rstd * (dy[j] * w[j] - mean_g - (x[j] - mean) * rstd * mean_g_xhat);
}
}  // namespace

// ---- group norm (and layer norm)

template <class T>
void group_norm_forward(T* y, T* mean, T* rstd, const T* x, const T* weight, const T* bias, NormLayout l,
                        int64_t groups, T eps) {
  const int64_t per_group = l.C / groups, n = per_group * l.S, rows = l.A * groups;
  parallel_for(rows, 3 * n, [&](int64_t begin, int64_t end) {
    for (int64_t r = begin; r < end; ++r) {
      const T* xr = x + r * n;  // group g of item a is one contiguous chunk of n values
      T* yr = y + r * n;
      // One pass: in double, E[x^2] - E[x]^2 loses nothing a float32 input can show.
      const auto [sum, sum_sq] = lane_sums<Acc>(
          n, [&](int64_t j) { return Acc(xr[j]); }, [&](int64_t j) { return Acc(xr[j]) * Acc(xr[j]); });
      const Acc mean_acc = sum / n, var = std::max(sum_sq / n - mean_acc * mean_acc, Acc(0));
      const T m = static_cast<T>(mean_acc);
      const T rs = static_cast<T>(1 / std::sqrt(var + eps));
      const int64_t c0 = (r % groups) * per_group;
      if (l.S == 1) {  // layer norm: one weight per value
        for (int64_t c = 0; c < per_group; ++c)
          yr[c] = (xr[c] - m) * rs * weight_at(weight, c0 + c) + bias_at(bias, c0 + c);
      } else {
        for (int64_t c = 0; c < per_group; ++c) {
          const T scale = rs * weight_at(weight, c0 + c), shift = bias_at(bias, c0 + c) - m * scale;
          for (int64_t s = 0; s < l.S; ++s) yr[c * l.S + s] = xr[c * l.S + s] * scale + shift;
        }
      }
      mean[r] = m;
      rstd[r] = rs;
    }
  });
}

// With xhat = (x - mean) rstd and g = dy * weight:
//   dx = rstd (g - mean(g) - xhat mean(g xhat)),  dweight = sum dy xhat,  dbias = sum dy.
// Each chunk of rows sums dweight/dbias privately; the partial sums are added in chunk order.
template <class T>
void group_norm_backward(T* dx, T* dweight, T* dbias, const T* dy, const T* x, const T* weight, const T* mean,
                         const T* rstd, NormLayout l, int64_t groups) {
  const int64_t per_group = l.C / groups, n = per_group * l.S, rows = l.A * groups, S = l.S;
  const int64_t chunks = chunk_count(rows, 4 * n);
  std::vector<Acc> partial_dw(dweight ? chunks * l.C : 0), partial_db(dbias ? chunks * l.C : 0);
  parallel_chunks(rows, chunks, [&](int64_t chunk, int64_t begin, int64_t end) {
    Acc* dw = dweight ? partial_dw.data() + chunk * l.C : nullptr;
    Acc* db = dbias ? partial_db.data() + chunk * l.C : nullptr;
    for (int64_t r = begin; r < end; ++r) {
      const T* xr = x + r * n;
      const T* dyr = dy + r * n;
      const T m = mean[r], rs = rstd[r];
      const int64_t c0 = (r % groups) * per_group;
      const auto xhat = [&](int64_t j) { return (xr[j] - m) * rs; };
      Acc sum_g, sum_g_xhat;
      if (S == 1) {  // layer norm: one weight per value, in loops the compiler vectorises
        if (dw)
          for (int64_t c = 0; c < per_group; ++c) dw[c0 + c] += Acc(dyr[c] * xhat(c));
        if (db)
          for (int64_t c = 0; c < per_group; ++c) db[c0 + c] += Acc(dyr[c]);
        std::tie(sum_g, sum_g_xhat) = lane_sums<Acc>(
            n, [&](int64_t j) { return Acc(dyr[j] * weight_at(weight, c0 + j)); },
            [&](int64_t j) { return Acc(dyr[j] * weight_at(weight, c0 + j) * xhat(j)); });
      } else {
        sum_g = sum_g_xhat = 0;
        for (int64_t c = 0; c < per_group; ++c) {
          const T* dyc = dyr + c * S;
          const Acc dy_sum = lane_sum<Acc>(S, [&](int64_t s) { return Acc(dyc[s]); });
          const Acc dy_xhat = lane_sum<Acc>(S, [&](int64_t s) { return Acc(dyc[s] * xhat(c * S + s)); });
          if (dw) dw[c0 + c] += dy_xhat;
          if (db) db[c0 + c] += dy_sum;
          const T w = weight_at(weight, c0 + c);
          sum_g += w * dy_sum;
          sum_g_xhat += w * dy_xhat;
        }
      }
      if (!dx) continue;
      const T mean_g = static_cast<T>(sum_g / n), mean_g_xhat = static_cast<T>(sum_g_xhat / n);
      T* dxr = dx + r * n;
      if (S == 1)
        norm_input_grad(dxr, dyr, xr, weight ? weight + c0 : nullptr, n, m, rs, mean_g, mean_g_xhat);
      else
        for (int64_t c = 0; c < per_group; ++c)
          norm_input_grad(dxr + c * S, dyr + c * S, xr + c * S, weight_at(weight, c0 + c), S, m, rs, mean_g,
                          mean_g_xhat);
    }
  });
  for (int64_t c = 0; c < l.C; ++c) {
    Acc w = 0, b = 0;
    for (int64_t k = 0; k < chunks; ++k) {
      if (dweight) w += partial_dw[k * l.C + c];
      if (dbias) b += partial_db[k * l.C + c];
    }
    if (dweight) dweight[c] = static_cast<T>(w);
    if (dbias) dbias[c] = static_cast<T>(b);
  }
}

// ---- batch norm

template <class T>
void batch_norm_stats(T* mean, T* var, const T* x, NormLayout l) {
  const int64_t n = l.A * l.S;
  parallel_for(l.C, 2 * n, [&](int64_t begin, int64_t end) {
    for (int64_t c = begin; c < end; ++c) {
      Acc sum = 0;
      for (int64_t a = 0; a < l.A; ++a)
        for (int64_t s = 0; s < l.S; ++s) sum += x[(a * l.C + c) * l.S + s];
      const Acc m = sum / n;
      Acc sum_sq = 0;
      for (int64_t a = 0; a < l.A; ++a)
        for (int64_t s = 0; s < l.S; ++s) {
          const Acc d = x[(a * l.C + c) * l.S + s] - m;
          sum_sq += d * d;
        }
      mean[c] = static_cast<T>(m);
      var[c] = static_cast<T>(sum_sq / n);
    }
  });
}

template <class T>
void batch_norm_forward(T* y, const T* x, const T* mean, const T* rstd, const T* weight, const T* bias, NormLayout l) {
  parallel_for(l.A * l.C, l.S, [&](int64_t begin, int64_t end) {
    for (int64_t ac = begin; ac < end; ++ac) {
      const int64_t c = ac % l.C;
      const T scale = rstd[c] * (weight ? weight[c] : T(1));
      const T shift = (bias ? bias[c] : T(0)) - mean[c] * scale;
      for (int64_t s = 0; s < l.S; ++s) y[ac * l.S + s] = x[ac * l.S + s] * scale + shift;
    }
  });
}

// dweight = sum dy xhat, dbias = sum dy over (A, S). dx = weight rstd (dy - mean(dy) - xhat mean(dy xhat))
// with batch statistics, and weight rstd dy with fixed (running) statistics.
template <class T>
void batch_norm_backward(T* dx, T* dweight, T* dbias, const T* dy, const T* x, const T* weight, const T* mean,
                         const T* rstd, NormLayout l, bool batch_stats) {
  const int64_t n = l.A * l.S;
  parallel_for(l.C, 4 * n, [&](int64_t begin, int64_t end) {
    for (int64_t c = begin; c < end; ++c) {
      const T m = mean[c], rs = rstd[c];
      Acc sum_dy = 0, sum_dy_xhat = 0;
      for (int64_t a = 0; a < l.A; ++a)
        for (int64_t s = 0; s < l.S; ++s) {
          const int64_t i = (a * l.C + c) * l.S + s;
          sum_dy += dy[i];
          sum_dy_xhat += dy[i] * ((x[i] - m) * rs);
        }
      if (dweight) dweight[c] = static_cast<T>(sum_dy_xhat);
      if (dbias) dbias[c] = static_cast<T>(sum_dy);
      if (!dx) continue;
      const T scale = rs * (weight ? weight[c] : T(1));
      const T mean_dy = batch_stats ? static_cast<T>(sum_dy / n) : T(0);
      const T mean_dy_xhat = batch_stats ? static_cast<T>(sum_dy_xhat / n) : T(0);
      for (int64_t a = 0; a < l.A; ++a)
        for (int64_t s = 0; s < l.S; ++s) {
          const int64_t i = (a * l.C + c) * l.S + s;
          const T xhat = (x[i] - m) * rs;
          dx[i] = scale * (dy[i] - mean_dy - xhat * mean_dy_xhat);
        }
    }
  });
}

template <class T>
void batch_norm_input_grad(T* dx, const T* dy, const T* x, const T* weight, const T* mean, const T* rstd,
                           const T* mean_dy, const T* mean_dy_xhat, NormLayout l) {
  parallel_for(l.A * l.C, 2 * l.S, [&](int64_t begin, int64_t end) {
    for (int64_t ac = begin; ac < end; ++ac) {
      const int64_t c = ac % l.C;
      const T m = mean[c], rs = rstd[c], scale = rs * (weight ? weight[c] : T(1));
      for (int64_t s = 0; s < l.S; ++s) {
        const int64_t i = ac * l.S + s;
        dx[i] = scale * (dy[i] - mean_dy[c] - (x[i] - m) * rs * mean_dy_xhat[c]);
      }
    }
  });
}

#define RAG6D_NORM_KERNELS(T)                                                                                      \
  template void group_norm_forward<T>(T*, T*, T*, const T*, const T*, const T*, NormLayout, int64_t, T);           \
  template void group_norm_backward<T>(T*, T*, T*, const T*, const T*, const T*, const T*, const T*, NormLayout,   \
                                       int64_t);                                                                   \
  template void batch_norm_stats<T>(T*, T*, const T*, NormLayout);                                                 \
  template void batch_norm_forward<T>(T*, const T*, const T*, const T*, const T*, const T*, NormLayout);           \
  template void batch_norm_backward<T>(T*, T*, T*, const T*, const T*, const T*, const T*, const T*, NormLayout,   \
                                       bool);                                                                      \
  template void batch_norm_input_grad<T>(T*, const T*, const T*, const T*, const T*, const T*, const T*, const T*, \
                                         NormLayout);
RAG6D_NORM_KERNELS(float)
RAG6D_NORM_KERNELS(double)
#undef RAG6D_NORM_KERNELS

}  // namespace rag6d
