#include "bop/evaluation.h"

#include <algorithm>
#include <filesystem>
#include <limits>
#include <set>
#include <sstream>
#include <stdexcept>
#include <tuple>

#include "bop/bop_camera.h"
#include "bop/bop_images.h"
#include "bop/bop_scoring.h"
#include "bop/model_depth_renderer.h"
#include "core/parallel.h"
#include "pose/pose_error.h"
#include "pose/symmetry.h"
#include "pose/vsd.h"
#include "render/mesh.h"

namespace rag6d::bop {

std::string error_name(PoseErrorType type) {
  switch (type) {
    case PoseErrorType::vsd:
      return "vsd";
    case PoseErrorType::mssd:
      return "mssd";
    case PoseErrorType::mspd:
      return "mspd";
  }
  return "?";
}

std::vector<PoseErrorType> parse_error_types(const std::string& list) {
  std::vector<PoseErrorType> out;
  std::istringstream in(list);
  std::string name;
  while (std::getline(in, name, ',')) {
    PoseErrorType t;
    if (name == "vsd")
      t = PoseErrorType::vsd;
    else if (name == "mssd")
      t = PoseErrorType::mssd;
    else if (name == "mspd")
      t = PoseErrorType::mspd;
    else
      throw std::invalid_argument("unknown pose error '" + name + "' (expected vsd, mssd or mspd)");
    if (std::find(out.begin(), out.end(), t) != out.end())
      throw std::invalid_argument("pose error '" + name + "' is listed twice");
    out.push_back(t);
  }
  if (out.empty()) throw std::invalid_argument("no pose error given (expected a list such as vsd,mssd,mspd)");
  return out;
}

std::vector<double> bop19_fractions() {
  // NumPy's arange fills start + i * (second - first); here second - first is exactly 0.05.
  std::vector<double> v;
  for (int i = 0; i < 10; ++i) v.push_back(0.05 + i * ((0.05 + 0.05) - 0.05));
  return v;
}

std::vector<double> bop19_mspd_thresholds() {
  std::vector<double> v;
  for (int i = 1; i <= 10; ++i) v.push_back(5.0 * i);
  return v;
}

namespace {

using ImageKey = std::pair<int, int>;  // (scene_id, im_id)

struct TargetImage {
  ImageKey key;
  std::map<int, int> inst_count_by_obj;
};

// Errors of one image: which GT instances count, and per error type and target object the
// evaluated estimates.
struct ImageErrors {
  std::vector<int> gt_obj;
  std::vector<bool> gt_valid;
  std::vector<std::map<int, std::vector<ScoredEstimate>>> by_type;  // [type][obj_id]
  int evaluated = 0;
};

std::vector<TargetImage> organise_targets(const std::vector<TestTarget>& targets) {
  std::vector<TargetImage> images;
  std::map<ImageKey, size_t> index;
  for (const TestTarget& t : targets) {
    if (t.image_level())
      throw std::runtime_error(
          "BOP19 evaluation needs per-object targets (obj_id, inst_count); got an image-level target "
          "for scene " +
          std::to_string(t.scene_id) + " image " + std::to_string(t.im_id));
    const ImageKey key{t.scene_id, t.im_id};
    auto [it, inserted] = index.emplace(key, images.size());
    if (inserted) images.push_back({key, {}});
    images[it->second].inst_count_by_obj[t.obj_id] = t.inst_count;
  }
  return images;
}

template <typename Map, typename Key>
const auto& lookup(const Map& map, const Key& key, const std::string& what) {
  const auto it = map.find(key);
  if (it == map.end()) throw std::runtime_error(what);
  return it->second;
}

std::string image_name(const ImageKey& key) {
  return "scene " + std::to_string(key.first) + " image " + std::to_string(key.second);
}

// The inst_count estimates with the highest score (stable for equal scores, as Python's sorted).
std::vector<const PoseEstimate*> top_estimates(std::vector<const PoseEstimate*> ests, int count) {
  std::stable_sort(ests.begin(), ests.end(),
                   [](const PoseEstimate* a, const PoseEstimate* b) { return a->score > b->score; });
  if (static_cast<int>(ests.size()) > count) ests.resize(count);
  return ests;
}

// The rendered depths of one image: each estimate and each GT instance is rendered once, however many
// (estimate, GT) pairs it is part of.
class DepthCache {
 public:
  explicit DepthCache(const EvaluationData& data) : data_(data) {}

