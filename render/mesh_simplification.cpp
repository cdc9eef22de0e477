#include "render/mesh_simplification.h"

#include <meshoptimizer.h>

#include <stdexcept>
#include <string>

namespace rag6d {

SimplifiedMesh simplify_mesh(const Mesh& mesh, double max_error) {
  SimplifiedMesh out{mesh, 0};
  if (max_error <= 0 || mesh.faces.empty()) return out;
  std::vector<unsigned int> indices;
  indices.reserve(3 * mesh.faces.size());
  for (const Eigen::Vector3i& f : mesh.faces)
    for (int k = 0; k < 3; ++k) {
      if (f[k] < 0 || static_cast<size_t>(f[k]) >= mesh.vertices.size())
        throw std::invalid_argument("simplify_mesh: face vertex " + std::to_string(f[k]) + " out of range for " +
                                    std::to_string(mesh.vertices.size()) + " vertices");
      indices.push_back(static_cast<unsigned int>(f[k]));
    }
  const float* positions = mesh.vertices.front().data();
  const size_t stride = sizeof(Eigen::Vector3f);
  // meshoptimizer's errors are relative to the mesh's extent.
  const float scale = meshopt_simplifyScale(positions, mesh.vertices.size(), stride);
  std::vector<unsigned int> kept(indices.size());
  float relative_error = 0;
  const size_t count = meshopt_simplify(kept.data(), indices.data(), indices.size(), positions, mesh.vertices.size(),
                                        stride, /*target_index_count=*/0, static_cast<float>(max_error / scale),
                                        /*options=*/0, &relative_error);
  out.mesh.faces.clear();
  for (size_t i = 0; i + 2 < count; i += 3)
    out.mesh.faces.emplace_back(static_cast<int>(kept[i]), static_cast<int>(kept[i + 1]),
                                static_cast<int>(kept[i + 2]));
  out.error = static_cast<double>(relative_error) * scale;
  return out;
}

}  // namespace rag6d
