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

// F_i (b, h, w, C), the layout add_upsampled_feature reads, of S x S crops, in eval mode.
Tensor feature_maps(Rag6dModel& model, const std::vector<cv::Mat>& crops, const std::string& input_normalization) {
  NoGradGuard no_grad;
  const bool was_training = model.is_training();
  model.eval();
  Tensor maps = model.image_features(image_tensor(crops, input_normalization)).permute({0, 2, 3, 1}).contiguous();
  model.train(was_training);
  return maps;
}

// Map `index` of `maps` upsampled to S x S and read at `pixels`.
std::vector<float> read_pixels(const Tensor& maps, int64_t index, int S, const std::vector<cv::Point>& pixels) {
  const int P = static_cast<int>(maps.size(1)), C = static_cast<int>(maps.size(3));
  const float* grid = maps.data<float>() + index * static_cast<int64_t>(P) * P * C;
  std::vector<float> out(pixels.size() * C, 0.0f);
  for (size_t k = 0; k < pixels.size(); ++k) add_upsampled_feature(grid, P, C, S, pixels[k].x, pixels[k].y, &out[k * C]);
  return out;
}
}  // namespace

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
  std::vector<Tensor> maps;  // per forward of up to kViewsPerForward views
  for (size_t first = 0; first < views.images.size(); first += kViewsPerForward) {
    const size_t last = std::min(views.images.size(), first + kViewsPerForward);
    maps.push_back(feature_maps(model, {views.images.begin() + first, views.images.begin() + last}, input_normalization));
  }
  return average_view_features(views, static_cast<int>(model.image_feature_width()), [&](size_t v) {
    return read_pixels(maps[v / kViewsPerForward], v % kViewsPerForward, views.images[v].rows, views.pixels[v]);
  });
}

std::vector<float> network_pixel_features(Rag6dModel& model, const cv::Mat& rgb, const std::vector<cv::Point>& pixels,
                                          const std::string& input_normalization) {
  return read_pixels(feature_maps(model, {rgb}, input_normalization), 0, rgb.rows, pixels);
}

void refresh_network_knowledge(Rag6dModel& model, const std::map<int, KnowledgeBaseViews>& views,
                               const std::string& input_normalization, bool keys_too) {
  for (const auto& [id, object_views] : views)
    model.set_knowledge_features(id, network_knowledge_features(model, object_views, input_normalization), keys_too);
}

}  // namespace rag6d
