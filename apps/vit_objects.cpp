#include "apps/vit_objects.h"

#include <stdexcept>

#include "core/input_file.h"
#include "train/knowledge_bases.h"
#include "train/object_models.h"

namespace rag6d::cli {

void require_vit(const LoadedConfig& c, const std::string& command) {
  const ModelConfig& m = c.config.model;
  if (m.variant != "rag6d")
    throw std::runtime_error(c.path + ": model.variant is \"" + m.variant +
                             "\", which has no ViT and no knowledge base: nothing for `rag6d " + command + "` to do");
  if (m.crop % m.vit.patch != 0)
    throw std::runtime_error(c.path + ": model.crop " + std::to_string(m.crop) + " is not a multiple of model.vit.patch " +
                             std::to_string(m.vit.patch));
}

ViewObjects load_view_objects(const LoadedConfig& c, const std::string& models_dir) {
  ViewObjects out;
  out.models_dir = models_dir.empty() ? run_models_dir(c) : models_dir;
  check_input_folder(out.models_dir, "the models folder");
  for (auto& [id, model] : load_object_models(out.models_dir, c.config.dataset.obj_ids)) {
    out.obj_ids.push_back(id);
    out.meshes.push_back(std::move(model.mesh));
  }
  return out;
}

}  // namespace rag6d::cli