  cv::Mat depth(int obj_id, const Pose& pose, const Intrinsics& k) {
    for (const Entry& e : entries_)
      if (e.obj_id == obj_id && e.pose.R == pose.R && e.pose.t == pose.t) return e.depth;
    entries_.push_back({obj_id, pose, data_.render_depth(obj_id, pose, k)});
    return entries_.back().depth;
  }

 private:
  struct Entry {
    int obj_id;
    Pose pose;
    cv::Mat depth;
  };
  const EvaluationData& data_;
  std::vector<Entry> entries_;
};

class ErrorComputer {
 public:
  ErrorComputer(const EvaluationData& data, const EvaluationSettings& settings) : data_(data), settings_(settings) {
    for (PoseErrorType t : settings.errors)
      if (t != PoseErrorType::vsd) needs_symmetries_ = true;
    if (needs_symmetries_)
      for (const auto& [obj_id, info] : data.models_info)
        symmetries_[obj_id] = symmetry_transformations(info.symmetries, settings.max_sym_disc_step);
    for (const PoseEstimate& e : data.estimates) by_target_[{e.scene_id, e.im_id, e.obj_id}].push_back(&e);
  }

  ImageErrors image(const TargetImage& target) const {
    const auto& [scene_id, im_id] = target.key;
    const std::string where = image_name(target.key);
    const auto& gts = lookup(lookup(data_.scene_gts, scene_id, where + ": no scene_gt.json loaded"), im_id,
                             where + ": not in scene_gt.json");
    const auto& infos = lookup(lookup(data_.scene_gt_infos, scene_id, where + ": no scene_gt_info.json loaded"), im_id,
                               where + ": not in scene_gt_info.json");
    const ImageCamera& cam = lookup(lookup(data_.scene_cameras, scene_id, where + ": no scene_camera.json loaded"),
                                    im_id, where + ": not in scene_camera.json");
    ImageErrors out;
    for (const GtPose& gt : gts) out.gt_obj.push_back(gt.obj_id);
    out.gt_valid = valid_gt_instances(gts, infos, target.inst_count_by_obj);
    out.by_type.resize(settings_.errors.size());

    cv::Mat depth;
    DepthCache renders(data_);
    const bool vsd =
        std::find(settings_.errors.begin(), settings_.errors.end(), PoseErrorType::vsd) != settings_.errors.end();
    if (vsd) {
      if (!data_.test_depth || !data_.render_depth)
        throw std::runtime_error("VSD needs a test-depth reader and a depth renderer");
      depth = data_.test_depth(scene_id, im_id);
    }

    for (const auto& [obj_id, inst_count] : target.inst_count_by_obj) {
      const auto it = by_target_.find({scene_id, im_id, obj_id});
      if (it == by_target_.end()) continue;
      const ModelInfo& info =
          lookup(data_.models_info, obj_id, "obj_id " + std::to_string(obj_id) + " is not in models_info.json");
      for (const PoseEstimate* est : top_estimates(it->second, inst_count)) {
        ++out.evaluated;
        for (size_t ti = 0; ti < settings_.errors.size(); ++ti) {
          ScoredEstimate scored{est->score, {}};
          for (size_t gt_id = 0; gt_id < gts.size(); ++gt_id)
            if (gts[gt_id].obj_id == obj_id)
              scored.errors.emplace_back(static_cast<int>(gt_id), errors(settings_.errors[ti], *est, gts[gt_id].pose,
                                                                         info, cam, depth, renders));
          out.by_type[ti][obj_id].push_back(std::move(scored));
        }
      }
    }
    return out;
  }

