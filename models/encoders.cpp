#include "models/encoders.h"

#include <filesystem>
#include <sstream>

#include "core/input_file.h"
#include "core/random.h"
#include "nn/state_dict.h"

namespace rag6d {

namespace {
constexpr uint64_t kVitSeed = 0x51e7;
constexpr uint64_t kResNetSeed = 0x7e57;

void load_weights(nn::Module& module, const std::string& path, const std::vector<std::string>& ignore,
                  const std::string& what) {
  nn::LoadOptions options;
  options.strict = true;
  options.ignore_prefixes = ignore;
  const nn::LoadReport report = nn::load_state_dict(module, path, options);
  if (!report.complete()) throw std::runtime_error(path + ": does not fit the " + what + ": " + report.summary());
}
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
  o.img_size = 37 * c.patch;  // DINOv2's pretraining grid (518 / 14 = 37): pos_embed has 1 + 37^2 rows
  default_generator().seed(kVitSeed);
  auto vit = std::make_shared<nn::VisionTransformer>(o);
  if (!c.weights.empty()) load_weights(*vit, resolve_path(c.weights, base_dir), {}, encoder_name(c));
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
  if (!c.weights.empty())
    load_weights(*net, resolve_path(c.weights, base_dir), net->absent_checkpoint_prefixes(), encoder_name(c));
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
