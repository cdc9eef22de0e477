#pragma once
// Encoder blocks of the JSON configs (SPEC §3), also read by `rag6d forward`:
//   {"arch": "dinov2", "embed_dim": 384, "depth": 12, "heads": 6, "patch": 14, "mlp_ratio": 4.0,
//    "registers": 0, "img_size": 518, "weights": null}
//   {"arch": "resnet", "depth": 18|34|50|101|152, "groups": 1, "width_per_group": 64, "stages": 4,
//    "weights": null}
// Every key but "arch" is optional with the default shown (dinov2: ViT-S/14; resnet: resnet18);
// `img_size` is the pretraining resolution that sizes pos_embed (518 for the hub models) and
// `stages` how many ResNet stages are built. An unknown key or a wrongly typed value is an error
// naming the key and the file. `weights` (a safetensors file from tools/convert_weights.py) is
// relative to the JSON file; null means random initialisation.
#include <iosfwd>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>

#include "nn/feature_extractor.h"
#include "nn/resnet.h"
#include "nn/vit.h"

namespace rag6d::nn {

struct EncoderConfig {
  std::string arch;      // "dinov2" or "resnet"
  VitOptions vit;        // when arch == "dinov2"
  ResNetOptions resnet;  // when arch == "resnet"
  std::string weights;   // resolved path; empty = random initialisation
};

// `source` is the JSON file the block came from: it names errors and anchors `weights`.
EncoderConfig parse_encoder_config(const nlohmann::json& block, const std::string& source);

// Builds the encoder and loads its weights strictly (ResNet: the classifier `fc.*` and stages not
// built are ignored). Without weights, writes a one-line warning to `warnings` (when given).
std::shared_ptr<FeatureExtractor> build_encoder(const EncoderConfig& config, std::ostream* warnings);

}  // namespace rag6d::nn
