#pragma once
// Building an object's knowledge base (SPEC §1.1): render the CAD model from icosphere views, run
// the frozen ViT on each view, and give every one of N_p well-spread surface points the feature
// of the pixel it projects to in each view where it is visible (depth test), averaged over views
// (train/knowledge_base_views.h).
// The patch features are upsampled bilinearly (align_corners = false) to the render size and read
// at the point's nearest pixel, evaluated only at those pixels instead of materialising D x S x S
// maps. Points no view sees take the feature of the nearest point that was seen. The views reach the
// ViT normalised as the run's image crops are (model.input_normalization, train/input_normalization.h),
// and the KB records which normalisation that was.
#include <string>

#include "models/knowledge_base.h"
#include "models/model_config.h"
#include "nn/vit.h"
#include "render/mesh.h"
#include "render/renderer.h"
#include "train/knowledge_base_views.h"

namespace rag6d {

struct KnowledgeBaseBuildOptions : KnowledgeBaseViewOptions {
  uint64_t seed = 0;  // surface sampling
};

// `encoder` is the ViT's weights_fingerprint and `input_normalization` the run's model.input_normalization,
// both recorded in the KB.
KnowledgeBase build_knowledge_base(const Mesh& mesh, int obj_id, nn::VisionTransformer& vit, const std::string& encoder,
                                   const std::string& input_normalization, const KbConfig& config, Renderer& renderer,
                                   const KnowledgeBaseBuildOptions& options = {});

}  // namespace rag6d
