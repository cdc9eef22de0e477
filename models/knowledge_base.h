#pragma once
// The multi-modal CAD knowledge base of one object (SPEC §1.1): N_p surface points with their
// normals, colours and the frozen ViT's visual features averaged over rendered views. Rows of F_b
// are [posenc(xyz), rgb, feature]. Saved per object as safetensors with the encoder's fingerprint and
// the input normalisation of its renders, so that a KB built with another encoder or normalisation is
// detected rather than silently used.
#include <map>
#include <string>

#include "core/tensor.h"
#include "models/model_config.h"

namespace rag6d {

struct KnowledgeBase {
  int obj_id = 0;
  Tensor points;    // (N, 3) normalised object coordinates: (x_mm - centre) / radius
  Tensor normals;   // (N, 3) unit normals, model frame
  Tensor colors;    // (N, 3) rgb in [0, 1]
  Tensor features;  // (N, D) visual features
  double center[3] = {0, 0, 0};
  double radius = 1;    // the bounding sphere (mm) of the normalisation
  std::string encoder;  // weights_fingerprint of the ViT that made `features`
  // model.input_normalization of the renders the ViT saw; KB files from before it was recorded were
  // rendered with "imagenet" and load as such.
  std::string input_normalization = "imagenet";
  int views_seen_min = 0;  // fewest views any point was seen in (0: some points took a neighbour's feature)

  int64_t size() const { return points.defined() ? points.size(0) : 0; }
  // F_b rows (N, posenc + 3 + D).
  Tensor rows(int posenc_frequencies) const;
};

// NeRF positional encoding of (N, 3) points: [p, sin(2^k pi p), cos(2^k pi p) for k < frequencies].
Tensor positional_encoding(const Tensor& points, int frequencies);

// A KB of the right shape with random content (unit-sphere points, random colours and features):
// for model-info, benchmarks and tests, which need the network but no built knowledge base.
KnowledgeBase random_knowledge_base(int obj_id, int64_t points, int64_t feature_width, uint64_t seed);

void save_knowledge_base(const std::string& path, const KnowledgeBase& kb);
// Throws naming the file when it is not a knowledge base or its shapes disagree.
KnowledgeBase load_knowledge_base(const std::string& path);
// "<dir>/obj_000001.safetensors"
std::string knowledge_base_path(const std::string& dir, int obj_id);

}  // namespace rag6d
