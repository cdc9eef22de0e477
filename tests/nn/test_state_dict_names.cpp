// State-dict names and shapes against the originals: torchvision resnet18 (every key, as
// torchvision 0.14 lists them, minus the classifier `fc`), ResNe(X)t parameter counts, and the
// official DINOv2 key list for a 2-block ViT with a register token.
#include <algorithm>
#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "nn/resnet.h"
#include "nn/vit.h"

using namespace rag6d;
using namespace rag6d::nn;

namespace {
std::vector<std::string> keys_with_shapes(const Module& m) {
  std::vector<std::string> out;
  for (const auto& [name, t] : m.state_dict()) {
    std::string s = shape_str(t.shape());
    s.erase(std::remove(s.begin(), s.end(), ' '), s.end());
    out.push_back(name + " " + s);
  }
  return out;
}

// torchvision.models.resnet18().state_dict() without fc.weight / fc.bias.
// clang-format off
const std::vector<std::string> kResnet18Keys = {
    "conv1.weight [64,3,7,7]",
    "bn1.weight [64]",
    "bn1.bias [64]",
    "bn1.running_mean [64]",
    "bn1.running_var [64]",
    "bn1.num_batches_tracked []",
    "layer1.0.conv1.weight [64,64,3,3]",
    "layer1.0.bn1.weight [64]",
    "layer1.0.bn1.bias [64]",
    "layer1.0.bn1.running_mean [64]",
    "layer1.0.bn1.running_var [64]",
    "layer1.0.bn1.num_batches_tracked []",
    "layer1.0.conv2.weight [64,64,3,3]",
    "layer1.0.bn2.weight [64]",
    "layer1.0.bn2.bias [64]",
    "layer1.0.bn2.running_mean [64]",
    "layer1.0.bn2.running_var [64]",
    "layer1.0.bn2.num_batches_tracked []",
    "layer1.1.conv1.weight [64,64,3,3]",
    "layer1.1.bn1.weight [64]",
    "layer1.1.bn1.bias [64]",
    "layer1.1.bn1.running_mean [64]",
    "layer1.1.bn1.running_var [64]",
    "layer1.1.bn1.num_batches_tracked []",
    "layer1.1.conv2.weight [64,64,3,3]",
    "layer1.1.bn2.weight [64]",
    "layer1.1.bn2.bias [64]",
    "layer1.1.bn2.running_mean [64]",
    "layer1.1.bn2.running_var [64]",
    "layer1.1.bn2.num_batches_tracked []",
    "layer2.0.conv1.weight [128,64,3,3]",
    "layer2.0.bn1.weight [128]",
    "layer2.0.bn1.bias [128]",
    "layer2.0.bn1.running_mean [128]",
    "layer2.0.bn1.running_var [128]",
    "layer2.0.bn1.num_batches_tracked []",
    "layer2.0.conv2.weight [128,128,3,3]",
    "layer2.0.bn2.weight [128]",
    "layer2.0.bn2.bias [128]",
    "layer2.0.bn2.running_mean [128]",
    "layer2.0.bn2.running_var [128]",
    "layer2.0.bn2.num_batches_tracked []",
    "layer2.0.downsample.0.weight [128,64,1,1]",
    "layer2.0.downsample.1.weight [128]",
    "layer2.0.downsample.1.bias [128]",
    "layer2.0.downsample.1.running_mean [128]",
    "layer2.0.downsample.1.running_var [128]",
    "layer2.0.downsample.1.num_batches_tracked []",
    "layer2.1.conv1.weight [128,128,3,3]",
    "layer2.1.bn1.weight [128]",
    "layer2.1.bn1.bias [128]",
    "layer2.1.bn1.running_mean [128]",
    "layer2.1.bn1.running_var [128]",
    "layer2.1.bn1.num_batches_tracked []",
    "layer2.1.conv2.weight [128,128,3,3]",
    "layer2.1.bn2.weight [128]",
    "layer2.1.bn2.bias [128]",
    "layer2.1.bn2.running_mean [128]",
    "layer2.1.bn2.running_var [128]",
    "layer2.1.bn2.num_batches_tracked []",
    "layer3.0.conv1.weight [256,128,3,3]",
    "layer3.0.bn1.weight [256]",
    "layer3.0.bn1.bias [256]",
    "layer3.0.bn1.running_mean [256]",
    "layer3.0.bn1.running_var [256]",
    "layer3.0.bn1.num_batches_tracked []",
    "layer3.0.conv2.weight [256,256,3,3]",
    "layer3.0.bn2.weight [256]",
    "layer3.0.bn2.bias [256]",
    "layer3.0.bn2.running_mean [256]",
    "layer3.0.bn2.running_var [256]",
    "layer3.0.bn2.num_batches_tracked []",
    "layer3.0.downsample.0.weight [256,128,1,1]",
    "layer3.0.downsample.1.weight [256]",
    "layer3.0.downsample.1.bias [256]",
    "layer3.0.downsample.1.running_mean [256]",
    "layer3.0.downsample.1.running_var [256]",
    "layer3.0.downsample.1.num_batches_tracked []",
    "layer3.1.conv1.weight [256,256,3,3]",
    "layer3.1.bn1.weight [256]",
    "layer3.1.bn1.bias [256]",
    "layer3.1.bn1.running_mean [256]",
    "layer3.1.bn1.running_var [256]",
    "layer3.1.bn1.num_batches_tracked []",
    "layer3.1.conv2.weight [256,256,3,3]",
    "layer3.1.bn2.weight [256]",
    "layer3.1.bn2.bias [256]",
    "layer3.1.bn2.running_mean [256]",
    "layer3.1.bn2.running_var [256]",
    "layer3.1.bn2.num_batches_tracked []",
    "layer4.0.conv1.weight [512,256,3,3]",
    "layer4.0.bn1.weight [512]",
    "layer4.0.bn1.bias [512]",
    "layer4.0.bn1.running_mean [512]",
    "layer4.0.bn1.running_var [512]",
    "layer4.0.bn1.num_batches_tracked []",
    "layer4.0.conv2.weight [512,512,3,3]",
    "layer4.0.bn2.weight [512]",
    "layer4.0.bn2.bias [512]",
    "layer4.0.bn2.running_mean [512]",
    "layer4.0.bn2.running_var [512]",
    "layer4.0.bn2.num_batches_tracked []",
    "layer4.0.downsample.0.weight [512,256,1,1]",
    "layer4.0.downsample.1.weight [512]",
    "layer4.0.downsample.1.bias [512]",
    "layer4.0.downsample.1.running_mean [512]",
    "layer4.0.downsample.1.running_var [512]",
    "layer4.0.downsample.1.num_batches_tracked []",
    "layer4.1.conv1.weight [512,512,3,3]",
    "layer4.1.bn1.weight [512]",
    "layer4.1.bn1.bias [512]",
    "layer4.1.bn1.running_mean [512]",
    "layer4.1.bn1.running_var [512]",
    "layer4.1.bn1.num_batches_tracked []",
    "layer4.1.conv2.weight [512,512,3,3]",
    "layer4.1.bn2.weight [512]",
    "layer4.1.bn2.bias [512]",
    "layer4.1.bn2.running_mean [512]",
    "layer4.1.bn2.running_var [512]",
    "layer4.1.bn2.num_batches_tracked []",
};
// clang-format on
}  // namespace

