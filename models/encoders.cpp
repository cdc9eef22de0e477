#include "models/encoders.h"

#include <filesystem>
#include <sstream>

#include "core/input_file.h"
#include "core/random.h"
#include "core/safetensors.h"
#include "core/strict_json.h"
#include "nn/state_dict.h"

namespace rag6d {

namespace {
constexpr uint64_t kVitSeed = 0x51e7;
constexpr uint64_t kResNetSeed = 0x7e57;

void load_weights(nn::Module& module, const std::map<std::string, Tensor>& weights, const std::string& path,
                  const std::vector<std::string>& ignore, const std::string& what) {
  nn::LoadOptions options;
  options.strict = true;
  options.ignore_prefixes = ignore;
  const nn::LoadReport report = nn::load_state_dict(module, weights, options, path);
  if (!report.complete()) throw std::runtime_error(path + ": does not fit the " + what + ": " + report.summary());
}

// DINOv2's pretraining grid (518 / 14 = 37), for a random ViT and a checkpoint without a square pos_embed
// (which the strict load then reports).
constexpr int64_t kDefaultVitGrid = 37;
}  // namespace

std::string encoder_name(const VitConfig& c) {
  return "DINOv2 ViT (" + std::to_string(c.embed_dim) + "-d, " + std::to_string(c.depth) + " blocks)";
}

std::string encoder_name(const ResNetConfig& c) {
  return "ResNet-" + std::to_string(c.depth) +
         (c.groups > 1 ? " (" + std::to_string(c.groups) + "x" + std::to_string(c.width_per_group) + "d)" : "");
}

std::shared_ptr<nn::VisionTransformer> make_vit(const VitConfig& c, const std::string& base_dir) {
  nn::VitOptions o = nn::VitOptions::dinov2(c.embed_dim, c.depth, c.heads, c.registers);
  o.patch = c.patch;
  o.mlp_ratio = c.mlp_ratio;
  // The grid pos_embed was trained at is the checkpoint's (1 + grid^2 rows); other input grids are
  // interpolated from it (nn/vit.h).
  const std::string path = c.weights.empty() ? "" : resolve_path(c.weights, base_dir);
  const std::map<std::string, Tensor> weights = path.empty() ? std::map<std::string, Tensor>{} : load_safetensors(path);
  const auto pos_embed = weights.find("pos_embed");
  const int64_t grid = pos_embed == weights.end() ? 0 : nn::pos_embed_grid(pos_embed->second.shape());
  o.img_size = (grid > 0 ? grid : kDefaultVitGrid) * c.patch;
  default_generator().seed(kVitSeed);
  auto vit = std::make_shared<nn::VisionTransformer>(o);
  if (!path.empty()) load_weights(*vit, weights, path, {}, encoder_name(c));
  vit->eval();
  vit->freeze();
  return vit;
}

std::shared_ptr<nn::ResNet> make_resnet(const ResNetConfig& c, int stages, const std::string& base_dir) {
  nn::ResNetOptions o;
  o.depth = c.depth;
  o.groups = c.groups;
  o.width_per_group = c.width_per_group;
  o.stages = stages;
  default_generator().seed(kResNetSeed + static_cast<uint64_t>(c.depth) * 131 + stages);
  auto net = std::make_shared<nn::ResNet>(o);
  if (!c.weights.empty()) {
    const std::string path = resolve_path(c.weights, base_dir);
    load_weights(*net, load_safetensors(path), path, net->absent_checkpoint_prefixes(), encoder_name(c));
  }
  return net;
}

std::string random_encoders_warning(const ModelConfig& c, bool frozen_only) {
  std::vector<std::string> names;
  const bool rag6d = c.variant == "rag6d";
  if (rag6d && c.vit.weights.empty()) names.push_back("the frozen " + encoder_name(c.vit));
  if (!frozen_only && c.trunk.weights.empty()) names.push_back("the " + encoder_name(c.trunk) + " trunk");
  if (!frozen_only && rag6d && c.global.weights.empty()) names.push_back("the global " + encoder_name(c.global));
  return random_weights_warning(names);
}

std::string random_weights_warning(const std::vector<std::string>& names) {
  if (names.empty()) return "";
  std::string list;
  for (size_t i = 0; i < names.size(); ++i)
    list += (i == 0 ? "" : i + 1 == names.size() ? " and " : ", ") + names[i];
  return list + (names.size() > 1 ? " have" : " has") +
         " no pretrained weights (\"weights\": null) and start from a seeded random initialisation; see "
         "docs/weights.md to convert and load real weights";
}

EncoderBlock parse_encoder_block(const nlohmann::json& block, const std::string& where) {
  if (!block.is_object() || !block.contains("arch") || !block.at("arch").is_string())
    throw ConfigError(where + ": expected an encoder block with \"arch\": \"dinov2\" or \"resnet\"");
  EncoderBlock b;
  b.arch = block.at("arch").get<std::string>();
  if (b.arch == "dinov2")
    b.vit = parse_strict<VitConfig>(block, where);
  else if (b.arch == "resnet")
    b.resnet = parse_strict<ResNetConfig>(block, where);
  else
    throw ConfigError(where + ".arch: expected \"dinov2\" or \"resnet\", got \"" + b.arch + "\"");
  return b;
}

std::shared_ptr<nn::FeatureExtractor> make_encoder(const EncoderBlock& b, const std::string& base_dir) {
  if (b.arch == "dinov2") return make_vit(b.vit, base_dir);
  return make_resnet(b.resnet, 4, base_dir);
}

std::string weights_fingerprint(const nn::Module& module) {
  // FNV-1a over names, shapes and the float bits of every value: exact, and cheap next to a forward.
  uint64_t h = 1469598103934665603ull;
  auto mix = [&h](const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) h = (h ^ p[i]) * 1099511628211ull;
  };
  for (const auto& [name, t] : module.state_dict()) {
    mix(name.data(), name.size());
    for (int64_t s : t.shape()) mix(&s, sizeof(s));
    const std::vector<float> v = t.to_floats();
    mix(v.data(), v.size() * sizeof(float));
  }
  std::ostringstream out;
  out << std::hex << h;
  return out.str();
}

}  // namespace rag6d
