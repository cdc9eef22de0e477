#pragma once
// A triangle mesh as the renderer and the evaluation need it, and the one entry point that loads it.
// Units are kept as in the file (BOP models: millimetres; glTF: metres by that format's definition).
#include <Eigen/Core>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

namespace rag6d {

struct Mesh {
  std::vector<Eigen::Vector3f> vertices;  // model coordinates, file units (BOP: mm)
  std::vector<Eigen::Vector3f> normals;   // one unit normal per vertex: from the file, else area-weighted
                                          // from the faces (also when the file has zero normals)
  std::vector<Eigen::Vector3f> colors;    // one RGB colour per vertex in [0, 1]; empty when the file has none
  std::vector<Eigen::Vector2f> uvs;       // one texture coordinate per vertex; empty when untextured.
                                          // OpenGL/PLY convention: v = 0 is the bottom row of the image.
  std::string texture_path;               // absolute path of the texture image; empty when untextured
  cv::Mat texture;                        // the texture image, 8-bit BGR as cv::imread gives it
  std::vector<Eigen::Vector3i> faces;     // triangles, counter-clockwise seen from outside

  bool has_colors() const { return !colors.empty(); }
  bool has_texture() const { return !uvs.empty() && !texture.empty(); }
};

// Loads a mesh by file extension: .ply with our own reader (BOP PLY, ascii or binary), .gltf/.glb
// with tinygltf, anything else (.obj, .stl, .off, ...) with assimp. Polygons are triangulated; a
// multi-part file is merged into one mesh with the node transforms applied. Throws
// std::runtime_error naming the file and what is wrong.
Mesh load_mesh(const std::string& path);

// Area-weighted vertex normals from the faces (used when a file has no normals).
std::vector<Eigen::Vector3f> vertex_normals_from_faces(const std::vector<Eigen::Vector3f>& vertices,
                                                       const std::vector<Eigen::Vector3i>& faces);

}  // namespace rag6d
