// Numeric gradient checks of every layer at tiny sizes, with respect to inputs and parameters.
#include <catch2/catch.hpp>

#include "../core/grad_helpers.h"
#include "core/ops.h"

#include "module_gradcheck.h"
#include "nn/attention.h"
#include "nn/conv.h"
#include "nn/linear.h"
#include "nn/mlp.h"
#include "nn/norm.h"
#include "nn/pointnet.h"
#include "nn/resnet.h"
#include "nn/siren.h"
#include "nn/unet.h"
#include "nn/vit.h"

using namespace rag6d;
using namespace rag6d::nn;
using test::leaf;
using test::ModuleForward;

namespace {
// The forward of a one-input layer.
ModuleForward unary(Layer& layer) {
  return [&layer](const std::vector<Tensor>& in) { return layer.forward(in[0]); };
}

}  // namespace

TEST_CASE("layer gradcheck: Linear, Conv1d, Conv2d (groups, dilation), ConvTranspose2d") {
  Linear linear(4, 3);
  CHECK_MODULE_GRADS(linear, {leaf({2, 4}, 1)}, unary(linear));
  Conv1d conv1(ConvOptions::of(4, 2, 3, 2, 1, 2));
  CHECK_MODULE_GRADS(conv1, {leaf({2, 4, 5}, 2)}, unary(conv1));
  ConvOptions dilated = ConvOptions::of(4, 4, 3, 1, 2, 2);
  dilated.dilation = 2;
  Conv2d conv2(dilated);
  CHECK_MODULE_GRADS(conv2, {leaf({1, 4, 5, 4}, 3)}, unary(conv2));
  ConvOptions t = ConvOptions::of(2, 4, 3, 2, 1, 2);
  t.output_padding = 1;
  ConvTranspose2d transposed(t);
  CHECK_MODULE_GRADS(transposed, {leaf({1, 2, 3, 2}, 4)}, unary(transposed));
}

TEST_CASE("layer gradcheck: BatchNorm1d/2d (both modes), LayerNorm, GroupNorm") {
  BatchNorm2d bn(3);
  CHECK_MODULE_GRADS(bn, {leaf({3, 3, 2, 2}, 5)}, unary(bn));
  bn.eval();
  CHECK_MODULE_GRADS(bn, {leaf({3, 3, 2, 2}, 6)}, unary(bn));
  BatchNorm1d bn1(2);
  CHECK_MODULE_GRADS(bn1, {leaf({4, 2}, 7)}, unary(bn1));
  LayerNorm ln(5, 1e-6);
  CHECK_MODULE_GRADS(ln, {leaf({2, 3, 5}, 8)}, unary(ln));
  GroupNorm gn(2, 4);
  CHECK_MODULE_GRADS(gn, {leaf({2, 4, 3}, 9)}, unary(gn));
}

TEST_CASE("layer gradcheck: MultiheadAttention self and cross, fused and separate projections") {
  MultiheadAttention fused({6, 2});
  CHECK_MODULE_GRADS(fused, {leaf({2, 3, 6}, 10)},
                     [&](const std::vector<Tensor>& in) { return fused.self_attention(in[0]); });
  MultiheadAttentionOptions o;
  o.embed_dim = 4;
  o.num_heads = 2;
  o.qdim = 5;
  o.kdim = 3;
  o.vdim = 2;
  MultiheadAttention cross(o);
  CHECK_FALSE(cross.fused());
  CHECK_MODULE_GRADS(cross, (std::vector<Tensor>{leaf({2, 3, 5}, 11), leaf({2, 4, 3}, 12), leaf({2, 4, 2}, 13)}),
                     [&](const std::vector<Tensor>& in) { return cross.forward(in[0], in[1], in[2]); });
  CHECK_MODULE_GRADS(cross, (std::vector<Tensor>{leaf({2, 3, 5}, 14), leaf({2, 4, 3}, 15)}),
                     [&](const std::vector<Tensor>& in) { return cross.attention_logits(in[0], in[1]); });
}

TEST_CASE("MultiheadAttention: the softmax of attention_logits weighs the values of forward") {
  MultiheadAttention one({3, 1});
  one.to(DType::F64);
  // Identity value and output projections without bias: forward is then softmax(logits) v.
  const Tensor identity = from_vector({1, 0, 0, 0, 1, 0, 0, 0, 1}, {3, 3}).to(DType::F64);
  one.in_proj_weight.narrow(0, 6, 3).copy_(identity);
  one.out_proj->weight.copy_(identity);
  one.in_proj_bias.fill_(0);
  const Tensor q = test::constant({2, 4, 3}, 21), kv = test::constant({2, 5, 3}, 22);
  const Tensor logits = one.attention_logits(q, kv);
  REQUIRE(logits.shape() == Shape{2, 1, 4, 5});
  const Tensor expected = matmul(softmax(logits.squeeze(1), 2), kv);
  CHECK(test::max_diff(one.forward(q, kv, kv), expected) < 1e-12);
  CHECK_THROWS_WITH(one.attention_logits(q, test::constant({3, 5, 3}, 23)), Catch::Contains("disagree in batch"));
}

TEST_CASE("layer gradcheck: Siren, MLP, PointNet, DoubleConv and the U-Net up step") {
  Siren siren({3, 4, 2, 2, 30.0});
  // sin(30 x) is steep: small inputs keep central differences accurate.
  CHECK_MODULE_GRADS(siren, {leaf({2, 3}, 14, -0.2, 0.2)}, unary(siren));
  MLP mlp({3, 4, 2}, Activation::GELU);
  CHECK_MODULE_GRADS(mlp, {leaf({2, 3}, 15)}, unary(mlp));
  PointNet pointnet({3, 4, 2});
  CHECK_MODULE_GRADS(pointnet, {leaf({2, 3, 5}, 16)}, unary(pointnet));
  DoubleConv dc(2, 3, 2);
  CHECK_MODULE_GRADS(dc, (std::vector<Tensor>{leaf({1, 2, 3, 3}, 17), leaf({1, 1, 6, 6}, 18)}),
                     [&](const std::vector<Tensor>& in) { return upsample2x_concat(dc.forward(in[0]), in[1]); });
}

TEST_CASE("layer gradcheck: BasicBlock and grouped Bottleneck (with downsample), a tiny ViT with registers") {
  BasicBlock basic(2, 3, 2, 1, 64);
  CHECK_MODULE_GRADS(basic, {leaf({2, 2, 4, 4}, 19)}, unary(basic));
  Bottleneck bottleneck(4, 2, 1, 2, 64);  // width 4, 2 groups, out 8: downsample by channels
  CHECK_MODULE_GRADS(bottleneck, {leaf({2, 4, 3, 3}, 20)}, unary(bottleneck));

  VitOptions o = VitOptions::dinov2(4, 1, 2, 1);
  o.patch = 2;
  o.img_size = 4;
  o.mlp_ratio = 1.0;
  VisionTransformer vit(o);
  vit.mask_token.requires_grad_(false);  // unused without masks, as in DINOv2
  CHECK_MODULE_GRADS(vit, {leaf({1, 3, 2, 6}, 21)}, [&](const std::vector<Tensor>& in) {
    const VitFeatures f = vit.forward(in[0]);
    return cat({f.cls_token.unsqueeze(1), f.patch_tokens}, 1);
  });
}
