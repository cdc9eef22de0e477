// Forward (and, for the trainable trunk, backward) time of the encoders at the configs' sizes.
// Run by hand: build/bench/bench_encoders [repeats]. Random weights: speed does not depend on them.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <string>

#include "apps/program_environment.h"
#include "core/autograd.h"
#include "core/ops.h"
#include "core/random.h"
#include "nn/resnet.h"
#include "nn/vit.h"

using namespace rag6d;

namespace {
double best_seconds(int repeats, const std::function<void()>& f) {
  double best = 1e30;
  for (int i = 0; i < repeats; ++i) {
    const auto start = std::chrono::steady_clock::now();
    f();
    best = std::min(best, std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  return best;
}

void frozen_forward(const char* name, nn::FeatureExtractor& encoder, const Tensor& x, int repeats) {
  encoder.eval();
  const double s = best_seconds(repeats, [&] {
    NoGradGuard no_grad;
    encoder.named_features(x);
  });
  std::printf("%-36s %-18s forward %8.3f s\n", name, shape_str(x.shape()).c_str(), s);
}

void train_step(const char* name, nn::ResNet& trunk, const Tensor& x, int repeats) {
  trunk.train();
  const double s = best_seconds(repeats, [&] {
    sum(trunk.forward(x).layers.back()).backward();
    for (const Tensor& p : trunk.parameters()) Tensor(p).zero_grad();
  });
  std::printf("%-36s %-18s fwd+bwd %8.3f s\n", name, shape_str(x.shape()).c_str(), s);
}
}  // namespace

int main(int argc, char** argv) {
  apply_program_settings(read_program_environment());  // RAG6D_THREADS, RAG6D_QUIET
  const int repeats = argc > 1 ? std::atoi(argv[1]) : 3;
  Generator gen(1);
  const Tensor x224 = randn({1, 3, 224, 224}, gen), x112 = randn({1, 3, 112, 112}, gen);
  nn::VisionTransformer vits(nn::VitOptions::dinov2(384, 12, 6));
  frozen_forward("DINOv2 ViT-S/14", vits, x224, repeats);
  frozen_forward("DINOv2 ViT-S/14", vits, x112, repeats);
  nn::VisionTransformer vitb(nn::VitOptions::dinov2(768, 12, 12));
  frozen_forward("DINOv2 ViT-B/14", vitb, x224, repeats);
  nn::ResNet r18({18, 1, 64, 4});
  frozen_forward("resnet18", r18, x112, repeats);
  nn::ResNet r18_trunk({18, 1, 64, 2});
  train_step("resnet18 trunk (layer2)", r18_trunk, x112, repeats);
  nn::ResNet rx101_trunk({101, 32, 8, 2});
  train_step("resnext101_32x8d trunk (layer2)", rx101_trunk, x224, repeats);
  return 0;
}
