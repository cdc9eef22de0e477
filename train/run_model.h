#pragma once
// The network of a run config with its knowledge bases, as training and inference build it: the
// frozen ViT first, then the knowledge bases checked against that ViT's fingerprint, then the model.
#include <map>
#include <memory>

#include "models/rag6d_model.h"
#include "train/run_config.h"

namespace rag6d {

struct RunModel {
  std::map<int, KnowledgeBase> knowledge;  // by obj_id (ids only for the SurfEmb variant)
  std::shared_ptr<Rag6dModel> model;
};

// Throws naming the file when a knowledge base is missing or stale.
RunModel build_run_model(const LoadedConfig& config);

}  // namespace rag6d
