#include "train/network_knowledge_base.h"

#include <algorithm>

#include "core/autograd.h"
#include "render/mesh.h"
#include "train/knowledge_bases.h"
#include "train/pixel_features.h"
#include "train/training_batch.h"

namespace rag6d {

namespace {
constexpr size_t kViewsPerForward = 16;  // bounds the activations of a refresh
}

std::map<int, KnowledgeBaseViews> render_network_knowledge_views(const LoadedConfig& c,
                                                                 const std::map<int, KnowledgeBase>& knowledge) {
  Renderer renderer;
  std::map<int, KnowledgeBaseViews> out;
  for (const auto& [id, kb] : knowledge) {
    // The KB stores points normalised by its bounding sphere; the views need them in mm.
    std::vector<Eigen::Vector3f> points;
    const float* p = kb.points.data<float>();
    for (int64_t i = 0; i < kb.size(); ++i)
      points.emplace_back(static_cast<float>(p[3 * i] * kb.radius + kb.center[0]),
                          static_cast<float>(p[3 * i + 1] * kb.radius + kb.center[1]),
                          static_cast<float>(p[3 * i + 2] * kb.radius + kb.center[2]));
    out[id] = render_knowledge_base_views(load_mesh(run_model_path(c, id)), points, c.config.kb.render_size,
                                          c.config.kb.view_level, renderer);
  }
  return out;
}

Tensor network_knowledge_features(Rag6dModel& model, const KnowledgeBaseViews& views,
                                  const std::string& input_normalization) {
  const int C = static_cast<int>(model.image_feature_width());
  std::vector<Tensor> maps;  // per forward: (b, h, w, C), the layout add_upsampled_feature reads
  {
    NoGradGuard no_grad;
    const bool was_training = model.is_training();
    model.eval();
    for (size_t first = 0; first < views.images.size(); first += kViewsPerForward) {
      const size_t last = std::min(views.images.size(), first + kViewsPerForward);
      const std::vector<cv::Mat> chunk(views.images.begin() + first, views.images.begin() + last);
      maps.push_back(model.image_features(image_tensor(chunk, input_normalization)).permute({0, 2, 3, 1}).contiguous());
    }
    model.train(was_training);
  }
  return average_view_features(views, C, [&](size_t v) {
    const Tensor& map = maps[v / kViewsPerForward];
    const int P = static_cast<int>(map.size(1)), S = views.images[v].rows;
    const float* grid = map.data<float>() + (v % kViewsPerForward) * static_cast<size_t>(P) * P * C;
    std::vector<float> out(views.pixels[v].size() * C, 0.0f);
    for (size_t k = 0; k < views.pixels[v].size(); ++k)
      add_upsampled_feature(grid, P, C, S, views.pixels[v][k].x, views.pixels[v][k].y, &out[k * C]);
    return out;
  });
}

void refresh_network_knowledge(Rag6dModel& model, const std::map<int, KnowledgeBaseViews>& views,
                               const std::string& input_normalization, bool keys_too) {
  for (const auto& [id, object_views] : views)
    model.set_knowledge_features(id, network_knowledge_features(model, object_views, input_normalization), keys_too);
}

}  // namespace rag6d
