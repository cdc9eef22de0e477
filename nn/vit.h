#pragma once
// A DINOv2 vision transformer with the official code's parameter names (cls_token, pos_embed,
// register_tokens, mask_token, patch_embed.proj, blocks.<i>.{norm1, attn.qkv, attn.proj, ls1.gamma,
// norm2, mlp.fc1, mlp.fc2, ls2.gamma}, norm), so hub checkpoints load by name. Pre-norm blocks,
// LayerNorm eps 1e-6, exact GELU, LayerScale, qkv rows q then k then v. The position embeddings
// of the training grid (img_size / patch) are resized bicubically for other input sizes exactly
// as interpolate_pos_encoding does (nn/pos_embed.h). Input sides must be multiples of the patch.
#include <memory>

#include "nn/containers.h"
#include "nn/conv.h"
#include "nn/feature_extractor.h"
#include "nn/linear.h"
#include "nn/norm.h"

namespace rag6d::nn {

struct VitOptions {
  int64_t embed_dim = 384, depth = 12, heads = 6, patch = 14;
  double mlp_ratio = 4.0;
  int64_t registers = 0;
  int64_t img_size = 518;  // the pretraining resolution: pos_embed holds (img_size / patch)^2 + 1 rows
  double layerscale_init = 1.0;
  // The hub's settings: offset 0.1 without antialias, or (the "_reg" models) 0 with antialias.
  double interpolate_offset = 0.1;
  bool interpolate_antialias = false;
  // The hub's convention for a given register count.
  static VitOptions dinov2(int64_t embed_dim, int64_t depth, int64_t heads, int64_t registers = 0);
};

// The square patch grid a pos_embed of shape (1, 1 + grid^2, D) was trained at; 0 for any other shape.
int64_t pos_embed_grid(const Shape& pos_embed_shape);

class PatchEmbed : public Module {
 public:
  PatchEmbed(int64_t patch, int64_t embed_dim);
  Tensor forward(const Tensor& x);  // (N, 3, H, W) -> (N, H/p * W/p, D), row-major patches

  std::shared_ptr<Conv2d> proj;
};

class LayerScale : public Layer {
 public:
  LayerScale(int64_t dim, double init);
  Tensor forward(const Tensor& x) override;
  Tensor gamma;
};

class VitAttention : public Layer {
 public:
  VitAttention(int64_t dim, int64_t heads);
  Tensor forward(const Tensor& x) override;  // (N, L, D)

  int64_t heads;
  std::shared_ptr<Linear> qkv, proj;
};

class VitMlp : public Layer {
 public:
  VitMlp(int64_t dim, int64_t hidden);
  Tensor forward(const Tensor& x) override;
  std::shared_ptr<Linear> fc1, fc2;
};

class VitBlock : public Layer {
 public:
  VitBlock(int64_t dim, int64_t heads, double mlp_ratio, double layerscale_init);
  Tensor forward(const Tensor& x) override;

  std::shared_ptr<LayerNorm> norm1, norm2;
  std::shared_ptr<VitAttention> attn;
  std::shared_ptr<LayerScale> ls1, ls2;
  std::shared_ptr<VitMlp> mlp;
};

struct VitFeatures {
  Tensor cls_token;        // x_norm_clstoken (N, D)
  Tensor patch_tokens;     // x_norm_patchtokens (N, H/p * W/p, D)
  Tensor register_tokens;  // x_norm_regtokens (N, R, D); undefined without registers
};

class VisionTransformer : public FeatureExtractor {
 public:
  explicit VisionTransformer(const VitOptions& options);
  VitFeatures forward(const Tensor& x);
  // "x_norm_clstoken", "x_norm_patchtokens" (and "x_norm_regtokens" with registers), as DINOv2's
  // forward_features.
  std::map<std::string, Tensor> named_features(const Tensor& x) override;
  // The position embeddings for an input of h x w pixels ((1, 1 + h/p * w/p, D)).
  Tensor position_embeddings(int64_t h, int64_t w) const;

  VitOptions options;
  Tensor cls_token, pos_embed, register_tokens, mask_token;
  std::shared_ptr<PatchEmbed> patch_embed;
  std::shared_ptr<ModuleList<VitBlock>> blocks;
  std::shared_ptr<LayerNorm> norm;
};

}  // namespace rag6d::nn
