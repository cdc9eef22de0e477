// PyTorch parity: our layers against fixtures written by tools/make_parity_fixtures.py with
// torch 1.13 / torchvision 0.14 (outputs, input gradients and parameter gradients to 1e-4).
#include <catch2/catch.hpp>
#include <cmath>

#include "core/autograd.h"
#include "nn/attention.h"
#include "nn/conv.h"
#include "nn/linear.h"
#include "nn/norm.h"
#include "nn/resnet.h"
#include "nn/vit.h"
#include "parity_fixture.h"

using namespace rag6d;
using namespace rag6d::nn;
using test::ParityFixture;

namespace {
template <class L>
void check_unary(const std::string& name, L& layer) {
  ParityFixture f(name);
  f.load_params(layer);
  const Tensor x = f.input("x");
  f.check(layer, {{"y", layer.forward(x)}}, {{"x", x}});
}

}  // namespace

TEST_CASE("parity: Linear, Conv1d, Conv2d with groups and dilation, ConvTranspose2d, LayerNorm, GroupNorm") {
  Linear linear(5, 7);
  check_unary("linear", linear);
  ConvOptions dilated = ConvOptions::of(4, 6, 3, 2, 2, 2);
  dilated.dilation = 2;
  Conv2d conv(dilated);
  check_unary("conv2d_groups", conv);
  ConvOptions t = ConvOptions::of(4, 6, 3, 2, 1, 2);
  t.output_padding = 1;
  ConvTranspose2d transposed(t);
  check_unary("conv_transpose2d", transposed);
  LayerNorm norm(6, 1e-6);
  check_unary("layer_norm", norm);
  Conv1d conv1(ConvOptions::of(4, 6, 3, 2, 1, 2));
  check_unary("conv1d", conv1);
  GroupNorm group_norm(2, 6);
  check_unary("group_norm", group_norm);
}

TEST_CASE("parity: BatchNorm in training mode (batch statistics, running-stat update) and eval mode") {
  for (const char* name : {"batch_norm2d_train", "batch_norm2d_eval"}) {
    BatchNorm2d bn(4);
    bn.train(std::string(name).find("train") != std::string::npos);
    check_unary(name, bn);  // includes running_mean, running_var and num_batches_tracked after the pass
  }
  BatchNorm1d bn1(4);
  check_unary("batch_norm1d_train", bn1);
}

TEST_CASE("parity: MultiheadAttention, cross attention with different lengths, fused and separate projections") {
  for (const char* name : {"mha_cross_fused", "mha_cross_kdim"}) {
    ParityFixture f(name);
    MultiheadAttentionOptions o;
    o.embed_dim = 8;
    o.num_heads = 2;
    o.kdim = f.get("input.key").size(2);
    o.vdim = f.get("input.value").size(2);
    MultiheadAttention mha(o);
    CHECK(mha.fused() == (o.kdim == 8));
    f.load_params(mha);
    const Tensor q = f.input("query"), k = f.input("key"), v = f.input("value");
    f.check(mha, {{"y", mha.forward(q, k, v)}}, {{"query", q}, {"key", k}, {"value", v}});
  }
}

TEST_CASE("parity: DINOv2 ViT at non-square inputs (offset-0.1 bicubic and antialiased register models)") {
  struct Case {
    const char* name;
    int64_t depth;
    double mlp_ratio;
    int64_t registers;
  };
  for (const Case& c : {Case{"vit_offset", 3, 4.0, 0}, Case{"vit_registers", 2, 2.0, 2}}) {
    VitOptions o = VitOptions::dinov2(16, c.depth, 2, c.registers);
    o.patch = 4;
    o.img_size = 16;
    o.mlp_ratio = c.mlp_ratio;
    VisionTransformer vit(o);
    ParityFixture f(c.name);
    f.load_params(vit);
    const Tensor x = f.input("x");
    const VitFeatures out = vit.forward(x);
    f.check(vit, {{"x_norm_clstoken", out.cls_token}, {"x_norm_patchtokens", out.patch_tokens}}, {{"x", x}});
  }
}

namespace {
// The fixture's deterministic resnet18 weights (formula_fill in tools/make_parity_fixtures.py).
void formula_fill(Module& module) {
  NoGradGuard no_grad;
  int64_t k = 0;
  for (auto& slot : module.named_slots()) {
    const std::string& name = slot.name;
    Tensor& t = *slot.tensor;
    std::vector<double> v(t.numel());
    auto ends_with = [&](const std::string& s) {
      return name.size() >= s.size() && name.compare(name.size() - s.size(), s.size(), s) == 0;
    };
    const bool tracked = ends_with("num_batches_tracked");
    for (size_t j = 0; j < v.size(); ++j) {
      const double s = std::sin(0.9137 * static_cast<double>(j) + 1.3 * static_cast<double>(k) + 0.5);
      if (tracked)
        v[j] = 0;
      else if (t.dim() >= 2)
        v[j] = s * std::sqrt(3.0 / static_cast<double>(t.numel() / t.size(0)));
      else if (ends_with("running_var"))
        v[j] = 0.75 + 0.25 * s;
      else if (ends_with("weight"))
        v[j] = 1 + 0.2 * s;
      else
        v[j] = 0.2 * s;
    }
    t.copy_(from_vector(v, t.shape(), DType::F64));
    ++k;
  }
}
}  // namespace

TEST_CASE("parity: torchvision resnet18 features (eval) and a grouped Bottleneck (train)") {
  ResNet resnet({18, 1, 64, 4});
  formula_fill(resnet);
  resnet.eval();
  ParityFixture f("resnet18");
  const Tensor x = f.input("x");
  const ResNetFeatures out = resnet.forward(x);
  f.check(resnet,
          {{"conv1", out.conv1},
           {"layer1", out.layers[0]},
           {"layer2", out.layers[1]},
           {"layer3", out.layers[2]},
           {"layer4", out.layers[3]},
           {"pool", out.pool}},
          {{"x", x}});

  Bottleneck block(32, 16, 2, 4, 8);
  check_unary("bottleneck_grouped", block);
}
