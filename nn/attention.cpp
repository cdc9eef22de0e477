#include "nn/attention.h"

#include <cmath>
#include <stdexcept>
#include <string>

#include "core/ops.h"
#include "core/random.h"
#include "nn/init.h"

namespace rag6d::nn {

namespace {
MultiheadAttentionOptions resolved(MultiheadAttentionOptions o) {
  if (o.embed_dim <= 0 || o.num_heads <= 0 || o.embed_dim % o.num_heads)
    throw std::invalid_argument("MultiheadAttention: embed_dim " + std::to_string(o.embed_dim) +
                                " must be a positive multiple of num_heads " + std::to_string(o.num_heads));
  for (int64_t* d : {&o.qdim, &o.kdim, &o.vdim})
    if (*d <= 0) *d = o.embed_dim;
  o.fused = o.fused && o.qdim == o.embed_dim && o.kdim == o.embed_dim && o.vdim == o.embed_dim;
  return o;
}

// (N, L, E) -> (N, H, L, E/H)
Tensor split_heads(const Tensor& x, int64_t heads) {
  return x.reshape({x.size(0), x.size(1), heads, x.size(2) / heads}).permute({0, 2, 1, 3});
}

void require_input(const Tensor& t, int64_t width, const char* what) {
  if (t.dim() != 3 || t.size(2) != width)
    throw std::invalid_argument(std::string("MultiheadAttention: ") + what + " must be (N, L, " +
                                std::to_string(width) + "), got " + shape_str(t.shape()));
}
}  // namespace

MultiheadAttention::MultiheadAttention(const MultiheadAttentionOptions& o) : options(resolved(o)) {
  const int64_t E = options.embed_dim;
  Generator& gen = default_generator();
  if (options.fused) {
    in_proj_weight = Tensor::empty({3 * E, E});
    init::xavier_uniform_(in_proj_weight, gen);
    register_parameter("in_proj_weight", &in_proj_weight);
  } else {
    q_proj_weight = Tensor::empty({E, options.qdim});
    k_proj_weight = Tensor::empty({E, options.kdim});
    v_proj_weight = Tensor::empty({E, options.vdim});
    for (Tensor* w : {&q_proj_weight, &k_proj_weight, &v_proj_weight}) init::xavier_uniform_(*w, gen);
    register_parameter("q_proj_weight", &q_proj_weight);
    register_parameter("k_proj_weight", &k_proj_weight);
    register_parameter("v_proj_weight", &v_proj_weight);
  }
  if (options.bias) in_proj_bias = zeros({3 * E});
  register_parameter("in_proj_bias", &in_proj_bias);
  out_proj = register_module("out_proj", std::make_shared<Linear>(E, E, options.bias));
  if (options.bias) out_proj->bias.fill_(0);
}

Tensor MultiheadAttention::forward(const Tensor& query, const Tensor& key, const Tensor& value) {
  require_input(query, options.qdim, "query");
  require_input(key, options.kdim, "key");
  require_input(value, options.vdim, "value");
  if (key.size(0) != query.size(0) || value.size(0) != query.size(0) || value.size(1) != key.size(1))
    throw std::invalid_argument("MultiheadAttention: query " + shape_str(query.shape()) + ", key " +
                                shape_str(key.shape()) + " and value " + shape_str(value.shape()) +
                                " disagree in batch or key length");
  const Tensor q = project(query, 0), k = project(key, 1), v = project(value, 2);
  const Tensor attended = scaled_dot_product_attention(q, k, v);  // (N, H, Lq, d)
  return out_proj->forward(attended.permute({0, 2, 1, 3}).reshape({query.size(0), query.size(1), options.embed_dim}));
}

Tensor MultiheadAttention::attention_logits(const Tensor& query, const Tensor& key) {
  require_input(query, options.qdim, "query");
  require_input(key, options.kdim, "key");
  if (key.size(0) != query.size(0))
    throw std::invalid_argument("MultiheadAttention: query " + shape_str(query.shape()) + " and key " +
                                shape_str(key.shape()) + " disagree in batch");
  const Tensor q = project(query, 0), k = project(key, 1);
  const double scale = 1.0 / std::sqrt(static_cast<double>(options.embed_dim / options.num_heads));
  return mul(matmul(q, k.transpose(2, 3)), scale);
}

Tensor MultiheadAttention::project(const Tensor& x, int i) {
  const int64_t E = options.embed_dim;
  const Tensor weight = fused() ? in_proj_weight.narrow(0, i * E, E)
                                : (i == 0   ? q_proj_weight
                                   : i == 1 ? k_proj_weight
                                            : v_proj_weight);
  const Tensor bias = in_proj_bias.defined() ? in_proj_bias.narrow(0, i * E, E) : Tensor();
  return split_heads(linear(x, weight, bias), options.num_heads);
}

}  // namespace rag6d::nn
