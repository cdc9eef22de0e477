#include "train/checkpoint.h"

#include <stdexcept>

#include "core/atomic_file.h"
#include "core/safetensors.h"
#include "nn/state_dict.h"

namespace rag6d {

namespace {
constexpr const char* kFormat = "rag6d-checkpoint-1";
const std::string kModel = "model.", kOptimizer = "optimizer.";

CheckpointInfo info_from(const SafetensorsMetadata& meta, const std::string& path) {
  auto it = meta.find("format");
  if (it == meta.end() || it->second != kFormat)
    throw std::runtime_error(path + ": not a rag6d checkpoint (no '" + std::string(kFormat) + "' format metadata)");
  CheckpointInfo info;
  try {
    info.step = std::stoll(meta.at("step"));
    info.loss = std::stod(meta.at("loss"));
    info.config_json = meta.at("config");
    info.rng_state = meta.at("rng");
  } catch (const std::exception&) {
    throw std::runtime_error(path + ": checkpoint metadata is incomplete (step, loss, config, rng)");
  }
  return info;
}
}  // namespace

void save_checkpoint(const std::string& path, const nn::Module& model, const nn::Optimizer* optimizer,
                     const CheckpointInfo& info) {
  std::map<std::string, Tensor> tensors;
  for (const auto& [name, t] : model.state_dict()) tensors[kModel + name] = t;
  if (optimizer)
    for (const auto& [name, t] : optimizer->state_dict()) tensors[kOptimizer + name] = t;
  remove_stale_temporaries(path);  // of saves interrupted by a kill: they would pile up, each as large as this one
  save_safetensors(path, tensors,
                   {{"format", kFormat},
                    {"step", std::to_string(info.step)},
                    {"loss", std::to_string(info.loss)},
                    {"config", info.config_json},
                    {"rng", info.rng_state}});
}

CheckpointInfo read_checkpoint_info(const std::string& path) {
  SafetensorsMetadata meta;
  load_safetensors(path, &meta);
  return info_from(meta, path);
}

CheckpointInfo load_checkpoint(const std::string& path, nn::Module& model, nn::Optimizer* optimizer) {
  SafetensorsMetadata meta;
  const std::map<std::string, Tensor> tensors = load_safetensors(path, &meta);
  const CheckpointInfo info = info_from(meta, path);
  std::map<std::string, Tensor> model_part, optimizer_part;
  for (const auto& [name, t] : tensors) {
    if (name.rfind(kModel, 0) == 0)
      model_part[name.substr(kModel.size())] = t;
    else if (name.rfind(kOptimizer, 0) == 0)
      optimizer_part[name.substr(kOptimizer.size())] = t;
  }
  nn::LoadOptions strict;
  const nn::LoadReport report = nn::load_state_dict(model, model_part, strict, path);
  if (!report.complete()) throw std::runtime_error(path + ": checkpoint does not fit the model: " + report.summary());
  if (optimizer) {
    if (optimizer_part.empty()) throw std::runtime_error(path + ": checkpoint has no optimizer state to resume from");
    optimizer->load_state_dict(optimizer_part);
  }
  return info;
}

}  // namespace rag6d
