#pragma once
// What `rag6d pretrain` and `rag6d kb-check` share: the run's ViT (refusing configs without one)
// and the CAD models it is pretrained or checked on.
#include <string>
#include <vector>

#include "render/mesh.h"
#include "train/run_config.h"

namespace rag6d::cli {

// Throws naming the config when its model has no ViT (model.variant "surfemb") or the crop is not
// a multiple of the ViT's patch.
void require_vit(const LoadedConfig& config, const std::string& command);

struct ViewObjects {
  std::string models_dir;
  std::vector<int> obj_ids;
  std::vector<Mesh> meshes;  // meshes[i] is object obj_ids[i]
};

// The objects of the config (dataset.obj_ids, or all of models_info.json) from `models_dir`, or from
// the config's dataset models folder when it is empty.
ViewObjects load_view_objects(const LoadedConfig& config, const std::string& models_dir);

}  // namespace rag6d::cli
