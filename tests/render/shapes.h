#pragma once
// Small analytic meshes for the renderer tests.
#include <Eigen/Geometry>

#include "render/mesh.h"

namespace rag6d::test {

// An axis-aligned box centred at the origin with flat faces (4 own vertices per face, so normals are
// the face normals) and one colour.
inline Mesh box_mesh(const Eigen::Vector3f& size, const Eigen::Vector3f& color = {0.8f, 0.4f, 0.2f}) {
  Mesh mesh;
  const Eigen::Vector3f h = size / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (int sign : {-1, 1}) {
      Eigen::Vector3f n = Eigen::Vector3f::Zero();
      n[axis] = static_cast<float>(sign);
      const Eigen::Vector3f u = Eigen::Vector3f::Unit((axis + 1) % 3), v = Eigen::Vector3f::Unit((axis + 2) % 3);
      const int first = static_cast<int>(mesh.vertices.size());
      for (const auto& [a, b] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
        mesh.vertices.push_back((n + a * u + b * v).cwiseProduct(h));
        mesh.normals.push_back(n);
        mesh.colors.push_back(color);
      }
      mesh.faces.emplace_back(first, first + 1, first + 2);
      mesh.faces.emplace_back(first, first + 2, first + 3);
    }
  return mesh;
}

}  // namespace rag6d::test
