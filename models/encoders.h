#pragma once
// The image encoders built from their config blocks (models/model_config.h): the frozen DINOv2
// ViT, the trainable ResNet trunk and the global ResNet. Pretrained weights load from safetensors
// with the original PyTorch names (tools/convert_weights.py); without them an encoder keeps a
// seeded random initialisation (the method then has no pretrained prior), which
// random_encoders_warning names for the program to print.
#include <memory>
#include <string>
#include <vector>

#include "models/model_config.h"
#include "nn/resnet.h"
#include "nn/vit.h"

namespace rag6d {

// `base_dir` resolves a relative weights path (the folder of the config file). The random
// initialisation is the same in every process (fixed seed), so a knowledge base built with a
// random ViT matches the ViT of a later training run.
std::shared_ptr<nn::VisionTransformer> make_vit(const VitConfig& config, const std::string& base_dir);
// `stages` = 2 builds stem, layer1, layer2 only (the trunk up to stride 8).
std::shared_ptr<nn::ResNet> make_resnet(const ResNetConfig& config, int stages, const std::string& base_dir);

// The warning for the encoders of `config` without pretrained weights ("weights": null), which
// start from the seeded random initialisation; empty when there are none. `frozen_only`: only the
// frozen ViT counts (building knowledge bases, or inference with a trained checkpoint, whose trunk
// and global encoder hold trained weights).
std::string random_encoders_warning(const ModelConfig& config, bool frozen_only);
// The same warning for the encoders named ("the ResNet-18 trunk"); empty for none.
std::string random_weights_warning(const std::vector<std::string>& names);
// "DINOv2 ViT (64-d, 2 blocks)", "ResNet-18", "ResNet-101 (32x8d)".
std::string encoder_name(const VitConfig& config);
std::string encoder_name(const ResNetConfig& config);

// One encoder block ({"arch": "dinov2", ...} or {"arch": "resnet", ...}, SPEC §3) on its own, as
// `rag6d forward` and the Python module take it: parsed strictly (ConfigError naming `where` and
// the key), then built as the run configs build it, a ResNet with all four stages.
struct EncoderBlock {
  std::string arch;
  VitConfig vit;
  ResNetConfig resnet;
};
EncoderBlock parse_encoder_block(const nlohmann::json& block, const std::string& where);
std::shared_ptr<nn::FeatureExtractor> make_encoder(const EncoderBlock& block, const std::string& base_dir);

// A fingerprint of a module's weights (names, shapes and values), stored with a knowledge base so
// that a KB built with another encoder is detected.
std::string weights_fingerprint(const nn::Module& module);

}  // namespace rag6d
