#pragma once
// Small analytic meshes for the renderer tests.
#include <Eigen/Geometry>
#include <cmath>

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

// A closed sphere of `rings` latitude bands x `segments` longitudes, every vertex shared (no seam),
// faces counter-clockwise seen from outside.
inline Mesh sphere_mesh(float radius, int rings, int segments) {
  Mesh mesh;
  const float pi = 3.14159265358979f;
  mesh.vertices.push_back({0, 0, radius});
  for (int r = 1; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const float theta = pi * r / rings, phi = 2 * pi * s / segments;
      mesh.vertices.push_back(
          radius * Eigen::Vector3f(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  mesh.vertices.push_back({0, 0, -radius});
  const int south = static_cast<int>(mesh.vertices.size()) - 1;
  auto at = [&](int r, int s) { return 1 + (r - 1) * segments + (s % segments); };
  for (int s = 0; s < segments; ++s) {
    mesh.faces.emplace_back(0, at(1, s), at(1, s + 1));
    for (int r = 1; r + 1 < rings; ++r) {
      mesh.faces.emplace_back(at(r, s), at(r + 1, s), at(r + 1, s + 1));
      mesh.faces.emplace_back(at(r, s), at(r + 1, s + 1), at(r, s + 1));
    }
    mesh.faces.emplace_back(at(rings - 1, s), south, at(rings - 1, s + 1));
  }
  for (const Eigen::Vector3f& v : mesh.vertices) mesh.normals.push_back(v.normalized());
  return mesh;
}

}  // namespace rag6d::test