 private:
  const Eigen::Matrix3Xd& points(int obj_id) const {
    return lookup(data_.model_points, obj_id, "no model points loaded for obj_id " + std::to_string(obj_id));
  }

  // The normalised errors of one estimate w.r.t. one GT pose, as eval_calc_errors.py + eval_calc_scores.py.
  std::vector<double> errors(PoseErrorType type, const PoseEstimate& est, const Pose& gt, const ModelInfo& info,
                             const ImageCamera& cam, const cv::Mat& depth, DepthCache& renders) const {
    switch (type) {
      case PoseErrorType::mssd:
        // The toolkit skips the computation (infinite error) when the bounding spheres do not overlap.
        if (!((est.pose.t - gt.t).norm() < info.diameter)) return {std::numeric_limits<double>::infinity()};
        return {mssd(est.pose, gt, points(est.obj_id), symmetries_.at(est.obj_id)) / info.diameter};
      case PoseErrorType::mspd:
        return {(640.0 / data_.image_width) *
                mspd(est.pose, gt, cam.K, points(est.obj_id), symmetries_.at(est.obj_id))};
      case PoseErrorType::vsd: {
        const Intrinsics k = Intrinsics::from_K(cam.K, depth.cols, depth.rows);
        const DepthRenderer render = [&](const Pose& pose) { return renders.depth(est.obj_id, pose, k); };
        return vsd(est.pose, gt, depth, k, settings_.vsd_delta, settings_.vsd_taus, info.diameter, render);
      }
    }
    return {};
  }

