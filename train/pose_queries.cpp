#include "train/pose_queries.h"

#include "core/autograd.h"
#include "render/mesh_geometry.h"

namespace rag6d {

ObjectKeys object_keys(Rag6dModel& model, int obj_id, const ObjectModel& object, double diameter, int count) {
  const SurfaceSamples s = sample_surface(object.mesh, count, 0x5eed + obj_id);
  const int M = static_cast<int>(s.points.size());
  std::vector<float> normalised(3 * static_cast<size_t>(M));
  ObjectKeys keys;
  keys.points.resize(3, M);
  keys.normals.resize(3, M);
  for (int i = 0; i < M; ++i) {
    keys.points.col(i) = s.points[i];
    keys.normals.col(i) = s.normals[i];
    const Eigen::Vector3f n = object.normalize(s.points[i]);
    for (int k = 0; k < 3; ++k) normalised[3 * i + k] = n[k];
  }
  NoGradGuard no_grad;
  const Tensor k = model.keys->forward(obj_id, from_vector(normalised, {M, 3})).contiguous();
  keys.keys = Eigen::Map<const RowMatrixXf>(k.data<float>(), M, k.size(1));
  keys.diameter = diameter;
  return keys;
}

QueryImage query_image(const NetworkOutput& out) {
  const int64_t E = out.queries.size(1), S = out.queries.size(2);
  const Tensor q = out.queries.select(0, 0).reshape({E, S * S}).transpose(0, 1).contiguous();  // (S*S, E)
  QueryImage query;
  query.height = query.width = static_cast<int>(S);
  query.embeddings = Eigen::Map<const RowMatrixXf>(q.data<float>(), S * S, E);
  const auto plane = [S](const Tensor& logits) {
    const Tensor m = logits.contiguous();
    return cv::Mat(static_cast<int>(S), static_cast<int>(S), CV_32F, const_cast<float*>(m.data<float>())).clone();
  };
  query.mask_logits = plane(out.mask_logits);
  if (out.whole_mask_logits.defined()) query.whole_mask_logits = plane(out.whole_mask_logits);
  return query;
}

}  // namespace rag6d
