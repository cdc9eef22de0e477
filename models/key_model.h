#pragma once
// The key model (SPEC §1.4). RAG-6DPose: for a 3D point p (normalised object coordinates) take the
// learnable visual feature f of its nearest knowledge-base point (F_b', initialised from the KB and
// trained; F_b stays fixed) and compute k = S_i(concat(S_g(p), S_v(f))) with Siren MLPs shared by
// all objects. SurfEmb variant: one Siren S_g per object, k = S_g(p).
#include <map>
#include <memory>
#include <vector>

#include "models/model_config.h"
#include "nn/containers.h"
#include "nn/siren.h"

namespace rag6d {

// What the key model keeps of one object's knowledge base: the KB points (a buffer) and the
// learnable copy of their visual features (a parameter), named objects.<index>.*.
class ObjectKeyFeatures : public nn::Module {
 public:
  ObjectKeyFeatures(const Tensor& points, const Tensor& visual_features);
  Tensor points;           // (N_p, 3) normalised object coordinates
  Tensor visual_features;  // (N_p, D) F_b'
};

class KeyModel : public nn::Module {
 public:
  // objects: obj_id -> (KB points (N_p, 3), KB visual features (N_p, D)); for the SurfEmb variant
  // only the ids matter (the tensors may be undefined).
  KeyModel(const KeyModelConfig& config, bool use_knowledge_base, int64_t visual_dim,
           const std::map<int, std::pair<Tensor, Tensor>>& objects);

  // Keys (M, emb) of points (M, 3) of object obj_id.
  Tensor forward(int obj_id, const Tensor& points);
  // Index of the KB point nearest to each point (no gradient).
  std::vector<int64_t> nearest_kb_points(int obj_id, const Tensor& points) const;
  int object_index(int obj_id) const;  // throws naming the id when unknown

  bool use_knowledge_base;
  std::vector<int> obj_ids;                                    // sorted; object_index() is the position here
  std::shared_ptr<nn::ModuleList<ObjectKeyFeatures>> objects;  // RAG-6DPose
  std::shared_ptr<nn::Siren> geometry, visual, fusion;         // RAG-6DPose: S_g, S_v, S_i
  std::shared_ptr<nn::ModuleList<nn::Siren>> object_geometry;  // SurfEmb: one S_g per object
};

}  // namespace rag6d
