#pragma once
// Internal: fused scaled-dot-product attention (core/kernels_attention.cpp), flash-attention style.
// Forward walks key tiles with an online softmax and keeps, besides the output, only the per-row
// logsumexp of the scaled scores; backward recomputes the probabilities tile by tile from it, so
// no Lq x Lk matrix is ever stored. Tile products go through core/gemm.h.
#include <cstdint>

namespace rag6d {

// A (B, H, L, D) operand with unit stride along D: heads are row-major L x D matrices with leading
// dimension `ld` (a permuted (B, L, H, D) tensor qualifies without a copy).
template <class T>
struct HeadsView {
  T* data = nullptr;
  int64_t stride_b = 0, stride_h = 0, ld = 0;
  T* head(int64_t b, int64_t h) const { return data + b * stride_b + h * stride_h; }
};

struct AttentionShape {
  int64_t B = 1, H = 1, Lq = 1, Lk = 1, D = 1;
};

// Query rows and key rows per tile; the score tile is q x k values per thread.
struct AttentionTiles {
  int64_t q = 128, k = 256;  // among the fastest of 32..256 x 64..512 at D = 64, single thread
};

// out (B, H, Lq, D) and lse (B, H, Lq) are contiguous outputs.
template <class T>
void attention_forward(T* out, T* lse, HeadsView<const T> q, HeadsView<const T> k, HeadsView<const T> v,
                       AttentionShape s, T scale, AttentionTiles tiles = {});

// dq, dk, dv are contiguous outputs shaped like q, k, v; out and lse are the forward's results.
template <class T>
void attention_backward(T* dq, T* dk, T* dv, HeadsView<const T> dout, const T* out, const T* lse, HeadsView<const T> q,
                        HeadsView<const T> k, HeadsView<const T> v, AttentionShape s, T scale,
                        AttentionTiles tiles = {});

}  // namespace rag6d
