#pragma once
// nn.MultiheadAttention (batch_first = true) with PyTorch's parameter names:
//   fused:    in_proj_weight (3E, E), in_proj_bias (3E), out_proj.{weight,bias}
//   separate: q_proj_weight (E, qdim), k_proj_weight (E, kdim), v_proj_weight (E, vdim),
//             in_proj_bias (3E), out_proj.{weight,bias}
// Rows of the fused projection are q, then k, then v. Unlike PyTorch the query width may differ
// from embed_dim (the "linear reduction" of ReSPC's self-attention), which needs separate
// projections. forward returns the attended values; attention_logits the scores before the softmax.
#include <memory>

#include "nn/linear.h"
#include "nn/module.h"

namespace rag6d::nn {

struct MultiheadAttentionOptions {
  int64_t embed_dim = 0, num_heads = 1;
  int64_t qdim = 0, kdim = 0, vdim = 0;  // 0 = embed_dim
  bool bias = true;
  bool fused = true;  // one in_proj_weight when qdim == kdim == vdim == embed_dim
};

class MultiheadAttention : public Module {
 public:
  explicit MultiheadAttention(const MultiheadAttentionOptions& options);

  // query (N, Lq, qdim), key (N, Lk, kdim), value (N, Lk, vdim) -> (N, Lq, embed_dim).
  Tensor forward(const Tensor& query, const Tensor& key, const Tensor& value);
  Tensor self_attention(const Tensor& x) { return forward(x, x, x); }
  // query (N, Lq, qdim), key (N, Lk, kdim) -> (N, num_heads, Lq, Lk): q.k / sqrt(head width), the
  // logits whose softmax weighs the values in forward.
  Tensor attention_logits(const Tensor& query, const Tensor& key);
  bool fused() const { return in_proj_weight.defined(); }

  MultiheadAttentionOptions options;
  Tensor in_proj_weight, q_proj_weight, k_proj_weight, v_proj_weight, in_proj_bias;
  std::shared_ptr<Linear> out_proj;

 private:
  // Projection i (0 q, 1 k, 2 v) of x, split into heads: (N, L, width) -> (N, H, L, E/H).
  Tensor project(const Tensor& x, int i);
};

}  // namespace rag6d::nn
