// Fused attention kernels (see core/kernels_attention.h).
//
// Forward, for one head and one tile of query rows Q_i, over key tiles K_j, V_j:
//   S = scale Q_i K_j^T;  m' = max(m, rowmax S);  P = exp(S - m');
//   l = l exp(m - m') + rowsum P;  acc = acc exp(m - m') + P V_j;  m = m'
// then O_i = acc / l and lse_i = m + log l.
// Backward, with P = exp(scale Q_i K_j^T - lse_i) recomputed and Delta_i = rowsum(dO_i * O_i):
//   dV_j += P^T dO_i;  dS = P * (dO_i V_j^T - Delta_i);  dQ_i += scale dS K_j;  dK_j += scale dS^T Q_i
#include "core/kernels_attention.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

#include "core/fast_exp.h"
#include "core/gemm.h"
#include "core/parallel.h"

namespace rag6d {

namespace {

// Folds one score tile (rows x cols, leading dimension lds) into the running row maxima m, sums l
// and accumulators acc (rows x D); the tile is overwritten with its unnormalised probabilities.
template <class T>
void online_softmax_step(T* S, int64_t rows, int64_t cols, int64_t lds, T* m, T* l, T* acc, int64_t D) {
  for (int64_t r = 0; r < rows; ++r) {
    T* s = S + r * lds;
    T m_new = m[r];
#pragma omp simd reduction(max : m_new)
    for (int64_t c = 0; c < cols; ++c) m_new = s[c] > m_new ? s[c] : m_new;
    const T correction = fast_exp(m[r] - m_new);  // 0 on the first tile (m = -inf)
    T sum = 0;
#pragma omp simd reduction(+ : sum)
    for (int64_t c = 0; c < cols; ++c) {
      s[c] = fast_exp(s[c] - m_new);
      sum += s[c];
    }
    l[r] = l[r] * correction + sum;
    m[r] = m_new;
    T* a = acc + r * D;
    for (int64_t d = 0; d < D; ++d) a[d] *= correction;
  }
}

int64_t tile_count(int64_t n, int64_t tile) { return (n + tile - 1) / tile; }

// Tiles no larger than the problem, so that short sequences do not allocate full-size buffers.
AttentionTiles fitted(AttentionTiles tiles, const AttentionShape& s) {
  return {std::max<int64_t>(1, std::min(tiles.q, s.Lq)), std::max<int64_t>(1, std::min(tiles.k, s.Lk))};
}

}  // namespace

template <class T>
void attention_forward(T* out, T* lse, HeadsView<const T> q, HeadsView<const T> k, HeadsView<const T> v,
                       AttentionShape s, T scale, AttentionTiles tiles) {
  tiles = fitted(tiles, s);
  const int64_t D = s.D, Tq = tiles.q, Tk = tiles.k, q_tiles = tile_count(s.Lq, Tq);
  const int64_t items = s.B * s.H * q_tiles;
  // One work item is a tile of query rows of one head: 4 Tq Lk D multiply-adds.
  parallel_for(items, 4 * Tq * s.Lk * D, [&](int64_t begin, int64_t end) {
    std::vector<T> S(Tq * Tk), acc(Tq * D), m(Tq), l(Tq);
    for (int64_t item = begin; item < end; ++item) {
      const int64_t bh = item / q_tiles, i0 = (item % q_tiles) * Tq, b = bh / s.H, h = bh % s.H;
      const int64_t rows = std::min(Tq, s.Lq - i0);
      const T* Q = q.head(b, h) + i0 * q.ld;
      const T *K = k.head(b, h), *V = v.head(b, h);
      std::fill(m.begin(), m.end(), -std::numeric_limits<T>::infinity());
      std::fill(l.begin(), l.end(), T(0));
      std::fill(acc.begin(), acc.end(), T(0));
      for (int64_t j0 = 0; j0 < s.Lk; j0 += Tk) {
        const int64_t cols = std::min(Tk, s.Lk - j0);
        gemm<T>(false, true, rows, cols, D, scale, Q, q.ld, K + j0 * k.ld, k.ld, T(0), S.data(), Tk);
        online_softmax_step(S.data(), rows, cols, Tk, m.data(), l.data(), acc.data(), D);
        gemm<T>(false, false, rows, D, cols, T(1), S.data(), Tk, V + j0 * v.ld, v.ld, T(1), acc.data(), D);
      }
      T* O = out + (bh * s.Lq + i0) * D;
      for (int64_t r = 0; r < rows; ++r) {
        const T inv = 1 / l[r];
        for (int64_t d = 0; d < D; ++d) O[r * D + d] = acc[r * D + d] * inv;
        lse[bh * s.Lq + i0 + r] = m[r] + std::log(l[r]);
      }
    }
  });
}

// Heads are independent, so they are processed in parallel and each accumulates its own dQ, dK
// and dV without synchronisation.
template <class T>
void attention_backward(T* dq, T* dk, T* dv, HeadsView<const T> dout, const T* out, const T* lse, HeadsView<const T> q,
                        HeadsView<const T> k, HeadsView<const T> v, AttentionShape s, T scale, AttentionTiles tiles) {
  tiles = fitted(tiles, s);
  const int64_t D = s.D, Tq = tiles.q, Tk = tiles.k, heads = s.B * s.H;
  std::fill(dq, dq + heads * s.Lq * D, T(0));
  std::fill(dk, dk + heads * s.Lk * D, T(0));
  std::fill(dv, dv + heads * s.Lk * D, T(0));
  parallel_for(heads, 10 * s.Lq * s.Lk * D, [&](int64_t begin, int64_t end) {
    std::vector<T> P(Tq * Tk), dS(Tq * Tk), delta(s.Lq);
    for (int64_t bh = begin; bh < end; ++bh) {
      const int64_t b = bh / s.H, h = bh % s.H;
      const T *Q = q.head(b, h), *K = k.head(b, h), *V = v.head(b, h), *dO = dout.head(b, h);
      const T* O = out + bh * s.Lq * D;
      const T* L = lse + bh * s.Lq;
      T *dQ = dq + bh * s.Lq * D, *dK = dk + bh * s.Lk * D, *dV = dv + bh * s.Lk * D;
      for (int64_t i = 0; i < s.Lq; ++i) {
        T sum = 0;
        for (int64_t d = 0; d < D; ++d) sum += dO[i * dout.ld + d] * O[i * D + d];
        delta[i] = sum;
      }
      for (int64_t j0 = 0; j0 < s.Lk; j0 += Tk) {
        const int64_t cols = std::min(Tk, s.Lk - j0);
        const T *Kj = K + j0 * k.ld, *Vj = V + j0 * v.ld;
        for (int64_t i0 = 0; i0 < s.Lq; i0 += Tq) {
          const int64_t rows = std::min(Tq, s.Lq - i0);
          const T *Qi = Q + i0 * q.ld, *dOi = dO + i0 * dout.ld;
          gemm<T>(false, true, rows, cols, D, scale, Qi, q.ld, Kj, k.ld, T(0), P.data(), Tk);
          for (int64_t r = 0; r < rows; ++r) {
            T* p = P.data() + r * Tk;
            const T lse_r = L[i0 + r];
#pragma omp simd
            for (int64_t c = 0; c < cols; ++c) p[c] = fast_exp(p[c] - lse_r);
          }
          gemm<T>(true, false, cols, D, rows, T(1), P.data(), Tk, dOi, dout.ld, T(1), dV + j0 * D, D);
          gemm<T>(false, true, rows, cols, D, T(1), dOi, dout.ld, Vj, v.ld, T(0), dS.data(), Tk);
          for (int64_t r = 0; r < rows; ++r) {
            const T *p = P.data() + r * Tk, delta_r = delta[i0 + r];
            T* ds = dS.data() + r * Tk;
#pragma omp simd
            for (int64_t c = 0; c < cols; ++c) ds[c] = p[c] * (ds[c] - delta_r);
          }
          gemm<T>(false, false, rows, D, cols, scale, dS.data(), Tk, Kj, k.ld, T(1), dQ + i0 * D, D);
          gemm<T>(true, false, cols, D, rows, scale, dS.data(), Tk, Qi, q.ld, T(1), dK + j0 * D, D);
        }
      }
    }
  });
}

#define RAG6D_ATTENTION_KERNELS(T)                                                                            \
  template void attention_forward<T>(T*, T*, HeadsView<const T>, HeadsView<const T>, HeadsView<const T>,      \
                                     AttentionShape, T, AttentionTiles);                                      \
  template void attention_backward<T>(T*, T*, T*, HeadsView<const T>, const T*, const T*, HeadsView<const T>, \
                                      HeadsView<const T>, HeadsView<const T>, AttentionShape, T, AttentionTiles);
RAG6D_ATTENTION_KERNELS(float)
RAG6D_ATTENTION_KERNELS(double)
#undef RAG6D_ATTENTION_KERNELS

}  // namespace rag6d
