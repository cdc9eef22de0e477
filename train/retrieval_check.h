#pragma once
// A nearest-neighbour check of the knowledge bases' visual features before training on them: the ViT
// feature (or, for kb.features = "network", a checkpoint's F_i) of a pixel of a query crop (rendered, or a real image with its ground truth) retrieves, by
// cosine similarity over the KB points of all objects, one point; it should belong to the object
// the pixel shows and lie near the surface point the pixel shows. With a random ViT both are near
// chance; informative features (pretrained, or real DINOv2) score well above it.
#include <functional>
#include <string>
#include <vector>

#include "models/knowledge_base.h"
#include "nn/vit.h"
#include "render/mesh.h"
#include "render/renderer.h"
#include "train/object_views.h"

namespace rag6d {

struct RetrievalCheckOptions {
  int pixels_per_view = 64;  // random visible pixels of each query view
  double near = 0.2;         // a retrieved point within this of the true one (normalised coordinates) is right
  uint64_t seed = 7;         // pixel choice
};

struct RetrievalScores {
  int64_t views = 0, pixels = 0;
  double object_accuracy = 0;     // retrieved point on the object the pixel shows
  double point_accuracy = 0;      // ... and within `near` of its surface point
  double median_point_error = 0;  // normalised distance, over the pixels of the right object
  double chance_object = 0;       // object accuracy of a uniformly random KB point
};

// `kbs[v.object]` is the KB of the object query v shows; coordinates of queries and KB points are
// both normalised by the object's bounding sphere. The query views reach the ViT under the
// input_normalization the KBs record (all must record the same; throws naming the first that differs).
RetrievalScores retrieval_scores(nn::VisionTransformer& vit, const std::vector<KnowledgeBase>& kbs,
                                 const std::vector<ObjectView>& queries, const RetrievalCheckOptions& options = {});

// The features (pixels.size() rows of the KBs' feature width) of an RGB crop in [0, 1] at `pixels`,
// normalised as the KBs' renders were.
using PixelFeatureFunction =
    std::function<std::vector<float>(const cv::Mat& rgb, const std::vector<cv::Point>& pixels)>;
// The same check with any encoder's features, e.g. a trained network's.
RetrievalScores retrieval_scores(const PixelFeatureFunction& features, const std::vector<KnowledgeBase>& kbs,
                                 const std::vector<ObjectView>& queries, const RetrievalCheckOptions& options = {});

// Query views of the annotated instances of a BOP scene folder (rgb/, scene_camera.json,
// scene_gt.json, scene_gt_info.json): the crop around each bbox_visib (at `crop_scale`, `size` px, as
// inference crops it) and, rendered from the GT poses of all listed instances (so they occlude each
// other), its object coordinates and visible mask. `object_index` maps an obj_id to an index of
// `meshes`; instances of other objects only occlude. Instances with fewer than `min_pixels`
// visible pixels in the crop are left out.
std::vector<ObjectView> scene_views(const std::string& scene_dir, const std::vector<Mesh>& meshes,
                                    const std::vector<int>& obj_ids, Renderer& renderer, int size, double crop_scale,
                                    int min_pixels = 64);

}  // namespace rag6d