TEST_CASE("names: resnet18 state dict matches torchvision key for key, in order, with shapes") {
  ResNet resnet({18, 1, 64, 4});
  CHECK(keys_with_shapes(resnet) == kResnet18Keys);
  CHECK(resnet.absent_checkpoint_prefixes() == std::vector<std::string>{"fc."});
}

TEST_CASE("names: ResNet/ResNeXt parameter counts and grouped shapes match torchvision (without fc)") {
  struct Case {
    ResNetOptions options;
    int64_t parameters;
    Shape layer1_conv2;
  };
  // (resnet50 23,508,032 and resnext101_32x8d 86,742,336 are left out: building them takes seconds.)
  for (const Case& c :
       {Case{{34, 1, 64, 4}, 21284672, {64, 64, 3, 3}}, Case{{50, 32, 4, 4}, 22979904, {128, 4, 3, 3}}}) {
    ResNet resnet(c.options);
    INFO("depth " << c.options.depth << " groups " << c.options.groups);
    CHECK(resnet.num_parameters() == c.parameters);
    CHECK(resnet.submodule("layer1.0.conv2").named_parameters()[0].second.shape() == c.layer1_conv2);
  }
  ResNet trunk({101, 32, 8, 2});  // the paper's trunk: layer1 and layer2 of ResNeXt-101 32x8d
  CHECK(trunk.submodule("layer1.0.conv2").named_parameters()[0].second.shape() == Shape{256, 8, 3, 3});
  CHECK(trunk.stage_channels(2) == 512);
  CHECK(trunk.absent_checkpoint_prefixes() == std::vector<std::string>{"fc.", "layer3.", "layer4."});
}

TEST_CASE("names: DINOv2 ViT state dict matches the official key list") {
  VitOptions o = VitOptions::dinov2(8, 2, 2, 1);
  o.patch = 2;
  o.img_size = 6;
  VisionTransformer vit(o);
  std::vector<std::string> expected = {"cls_token [1,1,8]",
                                       "pos_embed [1,10,8]",
                                       "register_tokens [1,1,8]",
                                       "mask_token [1,8]",
                                       "patch_embed.proj.weight [8,3,2,2]",
                                       "patch_embed.proj.bias [8]"};
  for (const std::string b : {"blocks.0.", "blocks.1."})
    for (const char* k :
         {"norm1.weight [8]", "norm1.bias [8]", "attn.qkv.weight [24,8]", "attn.qkv.bias [24]",
          "attn.proj.weight [8,8]", "attn.proj.bias [8]", "ls1.gamma [8]", "norm2.weight [8]", "norm2.bias [8]",
          "mlp.fc1.weight [32,8]", "mlp.fc1.bias [32]", "mlp.fc2.weight [8,32]", "mlp.fc2.bias [8]", "ls2.gamma [8]"})
      expected.push_back(b + k);
  expected.push_back("norm.weight [8]");
  expected.push_back("norm.bias [8]");
  CHECK(keys_with_shapes(vit) == expected);
  // ViT-S/14 as the hub builds it: 22,056,576 parameters (pos_embed for 518 / 14 = 37 x 37 patches).
  CHECK(VisionTransformer(VitOptions::dinov2(384, 12, 6)).num_parameters() == 22056576);
}
