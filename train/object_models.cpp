#include "train/object_models.h"

#include <filesystem>
#include <stdexcept>

#include "bop/bop_dataset.h"
#include "bop/bop_models_info.h"

namespace rag6d {

std::map<int, ObjectModel> load_object_models(const std::string& models_dir, const std::vector<int>& obj_ids) {
  const std::string info_path = models_dir + "/models_info.json";
  const bop::ModelsInfo info = bop::read_models_info(info_path);
  std::vector<int> ids = obj_ids;
  if (ids.empty())
    for (const auto& entry : info) ids.push_back(entry.first);
  std::map<int, ObjectModel> models;
  for (int obj_id : ids) {
    if (!info.count(obj_id))
      throw std::runtime_error(info_path + ": has no object " + std::to_string(obj_id) + " (dataset.obj_ids)");
    const std::string path = models_dir + "/obj_" + bop::six_digits(obj_id) + ".ply";
    if (!std::filesystem::exists(path))
      throw std::runtime_error(info_path + " lists object " + std::to_string(obj_id) + " but " + path +
                               " does not exist");
    ObjectModel& m = models[obj_id];
    m.mesh = load_mesh(path);
    m.sphere = bounding_sphere(m.mesh.vertices);
  }
  return models;
}

}  // namespace rag6d
