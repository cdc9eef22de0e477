#include "models/key_model.h"

#include <algorithm>
#include <limits>
#include <stdexcept>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/parallel.h"

namespace rag6d {

namespace {
std::shared_ptr<nn::Siren> make_siren(int64_t in, const SirenWidths& w, double omega_0) {
  nn::SirenOptions o;
  o.in_features = in;
  o.hidden_features = w.hidden;
  o.out_features = w.out;
  o.hidden_layers = w.layers;
  o.omega_0 = omega_0;
  return std::make_shared<nn::Siren>(o);
}
}  // namespace

ObjectKeyFeatures::ObjectKeyFeatures(const Tensor& p, const Tensor& f)
    : points(p.contiguous()), visual_features(f.clone().detach()) {
  register_buffer("points", &points);
  register_parameter("visual_features", &visual_features);
}

KeyModel::KeyModel(const KeyModelConfig& c, bool use_kb, int64_t visual_dim,
                   const std::map<int, std::pair<Tensor, Tensor>>& kb)
    : use_knowledge_base(use_kb) {
  for (const auto& entry : kb) obj_ids.push_back(entry.first);
  if (obj_ids.empty()) throw std::invalid_argument("KeyModel: no objects");
  if (use_kb) {
    objects = register_module("objects", std::make_shared<nn::ModuleList<ObjectKeyFeatures>>());
    for (const auto& [id, tensors] : kb) {
      const auto& [points, features] = tensors;
      if (!points.defined() || points.dim() != 2 || points.size(1) != 3 || !features.defined() || features.dim() != 2 ||
          features.size(0) != points.size(0) || features.size(1) != visual_dim)
        throw std::invalid_argument("KeyModel: object " + std::to_string(id) +
                                    " needs KB points (N, 3) and features (N, " + std::to_string(visual_dim) + ")");
      objects->push_back(std::make_shared<ObjectKeyFeatures>(points, features));
    }
    geometry = register_module("geometry", make_siren(3, c.geometry, c.omega_0));
    visual = register_module("visual", make_siren(visual_dim, c.visual, c.omega_0));
    fusion = register_module("fusion", make_siren(c.geometry.out + c.visual.out, c.fusion, c.omega_0));
  } else {
    object_geometry = register_module("object_geometry", std::make_shared<nn::ModuleList<nn::Siren>>());
    for (size_t i = 0; i < obj_ids.size(); ++i) object_geometry->push_back(make_siren(3, c.geometry, c.omega_0));
  }
}

int KeyModel::object_index(int obj_id) const {
  const auto it = std::lower_bound(obj_ids.begin(), obj_ids.end(), obj_id);
  if (it == obj_ids.end() || *it != obj_id)
    throw std::invalid_argument("KeyModel: object " + std::to_string(obj_id) + " is not one of the model's objects");
  return static_cast<int>(it - obj_ids.begin());
}

std::vector<int64_t> KeyModel::nearest_kb_points(int obj_id, const Tensor& points) const {
  const ObjectKeyFeatures& o = (*objects)[object_index(obj_id)];
  const std::vector<float> q = points.to_floats(), kb = o.points.to_floats();
  const int64_t M = points.size(0), N = o.points.size(0);
  std::vector<int64_t> nearest(M);
  // The nearest KB point of query i (brute force: the KB has a few thousand points).
  const auto nearest_to = [&](int64_t i) {
    float best = std::numeric_limits<float>::max();
    int64_t best_j = 0;
    for (int64_t j = 0; j < N; ++j) {
      const float dx = q[3 * i] - kb[3 * j], dy = q[3 * i + 1] - kb[3 * j + 1], dz = q[3 * i + 2] - kb[3 * j + 2];
      const float d = dx * dx + dy * dy + dz * dz;
      if (d < best) {
        best = d;
        best_j = j;
      }
    }
    return best_j;
  };
  parallel_for(M, N, [&](int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) nearest[i] = nearest_to(i);
  });
  return nearest;
}

Tensor KeyModel::forward(int obj_id, const Tensor& points) {
  if (points.dim() != 2 || points.size(1) != 3)
    throw std::invalid_argument("KeyModel: points must be (M, 3), got " + shape_str(points.shape()));
  const int index = object_index(obj_id);
  if (!use_knowledge_base) return (*object_geometry)[index].forward(points);
  const Tensor f = index_select((*objects)[index].visual_features, 0, nearest_kb_points(obj_id, points));
  return fusion->forward(cat({geometry->forward(points), visual->forward(f)}, 1));
}

}  // namespace rag6d
