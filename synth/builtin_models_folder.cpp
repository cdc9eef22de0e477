#include "synth/builtin_models_folder.h"

#include "bop/bop_dataset.h"
#include "core/atomic_file.h"
#include "render/ply_writer.h"

namespace rag6d {

BuiltinModelsFolder write_builtin_models(const std::string& models_dir, int resolution) {
  create_output_folder(models_dir, "the models folder");
  BuiltinModelsFolder folder;
  folder.objects = builtin_objects(resolution);
  for (const BuiltinObject& obj : folder.objects) {
    save_ply(models_dir + "/obj_" + bop::six_digits(obj.id) + ".ply", obj.mesh);
    folder.info[obj.id] = bop::compute_model_info(obj.mesh.vertices);
  }
  bop::write_models_info(models_dir + "/models_info.json", folder.info);
  return folder;
}

}  // namespace rag6d
