#pragma once
// The CAD models of the training objects, loaded once and shared read-only by the data-loading
// threads, each with the bounding sphere that normalises its object coordinates (SPEC §2).
#include <map>
#include <string>
#include <vector>

#include "render/mesh.h"
#include "render/mesh_geometry.h"

namespace rag6d {

struct ObjectModel {
  Mesh mesh;              // millimetres
  BoundingSphere sphere;  // bounding_sphere(mesh.vertices), as the renderer and the knowledge base use

  Eigen::Vector3f normalize(const Eigen::Vector3f& x_mm) const {
    return ((x_mm.cast<double>() - sphere.center) / sphere.radius).cast<float>();
  }
};

// The objects of models_dir/models_info.json (obj_ids empty), or those of obj_ids, which must all be
// listed there. Throws naming the file or the object id at fault.
std::map<int, ObjectModel> load_object_models(const std::string& models_dir, const std::vector<int>& obj_ids);

}  // namespace rag6d
