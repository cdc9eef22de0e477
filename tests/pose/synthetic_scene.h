#pragma once
// Synthetic inputs with known correspondences: a box-shaped object (half extents 50 x 30 x 20 mm),
// keys built from object coordinates by random Fourier features (so q . k is a smooth kernel of the
// 3D distance), and a query image whose pixels carry the key of the surface point the pixel sees,
// found by ray casting the box. Outlier pixels carry the key of a random surface point instead.
#include <Eigen/Geometry>
#include <cmath>
#include <optional>
#include <random>

#include "pose/estimate_pose.h"
#include "pose/so3.h"

namespace rag6d::test {

struct BoxObject {
  Eigen::Vector3d half_extents{50, 30, 20};
  double diameter() const { return 2 * half_extents.norm(); }
};

// Where the ray through pixel (u, v) first hits the box under `pose`: the model-frame point and the
// camera depth (slab method).
inline std::optional<std::pair<Eigen::Vector3d, double>> cast_ray(const BoxObject& box, const Pose& pose,
                                                                  const Intrinsics& camera, double u, double v) {
  const Eigen::Vector3d ray((u - camera.cx) / camera.fx, (v - camera.cy) / camera.fy, 1.0);  // z = 1: t is depth
  const Eigen::Vector3d origin = -(pose.R.transpose() * pose.t), direction = pose.R.transpose() * ray;
  double near = 0, far = std::numeric_limits<double>::infinity();
  for (int a = 0; a < 3; ++a) {
    const double t1 = (-box.half_extents[a] - origin[a]) / direction[a];
    const double t2 = (box.half_extents[a] - origin[a]) / direction[a];
    near = std::max(near, std::min(t1, t2));
    far = std::min(far, std::max(t1, t2));
  }
  if (!(near <= far) || near <= 0) return std::nullopt;
  return std::make_pair(origin + near * direction, near);
}

// Depth image of the box (mm, 0 elsewhere): the analytic "renderer" of the depth tests.
inline cv::Mat render_box_depth(const BoxObject& box, const Pose& pose, const Intrinsics& camera) {
  cv::Mat depth(camera.height, camera.width, CV_32F, cv::Scalar(0));
  for (int v = 0; v < camera.height; ++v)
    for (int u = 0; u < camera.width; ++u)
      if (const auto hit = cast_ray(box, pose, camera, u, v)) depth.at<float>(v, u) = float(hit->second);
  return depth;
}

struct FourierKeys {
  Eigen::MatrixXd frequencies;  // E/2 x 3
  explicit FourierKeys(int dim, double bandwidth_mm, uint64_t seed) : frequencies(dim / 2, 3) {
    std::mt19937_64 rng(seed);
    std::normal_distribution<double> normal(0.0, 1.0 / bandwidth_mm);
    for (Eigen::Index i = 0; i < frequencies.size(); ++i) frequencies.data()[i] = normal(rng);
  }
  Eigen::RowVectorXf operator()(const Eigen::Vector3d& p) const {
    const Eigen::VectorXd phase = frequencies * p;
    Eigen::RowVectorXf key(2 * phase.size());
    const double norm = 1.0 / std::sqrt(double(phase.size()));
    for (Eigen::Index i = 0; i < phase.size(); ++i)
      key[2 * i] = float(std::cos(phase[i]) * norm), key[2 * i + 1] = float(std::sin(phase[i]) * norm);
    return key;
  }
};

// Points uniformly (by area) on the box surface with outward normals, and their Fourier keys.
inline ObjectKeys make_box_keys(const BoxObject& box, const FourierKeys& features, int count, uint64_t seed) {
  const Eigen::Vector3d& h = box.half_extents;
  const double areas[3] = {h.y() * h.z(), h.x() * h.z(), h.x() * h.y()};  // faces normal to x, y, z
  std::mt19937_64 rng(seed);
  std::discrete_distribution<int> face({areas[0], areas[0], areas[1], areas[1], areas[2], areas[2]});
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  ObjectKeys object;
  object.keys.resize(count, features.frequencies.rows() * 2);
  object.points.resize(3, count);
  object.normals.resize(3, count);
  object.diameter = box.diameter();
  for (int j = 0; j < count; ++j) {
    const int f = face(rng), axis = f / 2;
    Eigen::Vector3d p(unit(rng) * h.x(), unit(rng) * h.y(), unit(rng) * h.z());
    const double side = f % 2 ? 1.0 : -1.0;
    p[axis] = side * h[axis];
    Eigen::Vector3d n = Eigen::Vector3d::Zero();
    n[axis] = side;
    object.points.col(j) = p.cast<float>();
    object.normals.col(j) = n.cast<float>();
    object.keys.row(j) = features(p);
  }
  return object;
}

struct SyntheticScene {
  BoxObject box;
  Intrinsics camera;
  Pose truth;
  FourierKeys features;
  ObjectKeys object;
  QueryImage query;
};

struct SceneOptions {
  double outlier_fraction = 0;  // of the object's pixels, which see a random surface point
  Intrinsics camera{180, 180, 31.5, 32.0, 64, 64};
  int key_count = 6000;
  int embedding_dim = 64;
  double bandwidth_mm = 4;  // of the Fourier-feature kernel
  double sharpness = 30;    // scale of the queries: the softmax temperature
  uint64_t seed = 1;
};

// The box at 400 mm, rotated so that three faces are visible.
inline SyntheticScene make_scene(const SceneOptions& options) {
  SyntheticScene s{BoxObject{},  options.camera, Pose{}, FourierKeys(options.embedding_dim, options.bandwidth_mm, 7),
                   ObjectKeys{}, QueryImage{}};
  s.truth.R = so3_exp(Eigen::Vector3d(0.5, 0.7, 0.2).normalized() * 0.8);
  s.truth.t = Eigen::Vector3d(4, -3, 400);
  s.object = make_box_keys(s.box, s.features, options.key_count, options.seed);
  s.query.height = s.camera.height;
  s.query.width = s.camera.width;
  s.query.embeddings = RowMatrixXf::Zero(s.query.pixel_count(), s.object.keys.cols());
  s.query.mask_logits = cv::Mat(s.camera.height, s.camera.width, CV_32F, cv::Scalar(-6.0f));
  std::mt19937_64 rng(options.seed + 1);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  std::uniform_int_distribution<int> any_point(0, options.key_count - 1);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  for (int v = 0; v < s.camera.height; ++v)
    for (int u = 0; u < s.camera.width; ++u) {
      const int pixel = v * s.camera.width + u;
      const auto hit = cast_ray(s.box, s.truth, s.camera, u, v);
      if (!hit) {  // background: random embedding
        for (Eigen::Index e = 0; e < s.query.embeddings.cols(); ++e) s.query.embeddings(pixel, e) = 0.1f * noise(rng);
        continue;
      }
      s.query.mask_logits.at<float>(v, u) = 6.0f;
      const bool outlier = uniform(rng) < options.outlier_fraction;
      const Eigen::Vector3d seen =
          outlier ? Eigen::Vector3d(s.object.points.col(any_point(rng)).cast<double>()) : hit->first;
      s.query.embeddings.row(pixel) = float(options.sharpness) * s.features(seen);
    }
  return s;
}

inline SyntheticScene make_scene(double outlier_fraction) {
  SceneOptions options;
  options.outlier_fraction = outlier_fraction;
  return make_scene(options);
}

inline double rotation_error_deg(const Pose& a, const Pose& b) { return rotation_angle_deg(a.R, b.R); }
inline double translation_error_mm(const Pose& a, const Pose& b) { return (a.t - b.t).norm(); }

// `pose` rotated by angle_deg about a fixed axis through the model origin and shifted by shift_mm.
inline Pose perturb(const Pose& pose, double angle_deg, double shift_mm) {
  const Eigen::Vector3d axis = Eigen::Vector3d(0.3, -0.8, 0.5).normalized();
  const Eigen::Vector3d shift = Eigen::Vector3d(0.6, 0.2, -0.77).normalized() * shift_mm;
  return {so3_exp(axis * angle_deg * EIGEN_PI / 180) * pose.R, pose.t + shift};
}

}  // namespace rag6d::test
