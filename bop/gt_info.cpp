#include "bop/gt_info.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

#include "render/sphere_projection.h"

namespace rag6d {

cv::Mat distance_image(const cv::Mat& depth_mm, const Intrinsics& camera) {
  if (depth_mm.type() != CV_32F) throw std::invalid_argument("distance_image: expected a CV_32F depth image");
  cv::Mat distance(depth_mm.size(), CV_32F);
  for (int v = 0; v < depth_mm.rows; ++v) {
    const float* z = depth_mm.ptr<float>(v);
    float* d = distance.ptr<float>(v);
    const double y = (v - camera.cy) / camera.fy;
    for (int u = 0; u < depth_mm.cols; ++u) {
      const double x = (u - camera.cx) / camera.fx;
      d[u] = static_cast<float>(z[u] * std::sqrt(x * x + y * y + 1));
    }
  }
  return distance;
}

cv::Mat visible_surface_mask(const cv::Mat& scene_distance, const cv::Mat& object_distance, double delta_mm) {
  if (scene_distance.size() != object_distance.size() || scene_distance.type() != CV_32F ||
      object_distance.type() != CV_32F)
    throw std::invalid_argument("visible_surface_mask: expected two CV_32F images of the same size");
  cv::Mat visible(scene_distance.size(), CV_8U);
  for (int v = 0; v < visible.rows; ++v) {
    const float* scene = scene_distance.ptr<float>(v);
    const float* object = object_distance.ptr<float>(v);
    uint8_t* out = visible.ptr<uint8_t>(v);
    for (int u = 0; u < visible.cols; ++u) {
      // float32 difference, as the toolkit subtracts float32 images
      const bool in_front = object[u] - scene[u] <= static_cast<float>(delta_mm);
      out[u] = object[u] > 0 && (in_front || scene[u] == 0) ? 255 : 0;
    }
  }
  return visible;
}

std::array<int, 4> mask_bbox(const cv::Mat& mask) {
  if (cv::countNonZero(mask) == 0) return {-1, -1, -1, -1};
  const cv::Rect r = cv::boundingRect(mask);
  return {r.x, r.y, r.width - 1, r.height - 1};
}

SceneDepth scene_depth(const cv::Mat& depth_mm, const Intrinsics& camera) {
  return {depth_mm, distance_image(depth_mm, camera)};
}

ObjectSilhouette render_silhouette(Renderer& renderer, MeshHandle mesh, const BoundingSphere& sphere, const Pose& pose,
                                   const Intrinsics& camera) {
  const int w = camera.width, h = camera.height;
  // The large canvas of BOP: the image with a margin of one image size on every side.
  cv::Rect window(-w, -h, 3 * w, 3 * h);
  Eigen::Vector2d min, max;
  // a little margin for rasterisation and for float rounding of the vertices
  if (projected_sphere_extent(camera, pose.apply(sphere.center), sphere.radius * 1.001 + 0.01, min, max))
    window &= cv::Rect(cv::Point(static_cast<int>(std::floor(min.x())) - 1, static_cast<int>(std::floor(min.y())) - 1),
                       cv::Point(static_cast<int>(std::ceil(max.x())) + 2, static_cast<int>(std::ceil(max.y())) + 2));
  ObjectSilhouette s;
  s.depth = cv::Mat::zeros(h, w, CV_32F);
  if (window.empty()) return s;
  // The window as a camera of its own: the same focal lengths, the principal point shifted.
  const Intrinsics crop{camera.fx, camera.fy, camera.cx - window.x, camera.cy - window.y, window.width, window.height};
  RenderOptions options;
  options.rgb = false;
  options.labels = false;
  const cv::Mat depth = renderer.render(crop, mesh, pose, options).depth;
  s.px_count_all = cv::countNonZero(depth);
  s.bbox_obj = mask_bbox(depth > 0);
  if (s.bbox_obj[0] >= 0) {
    s.bbox_obj[0] += window.x;
    s.bbox_obj[1] += window.y;
  }
  const cv::Rect inside = window & cv::Rect(0, 0, w, h);
  if (!inside.empty()) depth(inside - window.tl()).copyTo(s.depth(inside));
  return s;
}

GtInstance gt_instance(const ObjectSilhouette& silhouette, const SceneDepth& scene, const Intrinsics& camera,
                       double delta_mm) {
  if (silhouette.depth.size() != scene.depth_mm.size())
    throw std::invalid_argument("gt_instance: the scene depth is " + std::to_string(scene.depth_mm.cols) + "x" +
                                std::to_string(scene.depth_mm.rows) + ", the rendering " +
                                std::to_string(silhouette.depth.cols) + "x" + std::to_string(silhouette.depth.rows));
  const cv::Mat object_distance = distance_image(silhouette.depth, camera);
  GtInstance g;
  g.mask = silhouette.depth > 0;
  g.mask_visib = visible_surface_mask(scene.distance, object_distance, delta_mm);
  bop::GtInfo& info = g.info;
  info.px_count_all = silhouette.px_count_all;
  info.px_count_valid = cv::countNonZero(g.mask & (scene.depth_mm > 0));
  info.px_count_visib = cv::countNonZero(g.mask_visib);
  info.visib_fract = info.px_count_all > 0 ? static_cast<double>(info.px_count_visib) / info.px_count_all : 0.0;
  if (info.px_count_visib > 0) {
    info.bbox_obj = silhouette.bbox_obj;
    info.bbox_visib = mask_bbox(g.mask_visib);
  }
  return g;
}

}  // namespace rag6d
