#include "render/ply_writer.h"

#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <ostream>
#include <stdexcept>

#include "core/atomic_file.h"

namespace rag6d {

namespace {
template <class T>
void put(std::ostream& out, T value) {
  static_assert(std::is_arithmetic_v<T>);
  out.write(reinterpret_cast<const char*>(&value), sizeof(T));  // x86: little-endian already
}

uint8_t to_byte(float c) { return static_cast<uint8_t>(std::lround(std::clamp(c, 0.0f, 1.0f) * 255.0f)); }
}  // namespace

void save_ply(const std::string& path, const Mesh& mesh) {
  const size_t n = mesh.vertices.size();
  const bool colored = mesh.has_colors(), textured = mesh.has_texture();
  if (!mesh.normals.empty() && mesh.normals.size() != n)
    throw std::invalid_argument(path + ": mesh has " + std::to_string(mesh.normals.size()) + " normals for " +
                                std::to_string(n) + " vertices");
  if ((colored && mesh.colors.size() != n) || (!mesh.uvs.empty() && mesh.uvs.size() != n))
    throw std::invalid_argument(path + ": per-vertex colours or uvs do not match the vertex count");
  for (const auto& f : mesh.faces)
    if (f.minCoeff() < 0 || static_cast<size_t>(f.maxCoeff()) >= n)
      throw std::invalid_argument(path + ": a face refers to a vertex out of range");

  std::string texture_name;
  if (textured) {
    const std::filesystem::path p(path);
    texture_name = p.stem().string() + ".png";
    const std::string texture_path = (p.parent_path() / texture_name).string();
    if (!cv::imwrite(texture_path, mesh.texture)) throw std::runtime_error(texture_path + ": cannot write texture");
  }
  const std::vector<Eigen::Vector3f> normals =
      mesh.normals.empty() ? vertex_normals_from_faces(mesh.vertices, mesh.faces) : mesh.normals;

  write_file_atomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\n";
    if (textured) out << "comment TextureFile " << texture_name << "\n";
    out << "element vertex " << n << "\n"
        << "property float x\nproperty float y\nproperty float z\n"
        << "property float nx\nproperty float ny\nproperty float nz\n";
    if (colored) out << "property uchar red\nproperty uchar green\nproperty uchar blue\n";
    if (textured) out << "property float texture_u\nproperty float texture_v\n";
    out << "element face " << mesh.faces.size() << "\nproperty list uchar int vertex_indices\nend_header\n";
    for (size_t i = 0; i < n; ++i) {
      for (int k = 0; k < 3; ++k) put(out, mesh.vertices[i][k]);
      for (int k = 0; k < 3; ++k) put(out, normals[i][k]);
      if (colored)
        for (int k = 0; k < 3; ++k) put(out, to_byte(mesh.colors[i][k]));
      if (textured)
        for (int k = 0; k < 2; ++k) put(out, mesh.uvs[i][k]);
    }
    for (const auto& f : mesh.faces) {
      put<uint8_t>(out, 3);
      for (int k = 0; k < 3; ++k) put<int32_t>(out, f[k]);
    }
  });
}

}  // namespace rag6d
