#include "nn/encoder_config.h"

#include <filesystem>
#include <ostream>
#include <set>
#include <stdexcept>

#include "nn/state_dict.h"

namespace rag6d::nn {

namespace {
using nlohmann::json;

[[noreturn]] void fail(const std::string& source, const std::string& key, const std::string& message) {
  throw std::runtime_error(source + ": encoder key \"" + key + "\": " + message);
}

int64_t get_int(const json& block, const std::string& key, int64_t fallback, const std::string& source) {
  if (!block.contains(key)) return fallback;
  const json& v = block.at(key);
  if (!v.is_number_integer()) fail(source, key, "expected an integer, got " + v.dump());
  return v.get<int64_t>();
}

double get_double(const json& block, const std::string& key, double fallback, const std::string& source) {
  if (!block.contains(key)) return fallback;
  const json& v = block.at(key);
  if (!v.is_number()) fail(source, key, "expected a number, got " + v.dump());
  return v.get<double>();
}

void reject_unknown_keys(const json& block, const std::set<std::string>& known, const std::string& source) {
  for (const auto& item : block.items())
    if (!known.count(item.key())) {
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      fail(source, item.key(), "unknown key (expected one of " + list + ")");
    }
}

std::string resolve_weights(const json& block, const std::string& source) {
  if (!block.contains("weights") || block.at("weights").is_null()) return "";
  const json& v = block.at("weights");
  if (!v.is_string() || v.get<std::string>().empty())
    fail(source, "weights", "expected a path or null, got " + v.dump());
  const std::filesystem::path p(v.get<std::string>());
  return p.is_absolute() ? p.string() : (std::filesystem::path(source).parent_path() / p).string();
}

int to_int(int64_t v, const std::string& source, const std::string& key) {
  if (v <= 0 || v > (1 << 20)) fail(source, key, "expected a positive integer, got " + std::to_string(v));
  return static_cast<int>(v);
}
}  // namespace

EncoderConfig parse_encoder_config(const json& block, const std::string& source) {
  if (!block.is_object()) throw std::runtime_error(source + ": an encoder block must be a JSON object");
  if (!block.contains("arch") || !block.at("arch").is_string())
    fail(source, "arch", "missing or not a string (expected \"dinov2\" or \"resnet\")");
  EncoderConfig c;
  c.arch = block.at("arch").get<std::string>();
  if (c.arch == "dinov2") {
    reject_unknown_keys(
        block, {"arch", "embed_dim", "depth", "heads", "patch", "mlp_ratio", "registers", "img_size", "weights"},
        source);
    const int64_t registers = get_int(block, "registers", 0, source);
    if (registers < 0) fail(source, "registers", "must be >= 0");
    c.vit = VitOptions::dinov2(to_int(get_int(block, "embed_dim", 384, source), source, "embed_dim"),
                               to_int(get_int(block, "depth", 12, source), source, "depth"),
                               to_int(get_int(block, "heads", 6, source), source, "heads"), registers);
    c.vit.patch = to_int(get_int(block, "patch", 14, source), source, "patch");
    c.vit.img_size = to_int(get_int(block, "img_size", 518, source), source, "img_size");
    c.vit.mlp_ratio = get_double(block, "mlp_ratio", 4.0, source);
    if (c.vit.embed_dim % c.vit.heads) fail(source, "heads", "must divide embed_dim");
    if (c.vit.img_size % c.vit.patch) fail(source, "img_size", "must be a multiple of patch");
  } else if (c.arch == "resnet") {
    reject_unknown_keys(block, {"arch", "depth", "groups", "width_per_group", "stages", "weights"}, source);
    c.resnet.depth = to_int(get_int(block, "depth", 18, source), source, "depth");
    c.resnet.groups = to_int(get_int(block, "groups", 1, source), source, "groups");
    c.resnet.width_per_group = to_int(get_int(block, "width_per_group", 64, source), source, "width_per_group");
    c.resnet.stages = to_int(get_int(block, "stages", 4, source), source, "stages");
    if (c.resnet.depth != 18 && c.resnet.depth != 34 && c.resnet.depth != 50 && c.resnet.depth != 101 &&
        c.resnet.depth != 152)
      fail(source, "depth", "expected 18, 34, 50, 101 or 152");
    if (c.resnet.stages > 4) fail(source, "stages", "expected 1..4");
    if (c.resnet.depth < 50 && (c.resnet.groups != 1 || c.resnet.width_per_group != 64))
      fail(source, "groups", "depths 18 and 34 (BasicBlock) need groups 1 and width_per_group 64");
  } else {
    fail(source, "arch", "expected \"dinov2\" or \"resnet\", got \"" + c.arch + "\"");
  }
  c.weights = resolve_weights(block, source);
  return c;
}

std::shared_ptr<FeatureExtractor> build_encoder(const EncoderConfig& config, std::ostream* warnings) {
  std::shared_ptr<FeatureExtractor> encoder;
  LoadOptions options;
  if (config.arch == "dinov2") {
    encoder = std::make_shared<VisionTransformer>(config.vit);
  } else {
    auto resnet = std::make_shared<ResNet>(config.resnet);
    options.ignore_prefixes = resnet->absent_checkpoint_prefixes();
    encoder = resnet;
  }
  if (!config.weights.empty())
    load_state_dict(*encoder, config.weights, options);
  else if (warnings)
    *warnings << "warning: the " << config.arch
              << " encoder has no weights (\"weights\": null): it is randomly initialised, so its features carry "
                 "no pretrained meaning (see docs/weights.md)\n";
  return encoder;
}

}  // namespace rag6d::nn
