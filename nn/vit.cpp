#include "nn/vit.h"

#include <cmath>
#include <stdexcept>

#include "core/ops.h"
#include "core/random.h"
#include "nn/init.h"
#include "nn/pos_embed.h"

namespace rag6d::nn {

namespace {
constexpr double kNormEps = 1e-6;

// The official init_weights_vit_timm: trunc_normal(std 0.02) weights, zero biases.
std::shared_ptr<Linear> vit_linear(int64_t in, int64_t out) {
  auto l = std::make_shared<Linear>(in, out);
  init::trunc_normal_(l->weight, 0.02, default_generator());
  l->bias.fill_(0);
  return l;
}
}  // namespace

VitOptions VitOptions::dinov2(int64_t embed_dim, int64_t depth, int64_t heads, int64_t registers) {
  VitOptions o;
  o.embed_dim = embed_dim;
  o.depth = depth;
  o.heads = heads;
  o.registers = registers;
  o.interpolate_offset = registers > 0 ? 0.0 : 0.1;
  o.interpolate_antialias = registers > 0;
  return o;
}

int64_t pos_embed_grid(const Shape& shape) {
  if (shape.size() != 3 || shape[0] != 1 || shape[1] < 2) return 0;
  const auto grid = static_cast<int64_t>(std::lround(std::sqrt(static_cast<double>(shape[1] - 1))));
  return grid * grid == shape[1] - 1 ? grid : 0;
}

PatchEmbed::PatchEmbed(int64_t patch, int64_t embed_dim) {
  const int p = static_cast<int>(patch);
  proj = register_module("proj", std::make_shared<Conv2d>(ConvOptions::of(3, embed_dim, p, p)));
}

Tensor PatchEmbed::forward(const Tensor& x) { return proj->forward(x).flatten(2).transpose(1, 2); }

LayerScale::LayerScale(int64_t dim, double init) {
  gamma = full({dim}, init);
  register_parameter("gamma", &gamma);
}

Tensor LayerScale::forward(const Tensor& x) { return mul(x, gamma); }

VitAttention::VitAttention(int64_t dim, int64_t heads_) : heads(heads_) {
  if (dim % heads) throw std::invalid_argument("VitAttention: dim " + std::to_string(dim) + " not divisible by heads");
  qkv = register_module("qkv", vit_linear(dim, 3 * dim));
  proj = register_module("proj", vit_linear(dim, dim));
}

Tensor VitAttention::forward(const Tensor& x) {
  const int64_t N = x.size(0), L = x.size(1), D = x.size(2);
  // (N, L, 3D) -> (3, N, heads, L, D/heads): rows of qkv are q, then k, then v.
  const Tensor t = qkv->forward(x).reshape({N, L, 3, heads, D / heads}).permute({2, 0, 3, 1, 4});
  const Tensor attended = scaled_dot_product_attention(t.select(0, 0), t.select(0, 1), t.select(0, 2));
  return proj->forward(attended.transpose(1, 2).reshape({N, L, D}));
}

VitMlp::VitMlp(int64_t dim, int64_t hidden) {
  fc1 = register_module("fc1", vit_linear(dim, hidden));
  fc2 = register_module("fc2", vit_linear(hidden, dim));
}

Tensor VitMlp::forward(const Tensor& x) { return fc2->forward(gelu(fc1->forward(x))); }

VitBlock::VitBlock(int64_t dim, int64_t heads, double mlp_ratio, double layerscale_init) {
  norm1 = register_module("norm1", std::make_shared<LayerNorm>(dim, kNormEps));
  attn = register_module("attn", std::make_shared<VitAttention>(dim, heads));
  ls1 = register_module("ls1", std::make_shared<LayerScale>(dim, layerscale_init));
  norm2 = register_module("norm2", std::make_shared<LayerNorm>(dim, kNormEps));
  mlp = register_module("mlp", std::make_shared<VitMlp>(dim, static_cast<int64_t>(dim * mlp_ratio)));
  ls2 = register_module("ls2", std::make_shared<LayerScale>(dim, layerscale_init));
}

Tensor VitBlock::forward(const Tensor& x) {
  const Tensor y = add(x, ls1->forward(attn->forward(norm1->forward(x))));
  return add(y, ls2->forward(mlp->forward(norm2->forward(y))));
}

VisionTransformer::VisionTransformer(const VitOptions& o) : options(o) {
  if (o.img_size % o.patch)
    throw std::invalid_argument("VisionTransformer: img_size " + std::to_string(o.img_size) +
                                " is not a multiple of the patch size " + std::to_string(o.patch));
  const int64_t D = o.embed_dim, grid = o.img_size / o.patch;
  Generator& gen = default_generator();
  cls_token = Tensor::empty({1, 1, D});
  normal_(cls_token, 0.0, 1e-6, gen);
  pos_embed = Tensor::empty({1, grid * grid + 1, D});
  init::trunc_normal_(pos_embed, 0.02, gen);
  if (o.registers > 0) {
    register_tokens = Tensor::empty({1, o.registers, D});
    normal_(register_tokens, 0.0, 1e-6, gen);
  }
  mask_token = zeros({1, D});
  register_parameter("cls_token", &cls_token);
  register_parameter("pos_embed", &pos_embed);
  register_parameter("register_tokens", &register_tokens);
  register_parameter("mask_token", &mask_token);
  patch_embed = register_module("patch_embed", std::make_shared<PatchEmbed>(o.patch, D));
  blocks = register_module("blocks", std::make_shared<ModuleList<VitBlock>>());
  for (int64_t i = 0; i < o.depth; ++i)
    blocks->push_back(std::make_shared<VitBlock>(D, o.heads, o.mlp_ratio, o.layerscale_init));
  norm = register_module("norm", std::make_shared<LayerNorm>(D, kNormEps));
}

Tensor VisionTransformer::position_embeddings(int64_t h, int64_t w) const {
  const int64_t M = options.img_size / options.patch, gh = h / options.patch, gw = w / options.patch;
  if (gh == M && gw == M) return pos_embed;
  const Tensor cls = pos_embed.narrow(1, 0, 1);
  const Tensor grid = pos_embed.narrow(1, 1, M * M).reshape({M, M, options.embed_dim});
  const Tensor resized = resize_pos_embed_grid(grid, gh, gw, options.interpolate_offset, options.interpolate_antialias);
  return cat({cls, resized.reshape({1, gh * gw, options.embed_dim})}, 1);
}

VitFeatures VisionTransformer::forward(const Tensor& x) {
  if (x.dim() != 4 || x.size(1) != 3 || x.size(2) % options.patch || x.size(3) % options.patch)
    throw std::invalid_argument("VisionTransformer: expected (N, 3, H, W) with H and W multiples of " +
                                std::to_string(options.patch) + ", got " + shape_str(x.shape()));
  const int64_t N = x.size(0), D = options.embed_dim;
  Tensor tokens = cat({cls_token.expand({N, 1, D}), patch_embed->forward(x)}, 1);
  tokens = add(tokens, position_embeddings(x.size(2), x.size(3)));
  const int64_t R = options.registers;
  if (R > 0)
    tokens =
        cat({tokens.narrow(1, 0, 1), register_tokens.expand({N, R, D}), tokens.narrow(1, 1, tokens.size(1) - 1)}, 1);
  for (const auto& block : *blocks) tokens = block->forward(tokens);
  const Tensor normed = norm->forward(tokens);
  VitFeatures f;
  f.cls_token = normed.select(1, 0);
  if (R > 0) f.register_tokens = normed.narrow(1, 1, R);
  f.patch_tokens = normed.narrow(1, 1 + R, normed.size(1) - 1 - R);
  return f;
}

std::map<std::string, Tensor> VisionTransformer::named_features(const Tensor& x) {
  VitFeatures f = forward(x);
  std::map<std::string, Tensor> out{{"x_norm_clstoken", f.cls_token}, {"x_norm_patchtokens", f.patch_tokens}};
  if (f.register_tokens.defined()) out["x_norm_regtokens"] = f.register_tokens;
  return out;
}

}  // namespace rag6d::nn
