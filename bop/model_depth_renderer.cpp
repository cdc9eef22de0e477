#include "bop/model_depth_renderer.h"

#include <stdexcept>
#include <string>

namespace rag6d::bop {

ModelDepthRenderer::ThreadRenderer& ModelDepthRenderer::for_this_thread() {
  std::lock_guard<std::mutex> lock(mutex_);
  std::unique_ptr<ThreadRenderer>& slot = renderers_[std::this_thread::get_id()];
  if (!slot) {
    slot = std::make_unique<ThreadRenderer>();
    for (const auto& [obj_id, mesh] : meshes_) slot->handles[obj_id] = slot->renderer.upload(mesh);
  }
  return *slot;
}

cv::Mat ModelDepthRenderer::render(int obj_id, const Pose& pose, const Intrinsics& intrinsics) {
  ThreadRenderer& r = for_this_thread();
  const auto it = r.handles.find(obj_id);
  if (it == r.handles.end()) throw std::runtime_error("no mesh loaded for obj_id " + std::to_string(obj_id));
  RenderOptions options;
  options.rgb = false;
  options.labels = false;
  options.depth = true;
  return r.renderer.render(intrinsics, it->second, pose, options).depth;
}

}  // namespace rag6d::bop
