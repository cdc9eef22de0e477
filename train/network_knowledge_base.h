#pragma once
// kb.features = "network", a documented deviation from the paper (docs/design-decisions.md): without
// pretrained weights the frozen ViT's features mean nothing, so the knowledge base takes its points'
// visual features from the network being trained, its own image features F_i read on the KB's
// rendered views exactly as the ViT's are read (bilinear upsampling to the view, the points' pixels,
// the mean over the views that see a point). The KB points then live in the space of the pixel
// queries that attend to them. Training recomputes them every kb.refresh_every steps without
// gradient, with BatchNorm in eval mode as inference sees it; they are saved with the checkpoint.
#include <map>
#include <string>

#include "models/rag6d_model.h"
#include "train/knowledge_base_views.h"
#include "train/run_config.h"

namespace rag6d {

// The views of every object of `knowledge` (its KB points), rendered from the run's CAD models at
// kb.render_size (= model.crop).
std::map<int, KnowledgeBaseViews> render_network_knowledge_views(const LoadedConfig& config,
                                                                 const std::map<int, KnowledgeBase>& knowledge);

// One object's (N_p, F_i width) KB features under the model's current weights.
Tensor network_knowledge_features(Rag6dModel& model, const KnowledgeBaseViews& views,
                                  const std::string& input_normalization);

// The model's F_i of an S x S RGB crop in [0, 1] (S = model.crop) at `pixels`, read as the KB reads
// it (pixels.size() rows of the F_i width): the queries of `rag6d kb-check --checkpoint`.
std::vector<float> network_pixel_features(Rag6dModel& model, const cv::Mat& rgb, const std::vector<cv::Point>& pixels,
                                          const std::string& input_normalization);

// Recomputes every object's KB features; `keys_too` also sets the key model's learnable copy F_b'
// (a new run's initialisation).
void refresh_network_knowledge(Rag6dModel& model, const std::map<int, KnowledgeBaseViews>& views,
                               const std::string& input_normalization, bool keys_too);

}  // namespace rag6d
