#include "models/respc.h"

#include "core/ops.h"

namespace rag6d {

Respc::Respc(const RespcConfig& c, int64_t kb_width, int64_t image_width, int64_t global_width) {
  nn::MultiheadAttentionOptions sa;
  sa.embed_dim = c.self_attention_dim;
  sa.num_heads = c.self_attention_heads;
  sa.qdim = sa.kdim = sa.vdim = kb_width;  // the "linear reduction" of each KB row
  sa.fused = kb_width == c.self_attention_dim;
  self_attention = register_module("self_attention", std::make_shared<nn::MultiheadAttention>(sa));

  std::vector<int64_t> widths = {c.self_attention_dim + global_width};
  for (int w : c.pointnet_hidden) widths.push_back(w);
  widths.push_back(image_width);
  pointnet = register_module("pointnet", std::make_shared<nn::PointNet>(widths));

  nn::MultiheadAttentionOptions ca;
  ca.embed_dim = image_width;
  ca.num_heads = c.cross_attention_heads;
  cross_attention = register_module("cross_attention", std::make_shared<nn::MultiheadAttention>(ca));
  // Registered last, so that the other layers draw the same initial weights with and without it.
  if (c.self_attention_skip)
    self_attention_skip =
        register_module("self_attention_skip", std::make_shared<nn::Linear>(kb_width, c.self_attention_dim));
}

Tensor Respc::self_attend(const Tensor& kb_rows) {
  const Tensor attended = self_attention->self_attention(kb_rows);
  return self_attention_skip ? add(attended, self_attention_skip->forward(kb_rows)) : attended;
}

Tensor Respc::point_features(const Tensor& f_sa, const Tensor& f_g) {
  const int64_t B = f_sa.size(0), P = f_sa.size(1);
  // PointNet input (B, sa + G, P): every point gets the image's global feature.
  const Tensor global = f_g.unsqueeze(2).expand({B, f_g.size(1), P});
  return pointnet->forward(cat({f_sa.transpose(1, 2), global}, 1)).transpose(1, 2);
}

Tensor Respc::attend(const Tensor& f_i, const Tensor& f_pn) {
  const int64_t B = f_i.size(0), C = f_i.size(1), H = f_i.size(2), W = f_i.size(3);
  const Tensor pixels = f_i.flatten(2).transpose(1, 2);             // (B, HW, C)
  const Tensor f_r = cross_attention->forward(pixels, f_pn, f_pn);  // (B, HW, C)
  return f_r.transpose(1, 2).reshape({B, C, H, W});
}

}  // namespace rag6d
