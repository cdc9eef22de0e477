// Batch-norm folding: the folded network computes what the eval-mode network computed.
#include <catch2/catch.hpp>
#include <memory>

#include "../core/grad_helpers.h"
#include "core/autograd.h"
#include "core/ops.h"
#include "core/random.h"
#include "nn/batchnorm_folding.h"
#include "nn/containers.h"
#include "nn/conv.h"
#include "nn/norm.h"
#include "nn/pointnet.h"
#include "nn/resnet.h"
#include "nn/state_dict.h"

using namespace rag6d;
using namespace rag6d::nn;

namespace {

// Running statistics and affine parameters far from the identity, as after training.
void randomise_batchnorms(Module& root, Generator& gen) {
  NoGradGuard no_grad;
  for (const auto& [name, module] : root.named_modules())
    if (auto* bn = dynamic_cast<BatchNorm*>(module)) {
      const Shape s{bn->num_features};
      bn->running_mean.copy_(randn(s, gen));
      bn->running_var.copy_(add(rand(s, gen), 0.2));
      bn->weight.copy_(add(randn(s, gen), 1.0));
      bn->bias.copy_(randn(s, gen));
    }
}

int unfolded_batchnorms(Module& root) {
  int n = 0;
  for (const auto& [name, module] : root.named_modules())
    if (auto* bn = dynamic_cast<BatchNorm*>(module)) n += !bn->is_folded();
  return n;
}

}  // namespace

TEST_CASE("fold_batchnorm: a Sequential's conv + batch norm gives the eval output, with a new conv bias") {
  Generator gen(5);
  Sequential seq;
  auto conv = std::make_shared<Conv2d>(ConvOptions::of(3, 8, 3, 1, 1, 1, false));
  seq.push_back(conv);
  seq.push_back(std::make_shared<BatchNorm2d>(8));
  seq.push_back(std::make_shared<Conv2d>(ConvOptions::of(8, 4, 1)));  // no batch norm after it
  randomise_batchnorms(seq, gen);
  seq.eval();
  const Tensor x = randn({2, 3, 9, 7}, gen);
  NoGradGuard no_grad;
  const Tensor before = seq.forward(x);
  CHECK(seq.state_dict().size() == 8);
  REQUIRE(fold_batchnorm(seq) == 1);
  CHECK(test::max_diff(seq.forward(x), before) < 1e-4);
  CHECK(conv->bias.defined());
  CHECK(seq.state_dict().size() == 9);  // 0.bias is in the state dict now
  CHECK(fold_batchnorm(seq) == 0);      // folding twice changes nothing
  seq.train();
  CHECK_THROWS_WITH(seq.forward(x), Catch::Contains("folded into its convolution"));
}

TEST_CASE("fold_batchnorm: every batch norm of a ResNet-18 and a PointNet folds, outputs unchanged") {
  Generator gen(6);
  ResNet resnet(ResNetOptions{});
  PointNet pointnet({6, 16, 16, 5});
  randomise_batchnorms(resnet, gen);
  randomise_batchnorms(pointnet, gen);
  resnet.eval();
  pointnet.eval();
  NoGradGuard no_grad;
  const Tensor image = randn({2, 3, 64, 64}, gen), points = randn({2, 6, 50}, gen);
  const ResNetFeatures before = resnet.forward(image);
  const Tensor points_before = pointnet.forward(points);
  CHECK(fold_batchnorm(resnet) == 20);  // stem, 8 blocks x 2, 3 downsamples
  CHECK(fold_batchnorm(pointnet) == 2);
  CHECK(unfolded_batchnorms(resnet) == 0);
  const ResNetFeatures after = resnet.forward(image);
  for (size_t s = 0; s < before.layers.size(); ++s) {
    INFO("layer" << s + 1);
    const double scale = std::sqrt(mean(mul(before.layers[s], before.layers[s])).item());
    CHECK(test::max_diff(after.layers[s], before.layers[s]) < 1e-4 * scale);
  }
  CHECK(test::max_diff(pointnet.forward(points), points_before) < 1e-4);
}

TEST_CASE("fold_batchnorm: a bias-free Conv1d gains a bias, a grouped Conv2d folds per output channel") {
  Generator gen(7);
  Sequential seq;
  auto pointwise = std::make_shared<Conv1d>(ConvOptions::of(4, 6, 1, 1, 0, 1, false));
  seq.push_back(pointwise);
  seq.push_back(std::make_shared<BatchNorm1d>(6));
  Sequential grouped;
  grouped.push_back(std::make_shared<Conv2d>(ConvOptions::of(8, 12, 3, 1, 1, 4, false)));
  grouped.push_back(std::make_shared<BatchNorm2d>(12));
  randomise_batchnorms(seq, gen);
  randomise_batchnorms(grouped, gen);
  seq.eval();
  grouped.eval();
  NoGradGuard no_grad;
  const Tensor points = randn({3, 4, 10}, gen), image = randn({2, 8, 6, 5}, gen);
  const Tensor points_before = seq.forward(points), image_before = grouped.forward(image);
  REQUIRE(fold_batchnorm(seq) == 1);
  REQUIRE(fold_batchnorm(grouped) == 1);
  CHECK(pointwise->options.bias);
  CHECK(test::max_diff(seq.forward(points), points_before) < 1e-4);
  CHECK(test::max_diff(grouped.forward(image), image_before) < 1e-4);
  CHECK_THROWS_WITH(pointwise->absorb_output_affine(ones({5}), zeros({6})), Catch::Contains("must both be (6)"));
}

TEST_CASE("fold_batchnorm refuses a batch norm in training mode, and a folded network refuses to load or save") {
  ResNet resnet(ResNetOptions{});
  CHECK_THROWS_WITH(fold_batchnorm(resnet), Catch::Contains("training mode"));
  resnet.eval();
  resnet.stages[0]->train();  // one stage left in training mode
  CHECK_THROWS_WITH(fold_batchnorm(resnet), Catch::Contains("training mode"));
  resnet.eval();
  const std::map<std::string, Tensor> state = [&] {
    std::map<std::string, Tensor> s;
    for (const auto& [name, t] : resnet.state_dict()) s[name] = t;
    return s;
  }();
  fold_batchnorm(resnet);
  CHECK(has_folded_batchnorm(resnet));
  CHECK_THROWS_WITH(load_state_dict(resnet, state, LoadOptions{}, "weights.safetensors"),
                    Catch::Contains("weights.safetensors: cannot load into a network whose batch norms are folded"));
  CHECK_THROWS_WITH(save_state_dict(resnet, "/tmp/never_written.safetensors"), Catch::Contains("inference only"));
}
