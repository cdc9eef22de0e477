#include "train/run_config.h"

#include <filesystem>

#include "core/input_file.h"
#include "core/strict_json.h"

namespace rag6d {

std::string LoadedConfig::resolve(const std::string& relative) const { return resolve_path(relative, base_dir); }

LoadedConfig load_run_config(const std::string& path) {
  LoadedConfig loaded;
  loaded.path = path;
  loaded.base_dir = std::filesystem::absolute(path).parent_path().string();
  loaded.config = parse_strict<RunConfig>(read_json_file(path), path);
  const RunConfig& c = loaded.config;
  validate_model_config(c.model, c.kb, path);
  auto require = [&](bool ok, const std::string& key, const std::string& what) {
    if (!ok) throw ConfigError(path + ": " + key + ": " + what);
  };
  require(c.train.batch >= 1, "train.batch", "must be at least 1");
  require(c.train.steps >= 0, "train.steps", "must not be negative");
  require(c.train.lr > 0, "train.lr", "must be positive");
  require(c.train.decay_steps >= 0 && c.train.decay_steps <= c.train.steps, "train.decay_steps",
          "must be between 0 (no decay) and train.steps (" + std::to_string(c.train.steps) + ")");
  require(c.train.retrieval_weight >= 0, "train.retrieval_weight", "must not be negative (0 = off)");
  require(c.train.retrieval_weight == 0 || c.model.variant == "rag6d", "train.retrieval_weight",
          "needs model.variant \"rag6d\" (the \"surfemb\" ablation has no retrieval)");
  require(c.train.grad_clip >= 0, "train.grad_clip", "must not be negative (0 = no clipping)");
  require(c.train.n_pos >= 1 && c.train.n_neg >= 1, "train.n_pos/n_neg", "must be at least 1");
  require(c.train.checkpoint_every >= 1 && c.train.log_every >= 1, "train.checkpoint_every/log_every",
          "must be at least 1");
  require(c.dataset.crop_scale > 0, "dataset.crop_scale", "must be positive");
  require(c.train.mask_loss == "l1" || c.train.mask_loss == "bce", "train.mask_loss", "must be \"l1\" or \"bce\"");
  require(c.train.workers >= 1, "train.workers", "must be at least 1");
  require(c.train.validation_images >= 0, "train.validation_images", "must not be negative");
  validate_augment_config(c.train.augmentation, path + ": train.augmentation");
  require(c.infer.hypotheses >= 1 && c.infer.scored >= 1 && c.infer.downsample >= 1, "infer",
          "hypotheses, scored and downsample must be at least 1");
  for (const std::string& e : c.eval.errors)
    require(e == "vsd" || e == "mssd" || e == "mspd", "eval.errors", "unknown error '" + e + "' (vsd, mssd, mspd)");
  return loaded;
}

nlohmann::json default_run_config() { return RunConfig{}; }

}  // namespace rag6d