  const EvaluationData& data_;
  const EvaluationSettings& settings_;
  bool needs_symmetries_ = false;
  std::map<int, std::vector<Pose>> symmetries_;
  std::map<std::tuple<int, int, int>, std::vector<const PoseEstimate*>> by_target_;
};

// One chunk per image on the thread pool (whichever thread is free takes the next image).
std::vector<ImageErrors> compute_errors(const std::vector<TargetImage>& images, const ErrorComputer& computer) {
  std::vector<ImageErrors> out(images.size());
  const int64_t n = static_cast<int64_t>(images.size());
  parallel_chunks(n, n, [&](int64_t, int64_t begin, int64_t end) {
    for (int64_t i = begin; i < end; ++i) out[i] = computer.image(images[i]);
  });
  return out;
}

ErrorRecalls score_error(size_t type_index, PoseErrorType type, const std::vector<ImageErrors>& images,
                         const EvaluationSettings& settings, int instances,
                         const std::map<int, int>& object_instances) {
  const std::vector<double>& thresholds = type == PoseErrorType::vsd    ? settings.vsd_thresholds
                                          : type == PoseErrorType::mssd ? settings.mssd_thresholds
                                                                        : settings.mspd_thresholds;
  const size_t values = type == PoseErrorType::vsd ? settings.vsd_taus.size() : 1;
  ErrorRecalls out;
  out.type = type;
  std::map<int, std::vector<double>> object_recalls;
  for (size_t v = 0; v < values; ++v)
    for (double threshold : thresholds) {
      int tps = 0;
      std::map<int, int> object_tps;
      for (const ImageErrors& im : images)
        for (const auto& [obj_id, ests] : im.by_type[type_index]) {
          const int tp = count_true_positives(ests, im.gt_valid, v, threshold);
          tps += tp;
          object_tps[obj_id] += tp;
        }
      out.recalls.push_back(instances > 0 ? tps / static_cast<double>(instances) : 0.0);
      for (const auto& [obj_id, count] : object_instances)
        object_recalls[obj_id].push_back(object_tps[obj_id] / static_cast<double>(count));
    }
  out.average_recall = numpy_mean(out.recalls);
  for (const auto& [obj_id, recalls] : object_recalls) out.object_average_recall[obj_id] = numpy_mean(recalls);
  return out;
}

}  // namespace

EvaluationReport evaluate_bop19(const EvaluationData& data, const EvaluationSettings& settings) {
  if (settings.errors.empty()) throw std::invalid_argument("evaluate_bop19: no pose error selected");
  const std::vector<TargetImage> targets = organise_targets(data.targets);
  const ErrorComputer computer(data, settings);
  const std::vector<ImageErrors> images = compute_errors(targets, computer);

  EvaluationReport report;
  report.images = static_cast<int>(images.size());
  report.estimates = static_cast<int>(data.estimates.size());
  for (const ImageErrors& im : images) {
    report.estimates_evaluated += im.evaluated;
    for (size_t gt_id = 0; gt_id < im.gt_valid.size(); ++gt_id)
      if (im.gt_valid[gt_id]) {
        ++report.instances;
        ++report.object_instances[im.gt_obj[gt_id]];
      }
  }
  for (size_t ti = 0; ti < settings.errors.size(); ++ti)
    report.errors.push_back(
        score_error(ti, settings.errors[ti], images, settings, report.instances, report.object_instances));

  std::map<PoseErrorType, double> ar;
  for (const ErrorRecalls& e : report.errors) ar[e.type] = e.average_recall;
  if (ar.size() == 3)
    report.average_recall = numpy_mean({ar[PoseErrorType::vsd], ar[PoseErrorType::mssd], ar[PoseErrorType::mspd]});
  report.average_time_per_image = average_time_per_image(data.estimates);
  return report;
}

namespace {

Eigen::Matrix3Xd mesh_points(const Mesh& mesh) {
  Eigen::Matrix3Xd pts(3, mesh.vertices.size());
  for (size_t i = 0; i < mesh.vertices.size(); ++i) pts.col(i) = mesh.vertices[i].cast<double>();
  return pts;
}

// load_evaluation_data with the estimates from `estimates`, given what they are checked against.
using EstimatesSource = std::function<std::vector<PoseEstimate>(const ResultsCheck&)>;

EvaluationData load_evaluation_data_from(const BopDataset& dataset, const std::string& split,
                                         const EstimatesSource& estimates, const std::string& targets_path,
                                         const std::vector<PoseErrorType>& errors) {
  namespace fs = std::filesystem;
  EvaluationData data;
  data.targets = read_targets(targets_path.empty() ? dataset.targets_path() : targets_path);

  const std::string models_dir = dataset.eval_models_dir();
  const std::string info_path = fs::exists(models_dir + "/models_info.json")
                                    ? models_dir + "/models_info.json"
                                    : dataset.models_dir() + "/models_info.json";
  data.models_info = read_models_info(info_path);
  data.image_width = read_camera(dataset.camera_path()).intrinsics.width;

  std::set<int> target_scenes, target_objects;
  for (const TestTarget& t : data.targets) {
    target_scenes.insert(t.scene_id);
    target_objects.insert(t.obj_id);
  }
  for (int scene_id : target_scenes) {
    if (!fs::is_directory(dataset.scene_dir(split, scene_id)))
      throw std::runtime_error(dataset.scene_dir(split, scene_id) + ": scene folder of the targets not found");
    data.scene_cameras[scene_id] = read_scene_camera(dataset.scene_file(split, scene_id, "scene_camera.json"));
    data.scene_gts[scene_id] = read_scene_gt(dataset.scene_file(split, scene_id, "scene_gt.json"));
    data.scene_gt_infos[scene_id] = read_scene_gt_info(dataset.scene_file(split, scene_id, "scene_gt_info.json"));
  }

  // Results may name scenes that are not targets; their cameras are read on demand for the check.
  std::map<int, std::set<int>> images_of_scene;
  for (const auto& [scene_id, cams] : data.scene_cameras)
    for (const auto& [im_id, cam] : cams) images_of_scene[scene_id].insert(im_id);
  ResultsCheck check;
  for (const auto& [obj_id, info] : data.models_info) check.obj_ids.insert(obj_id);
  check.has_image = [&](int scene_id, int im_id) {
    auto it = images_of_scene.find(scene_id);
    if (it == images_of_scene.end()) {
      std::set<int>& ids = images_of_scene[scene_id];
      const std::string path = dataset.scene_file(split, scene_id, "scene_camera.json");
      if (fs::exists(path))
        for (const auto& [id, cam] : read_scene_camera(path)) ids.insert(id);
      it = images_of_scene.find(scene_id);
    }
    return it->second.count(im_id) > 0;
  };
  data.estimates = estimates(check);

  const bool vsd = std::find(errors.begin(), errors.end(), PoseErrorType::vsd) != errors.end();
  const bool point_errors =
      std::any_of(errors.begin(), errors.end(), [](PoseErrorType t) { return t != PoseErrorType::vsd; });
  std::map<int, Mesh> meshes;
  if (vsd || point_errors)
    for (int obj_id : target_objects) {
      if (!data.models_info.count(obj_id))
        throw std::runtime_error(info_path + ": obj_id " + std::to_string(obj_id) + " of the targets is not listed");
      const std::string path = dataset.model_path(models_dir, obj_id);
      Mesh mesh = load_mesh(path);
      if (mesh.vertices.empty()) throw std::runtime_error(path + ": the model has no vertices");
      if (point_errors) data.model_points[obj_id] = mesh_points(mesh);
      if (vsd) meshes[obj_id] = std::move(mesh);
    }
  if (vsd) {
    auto renderer = std::make_shared<ModelDepthRenderer>(std::move(meshes));
    data.render_depth = [renderer](int obj_id, const Pose& pose, const Intrinsics& k) {
      return renderer->render(obj_id, pose, k);
    };
  }

  std::map<std::pair<int, int>, double> depth_scales;
  for (const auto& [scene_id, cams] : data.scene_cameras)
    for (const auto& [im_id, cam] : cams) depth_scales[{scene_id, im_id}] = cam.depth_scale;
  data.test_depth = [dataset, split, depth_scales](int scene_id, int im_id) {
    return read_depth_mm(dataset.depth_path(split, scene_id, im_id), depth_scales.at({scene_id, im_id}));
  };
  return data;
}

}  // namespace

EvaluationData load_evaluation_data(const BopDataset& dataset, const std::string& split,
                                    const std::string& results_path, const std::string& targets_path,
                                    const std::vector<PoseErrorType>& errors) {
  const EstimatesSource read = [&](const ResultsCheck& check) { return read_results(results_path, check); };
  return load_evaluation_data_from(dataset, split, read, targets_path, errors);
}

EvaluationData load_evaluation_data(const BopDataset& dataset, const std::string& split,
                                    const std::vector<PoseEstimate>& estimates, const std::string& source,
                                    const std::string& targets_path, const std::vector<PoseErrorType>& errors) {
  const EstimatesSource given = [&](const ResultsCheck& check) {
    check_estimates(estimates, check, source);
    return estimates;
  };
  return load_evaluation_data_from(dataset, split, given, targets_path, errors);
}

std::string vsd_unavailable_reason(const BopDataset& dataset, const std::string& split, const EvaluationData& data) {
  std::set<std::pair<int, int>> images;
  for (const TestTarget& t : data.targets) images.insert({t.scene_id, t.im_id});
  int missing = 0;
  std::string first;
  for (const auto& [scene_id, im_id] : images)
    if (!std::filesystem::exists(dataset.depth_path(split, scene_id, im_id)) && missing++ == 0)
      first = dataset.depth_path(split, scene_id, im_id);
  if (missing == 0) return data.render_depth ? "" : "no depth renderer is available";
  return std::to_string(missing) + " of " + std::to_string(images.size()) +
         " target images have no depth image (first: " + first + ")";
}

}  // namespace rag6d::bop
