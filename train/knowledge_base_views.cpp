#include "train/knowledge_base_views.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include <opencv2/imgproc.hpp>

#include "render/mesh_geometry.h"
#include "render/view_sampling.h"

namespace rag6d {

namespace {

// An 8-bit BGR render as CV_32FC3 RGB in [0, 1].
cv::Mat rgb01(const cv::Mat& bgr) {
  cv::Mat rgb, out;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(out, CV_32FC3, 1.0 / 255);
  return out;
}

}  // namespace

KnowledgeBaseViews render_knowledge_base_views(const Mesh& mesh, const std::vector<Eigen::Vector3f>& points, int S,
                                               int view_level, Renderer& renderer,
                                               const KnowledgeBaseViewOptions& options) {
  const BoundingSphere sphere = bounding_sphere(mesh.vertices);
  const double object_diameter = diameter(mesh.vertices);
  const int n = static_cast<int>(points.size());
  const Intrinsics camera{static_cast<double>(S), static_cast<double>(S), (S - 1) / 2.0, (S - 1) / 2.0, S, S};
  const double distance = distance_to_fit(object_diameter, camera, options.view_fill);
  const double tolerance = options.depth_tolerance * object_diameter;
  const MeshHandle handle = renderer.upload(mesh);
  RenderOptions render_options;
  render_options.rgb = render_options.depth = true;
  render_options.labels = false;
  render_options.lighting.phong = options.shaded;

  KnowledgeBaseViews out;
  std::vector<int> seen(n, 0);
  for (const Pose& pose : sample_view_poses(sphere.center, distance, view_level)) {
    const RenderOutput view = renderer.render(camera, handle, pose, render_options);
    std::vector<int> visible;
    std::vector<cv::Point> pixels;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p = pose.apply(points[i].cast<double>());
      if (p.z() <= 0) continue;
      const Eigen::Vector2d uv = camera.project(p);
      const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
      if (u < 0 || v < 0 || u >= S || v >= S) continue;
      const float depth = view.depth.at<float>(v, u);
      if (depth <= 0 || std::abs(depth - p.z()) > tolerance) continue;  // hidden in this view
      visible.push_back(i);
      pixels.emplace_back(u, v);
      ++seen[i];
    }
    if (visible.empty()) continue;
    out.images.push_back(rgb01(view.rgb));
    out.points.push_back(std::move(visible));
    out.pixels.push_back(std::move(pixels));
  }
  out.views_seen_min = n ? *std::min_element(seen.begin(), seen.end()) : 0;
  out.feature_source.assign(n, -1);
  for (int i = 0; i < n; ++i) {
    if (seen[i]) {
      out.feature_source[i] = i;
      continue;
    }
    double best = std::numeric_limits<double>::max();
    for (int j = 0; j < n; ++j) {
      if (!seen[j]) continue;
      const double d = (points[i] - points[j]).squaredNorm();
      if (d < best) {
        best = d;
        out.feature_source[i] = j;
      }
    }
  }
  return out;
}

Tensor average_view_features(const KnowledgeBaseViews& views, int D,
                             const std::function<std::vector<float>(size_t view)>& features_of_view) {
  const size_t n = views.feature_source.size();
  std::vector<float> sum(n * D, 0.0f), out(n * D, 0.0f);
  std::vector<int> count(n, 0);
  for (size_t v = 0; v < views.images.size(); ++v) {
    const std::vector<float> features = features_of_view(v);
    if (features.size() != views.points[v].size() * D)
      throw std::logic_error("average_view_features: view " + std::to_string(v) + " gave " +
                             std::to_string(features.size()) + " values for " +
                             std::to_string(views.points[v].size()) + " points of width " + std::to_string(D));
    for (size_t k = 0; k < views.points[v].size(); ++k) {
      const int i = views.points[v][k];
      for (int d = 0; d < D; ++d) sum[static_cast<size_t>(i) * D + d] += features[k * D + d];
      ++count[i];
    }
  }
  for (size_t i = 0; i < n; ++i) {
    const int source = views.feature_source[i];
    if (source < 0) continue;
    const float inv = 1.0f / count[source];
    for (int d = 0; d < D; ++d) out[i * D + d] = sum[static_cast<size_t>(source) * D + d] * inv;
  }
  return from_vector(out, {static_cast<int64_t>(n), D});
}

}  // namespace rag6d
