#pragma once
// The knowledge bases of a run: built by `rag6d kb` from the dataset's CAD models with the run's
// frozen ViT, stored one safetensors file per object in the config's kb.out folder, and loaded by
// training and inference, which refuse a KB made by another encoder, from renders under another
// model.input_normalization, or with another point count.
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "models/knowledge_base.h"
#include "nn/vit.h"
#include "train/run_config.h"

namespace rag6d {

// The objects of a run: dataset.obj_ids, or every object of the dataset's models_info.json.
std::vector<int> run_object_ids(const LoadedConfig& config);
std::string run_models_dir(const LoadedConfig& config);
std::string run_kb_dir(const LoadedConfig& config);
// The CAD model file of object obj_id: "<models dir>/obj_000001.ply".
std::string run_model_path(const LoadedConfig& config, int obj_id);

struct KnowledgeBaseBuildReport {
  int built = 0, up_to_date = 0;
};

// Builds (or, unless `force`, keeps when up to date) the KB of every run object. `progress` is
// called after each object with (done, total, obj_id, status).
KnowledgeBaseBuildReport build_run_knowledge_bases(
    const LoadedConfig& config, nn::VisionTransformer& vit, bool force,
    const std::function<void(int, int, int, const std::string&)>& progress = {});

// Loads every run object's KB; throws naming the file when one is missing or stale (another
// encoder fingerprint, another input normalisation, another point count or feature width).
std::map<int, KnowledgeBase> load_run_knowledge_bases(const LoadedConfig& config, const std::string& encoder,
                                                      int64_t feature_width);

}  // namespace rag6d
