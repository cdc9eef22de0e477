#include "train/knowledge_base_builder.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include <opencv2/imgproc.hpp>

#include "render/mesh_geometry.h"
#include "render/view_sampling.h"
#include "train/pixel_features.h"

namespace rag6d {

namespace {

// An 8-bit BGR render as the CV_32FC3 RGB in [0, 1] that pixel_features reads.
cv::Mat rgb01(const cv::Mat& bgr) {
  cv::Mat rgb, out;
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(out, CV_32FC3, 1.0 / 255);
  return out;
}

}  // namespace

KnowledgeBase build_knowledge_base(const Mesh& mesh, int obj_id, nn::VisionTransformer& vit, const std::string& encoder,
                                   const std::string& input_normalization, const KbConfig& config, Renderer& renderer,
                                   const KnowledgeBaseBuildOptions& options) {
  const BoundingSphere sphere = bounding_sphere(mesh.vertices);
  const double object_diameter = diameter(mesh.vertices);
  const int N = config.points;

  // N well-spread surface points: farthest-point subsampling of a dense area-uniform sample.
  const SurfaceSamples dense = sample_surface(mesh, std::max(20 * N, 20000), options.seed);
  const std::vector<int> chosen = farthest_point_subsample(dense.points, N);
  const int n = static_cast<int>(chosen.size());

  const int S = config.render_size;
  const int D = static_cast<int>(vit.options.embed_dim);
  const Intrinsics camera{static_cast<double>(S), static_cast<double>(S), (S - 1) / 2.0, (S - 1) / 2.0, S, S};
  const double distance = distance_to_fit(object_diameter, camera, options.view_fill);
  const double tolerance = options.depth_tolerance * object_diameter;
  const MeshHandle handle = renderer.upload(mesh);
  RenderOptions render_options;
  render_options.rgb = render_options.depth = true;
  render_options.labels = false;
  render_options.lighting.phong = options.shaded;

  std::vector<float> feature_sum(static_cast<size_t>(n) * D, 0.0f);
  std::vector<int> seen(n, 0);
  for (const Pose& pose : sample_view_poses(sphere.center, distance, config.view_level)) {
    const RenderOutput view = renderer.render(camera, handle, pose, render_options);
    std::vector<int> visible;  // the points this view sees, at `pixels`
    std::vector<cv::Point> pixels;
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector3d p = pose.apply(dense.points[chosen[i]].cast<double>());
      if (p.z() <= 0) continue;
      const Eigen::Vector2d uv = camera.project(p);
      const int u = static_cast<int>(std::lround(uv.x())), v = static_cast<int>(std::lround(uv.y()));
      if (u < 0 || v < 0 || u >= S || v >= S) continue;
      const float depth = view.depth.at<float>(v, u);
      if (depth <= 0 || std::abs(depth - p.z()) > tolerance) continue;  // hidden in this view
      visible.push_back(i);
      pixels.emplace_back(u, v);
    }
    if (visible.empty()) continue;
    const std::vector<float> features = pixel_features(vit, rgb01(view.rgb), pixels, input_normalization);
    for (size_t k = 0; k < visible.size(); ++k) {
      float* sum = &feature_sum[static_cast<size_t>(visible[k]) * D];
      for (int d = 0; d < D; ++d) sum[d] += features[k * D + d];
      ++seen[visible[k]];
    }
  }

  KnowledgeBase kb;
  kb.obj_id = obj_id;
  kb.center[0] = sphere.center.x();
  kb.center[1] = sphere.center.y();
  kb.center[2] = sphere.center.z();
  kb.radius = sphere.radius;
  kb.encoder = encoder;
  kb.input_normalization = input_normalization;
  kb.views_seen_min = *std::min_element(seen.begin(), seen.end());
  std::vector<float> points(3 * n), normals(3 * n), colors(3 * n), features(static_cast<size_t>(n) * D);
  for (int i = 0; i < n; ++i) {
    const int j = chosen[i];
    for (int k = 0; k < 3; ++k) {
      points[3 * i + k] = static_cast<float>((dense.points[j][k] - sphere.center[k]) / sphere.radius);
      normals[3 * i + k] = dense.normals[j][k];
      colors[3 * i + k] = dense.colors[j][k];
    }
  }
  for (int i = 0; i < n; ++i) {
    // An unseen point takes the averaged feature of the nearest seen point.
    int source = i;
    if (!seen[i]) {
      double best = std::numeric_limits<double>::max();
      for (int j = 0; j < n; ++j) {
        if (!seen[j]) continue;
        const double d = (dense.points[chosen[i]] - dense.points[chosen[j]]).squaredNorm();
        if (d < best) {
          best = d;
          source = j;
        }
      }
    }
    const float inv = seen[source] ? 1.0f / seen[source] : 0.0f;
    for (int d = 0; d < D; ++d)
      features[static_cast<size_t>(i) * D + d] = feature_sum[static_cast<size_t>(source) * D + d] * inv;
  }
  kb.points = from_vector(points, {n, 3});
  kb.normals = from_vector(normals, {n, 3});
  kb.colors = from_vector(colors, {n, 3});
  kb.features = from_vector(features, {n, D});
  return kb;
}

}  // namespace rag6d
