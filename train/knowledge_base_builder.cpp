#include "train/knowledge_base_builder.h"

#include <algorithm>

#include "render/mesh_geometry.h"
#include "train/pixel_features.h"

namespace rag6d {

KnowledgeBase build_knowledge_base(const Mesh& mesh, int obj_id, nn::VisionTransformer& vit, const std::string& encoder,
                                   const std::string& input_normalization, const KbConfig& config, Renderer& renderer,
                                   const KnowledgeBaseBuildOptions& options) {
  const BoundingSphere sphere = bounding_sphere(mesh.vertices);
  // N well-spread surface points: farthest-point subsampling of a dense area-uniform sample.
  const SurfaceSamples dense = sample_surface(mesh, std::max(20 * config.points, 20000), options.seed);
  const std::vector<int> chosen = farthest_point_subsample(dense.points, config.points);
  const int n = static_cast<int>(chosen.size());
  std::vector<Eigen::Vector3f> chosen_points;
  for (int j : chosen) chosen_points.push_back(dense.points[j]);

  const KnowledgeBaseViews views =
      render_knowledge_base_views(mesh, chosen_points, config.render_size, config.view_level, renderer, options);
  const int D = static_cast<int>(vit.options.embed_dim);

  KnowledgeBase kb;
  kb.obj_id = obj_id;
  kb.center[0] = sphere.center.x();
  kb.center[1] = sphere.center.y();
  kb.center[2] = sphere.center.z();
  kb.radius = sphere.radius;
  kb.encoder = encoder;
  kb.input_normalization = input_normalization;
  kb.views_seen_min = views.views_seen_min;
  std::vector<float> points(3 * n), normals(3 * n), colors(3 * n);
  for (int i = 0; i < n; ++i) {
    const int j = chosen[i];
    for (int k = 0; k < 3; ++k) {
      points[3 * i + k] = static_cast<float>((dense.points[j][k] - sphere.center[k]) / sphere.radius);
      normals[3 * i + k] = dense.normals[j][k];
      colors[3 * i + k] = dense.colors[j][k];
    }
  }
  kb.points = from_vector(points, {n, 3});
  kb.normals = from_vector(normals, {n, 3});
  kb.colors = from_vector(colors, {n, 3});
  kb.features = average_view_features(views, D, [&](size_t v) {
    return pixel_features(vit, views.images[v], views.pixels[v], input_normalization);
  });
  return kb;
}

}  // namespace rag6d
