#pragma once
// Offscreen OpenGL rendering of meshes with the exact pinhole camera of render/camera.h (OSMesa,
// software llvmpipe, no display needed). One Renderer owns one GL context; upload each mesh once
// and render it at any pose, alone or with others (occlusion by the depth test).
#include <Eigen/Core>
#include <memory>
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "render/camera.h"
#include "render/mesh.h"

namespace rag6d {

// A point light in camera coordinates (mm); the default is a head light at the camera centre.
struct Light {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d color = Eigen::Vector3d::Ones();
};

struct Lighting {
  bool phong = true;  // false: unlit (the surface colour as is)
  double ambient = 0.35, diffuse = 0.65, specular = 0.15, shininess = 16;
  std::vector<Light> lights = {Light{}};
};

enum class ObjectCoords {
  Normalized,   // (x - sphere centre) / sphere radius, in [-1, 1] (SPEC: object coordinates)
  Millimetres,  // model coordinates as in the mesh file
};

struct RenderOptions {
  double near_mm = 10, far_mm = 10000;
  Lighting lighting;
  ObjectCoords object_coords = ObjectCoords::Normalized;
  cv::Vec3b background_bgr = {0, 0, 0};
  // Which images to read back (reading is a large part of the cost).
  bool rgb = true, depth = true, coords = false, normals = false, labels = true;
};

struct MeshHandle {
  int index = -1;
};

struct TextureHandle {
  int index = -1;  // -1: none
};

// One object in a frame: which mesh, where (model to camera), and its object id for `object_ids`.
// `texture`, when given, replaces the mesh's own texture or colours (the mesh needs uvs), so that one
// mesh can be drawn with any of many textures uploaded once.
struct RenderInstance {
  RenderInstance() = default;
  RenderInstance(MeshHandle mesh, const Pose& pose, int object_id = 0, TextureHandle texture = {})
      : mesh(mesh), pose(pose), object_id(object_id), texture(texture) {}

  MeshHandle mesh;
  Pose pose;
  int object_id = 0;
  TextureHandle texture;
};

// Images of one frame, each height x width of the intrinsics, empty when not requested.
struct RenderOutput {
  cv::Mat rgb;         // CV_8UC3, BGR (cv::imwrite order)
  cv::Mat depth;       // CV_32F, camera z in mm, 0 where no surface
  cv::Mat coords;      // CV_32FC3, object coordinates (x, y, z) of the visible surface, 0 where none
  cv::Mat normals;     // CV_32FC3, unit surface normal in camera coordinates, 0 where none
  cv::Mat labels;      // CV_32S, 1 + index of the visible instance, 0 where none
  cv::Mat object_ids;  // CV_32S, object_id of the visible instance, 0 where none (with labels)

  // Visible mask (CV_8U, 255 inside) of instance `index` in the list given to render().
  cv::Mat mask(int index) const;
};

class Renderer {
 public:
  Renderer();  // creates the OSMesa context; throws std::runtime_error when that is impossible
  ~Renderer();
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;

  // The GL implementation, e.g. "llvmpipe (LLVM 15.0.6, 256 bits), 4.5 (Core Profile) Mesa 22.3.6".
  std::string backend() const;

  // Copies the mesh to the GL context (vertex data, texture); the Mesh need not outlive this.
  MeshHandle upload(const Mesh& mesh);
  // Copies a CV_8UC3 (BGR) image to the GL context as a repeating, mipmapped texture.
  TextureHandle upload_texture(const cv::Mat& bgr);

  RenderOutput render(const Intrinsics& camera, const std::vector<RenderInstance>& instances,
                      const RenderOptions& options = {});
  RenderOutput render(const Intrinsics& camera, MeshHandle mesh, const Pose& pose, const RenderOptions& options = {}) {
    return render(camera, {RenderInstance{mesh, pose, 0}}, options);
  }

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace rag6d
