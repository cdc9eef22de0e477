// Encoders from checkpoints as PyTorch writes them: the ViT's pos_embed grid taken from the
// checkpoint, torchvision files without num_batches_tracked.
#include <catch2/catch.hpp>
#include <filesystem>

// First: its unqualified rand() must not see rag6d::rand (core/random.h).
#include "test_data.h"

#include "core/ops.h"
#include "core/random.h"
#include "core/safetensors.h"
#include "models/encoders.h"
#include "nn/state_dict.h"

using namespace rag6d;

namespace {
VitConfig tiny_vit_config(const std::string& weights) {
  VitConfig c;
  c.embed_dim = 32;
  c.depth = 1;
  c.heads = 2;
  c.weights = weights;
  return c;
}
}  // namespace

TEST_CASE("encoders: a DINOv2 checkpoint trained at a 16 x 16 grid loads and interpolates from that grid") {
  const auto dir = test::temp_dir("encoders_vit_grid");
  const std::string path = (dir / "vit16.safetensors").string();
  nn::VitOptions o = nn::VitOptions::dinov2(32, 1, 2);
  o.img_size = 16 * o.patch;
  nn::VisionTransformer trained(o);
  trained.eval();
  nn::save_state_dict(trained, path);

  const auto vit = make_vit(tiny_vit_config(path), "");
  CHECK(vit->options.img_size == 16 * 14);
  CHECK(vit->pos_embed.shape() == Shape{1, 1 + 16 * 16, 32});
  Generator gen(5);
  const Tensor image = randn({1, 3, 2 * 14, 3 * 14}, gen);  // a 2 x 3 grid: pos_embed is resized
  CHECK(vit->forward(image).patch_tokens.to_floats() == trained.forward(image).patch_tokens.to_floats());
  std::filesystem::remove_all(dir);
}

TEST_CASE("encoders: a ViT checkpoint whose pos_embed is no square grid stays a strict error naming the shapes") {
  const auto dir = test::temp_dir("encoders_vit_bad_grid");
  const std::string path = (dir / "vit.safetensors").string();
  nn::VitOptions o = nn::VitOptions::dinov2(32, 1, 2);
  o.img_size = 4 * o.patch;
  nn::VisionTransformer trained(o);
  std::map<std::string, Tensor> tensors;
  for (const auto& [name, t] : trained.state_dict()) tensors[name] = t;
  tensors["pos_embed"] = zeros({1, 1 + 15, 32});
  save_safetensors(path, tensors);
  CHECK_THROWS_WITH(
      make_vit(tiny_vit_config(path), ""),
      Catch::Contains(path) && Catch::Contains("pos_embed: checkpoint [1, 16, 32] vs module [1, 1370, 32]"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("encoders: a torchvision ResNet checkpoint without num_batches_tracked loads, the counters at 0") {
  const auto dir = test::temp_dir("encoders_resnet_counters");
  const std::string path = (dir / "resnet18.safetensors").string();
  const ResNetConfig random{"resnet", 18, 1, 64, ""};
  const auto source = make_resnet(random, 2, "");
  std::map<std::string, Tensor> tensors;
  for (const auto& [name, t] : source->state_dict())
    if (name.find("num_batches_tracked") == std::string::npos) tensors[name] = t;
  save_safetensors(path, tensors);

  ResNetConfig converted = random;
  converted.weights = path;
  const auto net = make_resnet(converted, 2, "");
  for (const auto& [name, t] : net->state_dict())
    if (name.find("num_batches_tracked") != std::string::npos) CHECK(t.item() == 0);
  CHECK(weights_fingerprint(*net) == weights_fingerprint(*source));
  std::filesystem::remove_all(dir);
}
