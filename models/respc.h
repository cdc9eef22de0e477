#pragma once
// ReSPC, the retrieval module of RAG-6DPose (SPEC §1.2, §2). Tokens are the knowledge-base points
// in the self-attention and the PointNet, and the image pixels in the cross-attention queries:
//   F_sa = SelfAttention(F_b) [+ W F_b]               per object, independent of the image
//   F_pn = PointNet(concat(F_sa, F_g per point))      per image
//   F_r  = CrossAttention(query = F_i pixels, key = value = F_pn)
#include <memory>

#include "models/model_config.h"
#include "nn/attention.h"
#include "nn/linear.h"
#include "nn/pointnet.h"

namespace rag6d {

class Respc : public nn::Module {
 public:
  // kb_width: width of a KB row; image_width: channels of F_i; global_width: width of F_g.
  Respc(const RespcConfig& config, int64_t kb_width, int64_t image_width, int64_t global_width);

  // (1, N_p, kb_width) -> (1, N_p, self_attention_dim). Compute once per distinct object.
  Tensor self_attend(const Tensor& kb_rows);
  // F_sa (B, N_p, sa), F_g (B, G) -> F_pn (B, N_p, C), the cross-attention's keys and values.
  Tensor point_features(const Tensor& f_sa, const Tensor& f_g);
  // F_i (B, C, H, W), F_pn (B, N_p, C) -> F_r (B, C, H, W).
  Tensor attend(const Tensor& f_i, const Tensor& f_pn);
  // Pixel features (B, L, C) of F_i, F_pn -> the cross-attention's logits (B, heads, L, N_p) over
  // the KB points, before the softmax.
  Tensor retrieval_logits(const Tensor& pixels, const Tensor& f_pn) {
    return cross_attention->attention_logits(pixels, f_pn);
  }

  std::shared_ptr<nn::MultiheadAttention> self_attention, cross_attention;
  std::shared_ptr<nn::PointNet> pointnet;
  std::shared_ptr<nn::Linear> self_attention_skip;  // respc.self_attention_skip only
};

}  // namespace rag6d
