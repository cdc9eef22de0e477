#pragma once
// The rendered views of an object's knowledge base (SPEC §1.1) and which KB point each view sees,
// where: the part of a KB build that does not depend on the encoder. `rag6d kb` reads the frozen ViT
// at those pixels once; kb.features = "network" reads the trained network's own F_i at the same
// pixels every kb.refresh_every steps (train/network_knowledge_base.h).
#include <functional>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "core/tensor.h"
#include "render/mesh.h"
#include "render/renderer.h"

namespace rag6d {

struct KnowledgeBaseViewOptions {
  double view_fill = 0.8;         // the object's bounding sphere spans this fraction of the view
  double depth_tolerance = 0.01;  // visibility: |rendered depth - point depth| < this x diameter
  bool shaded = true;             // Phong-lit views (false: unlit surface colours)
};

struct KnowledgeBaseViews {
  std::vector<cv::Mat> images;                 // S x S CV_32FC3 RGB in [0, 1]
  std::vector<std::vector<int>> points;        // per view: the KB points it sees
  std::vector<std::vector<cv::Point>> pixels;  // ... and the pixel each one projects to
  // Per KB point: itself when some view sees it, else the nearest point a view sees (whose feature
  // it takes), or -1 when no view sees any point.
  std::vector<int> feature_source;
  int views_seen_min = 0;  // fewest views any point is seen in
};

// Renders `mesh` from the icosphere views of `view_level` at S x S and finds each point (model frame,
// mm) in them by a depth test against the rendered depth.
KnowledgeBaseViews render_knowledge_base_views(const Mesh& mesh, const std::vector<Eigen::Vector3f>& points, int S,
                                               int view_level, Renderer& renderer,
                                               const KnowledgeBaseViewOptions& options = {});

// The (N, D) KB features: for each point the mean over the views that see it of
// `features_of_view(view)` (rows of D values, one per pixels[view] entry), or its feature source's.
Tensor average_view_features(const KnowledgeBaseViews& views, int D,
                             const std::function<std::vector<float>(size_t view)>& features_of_view);

}  // namespace rag6d
