#pragma once
// Depth images of dataset models for VSD, safe to call from many threads: each thread gets its own
// OSMesa renderer (a GL context is current in one thread only) with every model uploaded once.
#include <map>
#include <memory>
#include <mutex>
#include <thread>

#include "render/camera.h"
#include "render/mesh.h"
#include "render/renderer.h"

namespace rag6d::bop {

class ModelDepthRenderer {
 public:
  explicit ModelDepthRenderer(std::map<int, Mesh> meshes) : meshes_(std::move(meshes)) {}

  // CV_32F depth (mm, 0 = background) of object `obj_id` at `pose`, image size from `intrinsics`.
  cv::Mat render(int obj_id, const Pose& pose, const Intrinsics& intrinsics);

 private:
  struct ThreadRenderer {
    Renderer renderer;
    std::map<int, MeshHandle> handles;
  };
  ThreadRenderer& for_this_thread();

  const std::map<int, Mesh> meshes_;
  std::mutex mutex_;
  std::map<std::thread::id, std::unique_ptr<ThreadRenderer>> renderers_;
};

}  // namespace rag6d::bop
