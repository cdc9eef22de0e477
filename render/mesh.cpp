#include "render/mesh.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>

#include "core/input_file.h"
#include "render/mesh_readers.h"

namespace rag6d {

std::vector<Eigen::Vector3f> vertex_normals_from_faces(const std::vector<Eigen::Vector3f>& vertices,
                                                       const std::vector<Eigen::Vector3i>& faces) {
  // The cross product's length is twice the triangle area, so summing it weights faces by area.
  std::vector<Eigen::Vector3f> normals(vertices.size(), Eigen::Vector3f::Zero());
  for (const Eigen::Vector3i& f : faces) {
    const Eigen::Vector3f n = (vertices[f[1]] - vertices[f[0]]).cross(vertices[f[2]] - vertices[f[0]]);
    for (int k = 0; k < 3; ++k) normals[f[k]] += n;
  }
  for (Eigen::Vector3f& n : normals)
    if (n.squaredNorm() > 0) n.normalize();
  return normals;
}

namespace {

// Every reader's output goes through here, so all meshes satisfy the same invariants.
void finish(const std::string& path, Mesh* mesh) {
  if (mesh->vertices.empty()) throw std::runtime_error(path + ": the mesh has no vertices");
  // Readers leave normals empty, or zero where a part had none: then all come from the faces.
  const bool complete = mesh->normals.size() == mesh->vertices.size() &&
                        std::none_of(mesh->normals.begin(), mesh->normals.end(),
                                     [](const Eigen::Vector3f& n) { return n.squaredNorm() == 0; });
  if (!complete) mesh->normals = vertex_normals_from_faces(mesh->vertices, mesh->faces);
  for (Eigen::Vector3f& normal : mesh->normals)
    if (normal.squaredNorm() > 0) normal.normalize();
}

std::string lower_extension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

}  // namespace

Mesh load_mesh(const std::string& path) {
  check_input_file(path);
  const std::string ext = lower_extension(path);
  Mesh mesh = ext == ".ply"                       ? detail::read_ply(path)
              : (ext == ".gltf" || ext == ".glb") ? detail::read_gltf(path)
                                                  : detail::read_with_assimp(path);
  finish(path, &mesh);
  return mesh;
}

}  // namespace rag6d
