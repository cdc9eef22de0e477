#pragma once
// The BOP19 evaluation of pose estimates (bop_toolkit scripts/eval_bop19_pose.py with
// eval_calc_errors.py and eval_calc_scores.py), reproducing the toolkit's numbers:
// - per target (image, object) only the inst_count estimates with the highest score count;
//   estimates of images or objects that are not targets are ignored;
// - errors: VSD (delta 15 mm, taus 0.05..0.5 of the diameter, step cost), MSSD (divided by the
//   diameter; infinite when the GT and estimated centres are a diameter or more apart) and MSPD
//   (pixels, multiplied by 640 / image width), over the symmetry transformations with
//   max_sym_disc_step 0.01;
// - greedy one-to-one matching per image and object in descending score, an estimate being correct
//   when its error is strictly below the threshold; the GT instances that count are the inst_count
//   most visible of each target object (the targets list objects with visib_fract >= 0.1);
// - recall = matched / counted instances per threshold (VSD: per tau and threshold);
//   AR_error = mean recall; AR = mean of AR_VSD, AR_MSSD and AR_MSPD.
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include "bop/bop_dataset.h"
#include "bop/bop_models_info.h"
#include "bop/bop_results.h"
#include "bop/bop_scene.h"
#include "bop/bop_targets.h"

namespace rag6d::bop {

enum class PoseErrorType { vsd, mssd, mspd };
std::string error_name(PoseErrorType type);  // "vsd", "mssd", "mspd"
// Parses a comma-separated list such as "vsd,mssd,mspd"; throws naming the unknown entry.
std::vector<PoseErrorType> parse_error_types(const std::string& list);

// 0.05, 0.10, ..., 0.50 exactly as np.arange(0.05, 0.51, 0.05) gives them (0.05 + i * 0.05).
std::vector<double> bop19_fractions();
// 5, 10, ..., 50 pixels.
std::vector<double> bop19_mspd_thresholds();

struct EvaluationSettings {
  std::vector<PoseErrorType> errors{PoseErrorType::vsd, PoseErrorType::mssd, PoseErrorType::mspd};
  double max_sym_disc_step = 0.01;
  double vsd_delta = 15;  // mm; the toolkit uses 5 for ITODD only
  std::vector<double> vsd_taus = bop19_fractions();
  std::vector<double> vsd_thresholds = bop19_fractions();
  std::vector<double> mssd_thresholds = bop19_fractions();  // fractions of the diameter
  std::vector<double> mspd_thresholds = bop19_mspd_thresholds();
};

// Everything the evaluation reads, loaded once (load_evaluation_data below, or built by hand).
struct EvaluationData {
  std::vector<TestTarget> targets;  // per-object (BOP19) targets
  std::vector<PoseEstimate> estimates;
  ModelsInfo models_info;
  std::map<int, Eigen::Matrix3Xd> model_points;  // obj_id -> vertices (mm); needed for MSSD / MSPD
  std::map<int, SceneCamera> scene_cameras;      // by scene_id
  std::map<int, SceneGt> scene_gts;
  std::map<int, SceneGtInfo> scene_gt_infos;
  int image_width = 640;  // MSPD is scaled by 640 / image_width
  // VSD only: the test depth (mm, 0 = missing) of an image, and the object's depth (mm, 0 =
  // background) rendered at a pose with the image's intrinsics. Called from several threads.
  std::function<cv::Mat(int scene_id, int im_id)> test_depth;
  std::function<cv::Mat(int obj_id, const Pose& pose, const Intrinsics& intrinsics)> render_depth;
};

struct ErrorRecalls {
  PoseErrorType type = PoseErrorType::mssd;
  std::vector<double> recalls;                  // one per threshold; VSD: tau-major, then threshold
  double average_recall = 0;                    // bop19_average_recall_<type>
  std::map<int, double> object_average_recall;  // per object with instances: mean recall over thresholds
};

struct EvaluationReport {
  std::vector<ErrorRecalls> errors;      // in the order of EvaluationSettings::errors
  std::optional<double> average_recall;  // bop19_average_recall, when VSD, MSSD and MSPD were all computed
  double average_time_per_image = -1;    // bop19_average_time_per_image
  int images = 0;                        // target images
  int instances = 0;                     // GT instances that count (the recall's denominator)
  std::map<int, int> object_instances;   // the same per object
  int estimates = 0;                     // rows of the results
  int estimates_evaluated = 0;           // of which were matched against the GT (top inst_count per target)
};

EvaluationReport evaluate_bop19(const EvaluationData& data, const EvaluationSettings& settings);

// Loads a dataset split for evaluation: targets (the dataset's test_targets_bop19.json when
// `targets_path` is empty), the results (checked against the dataset's objects and images, errors
// naming the line), models_info, the scene files of the target scenes, the test-depth reader, and
// for the given errors the meshes of models_eval/ (else models/): vertices for MSSD / MSPD, a depth
// renderer (one OSMesa context per thread) for VSD.
EvaluationData load_evaluation_data(const BopDataset& dataset, const std::string& split,
                                    const std::string& results_path, const std::string& targets_path,
                                    const std::vector<PoseErrorType>& errors);

// The same with estimates made in memory (e.g. arrays from Python), checked as a results file's rows
// are; errors name `source` and the estimate's index.
EvaluationData load_evaluation_data(const BopDataset& dataset, const std::string& split,
                                    const std::vector<PoseEstimate>& estimates, const std::string& source,
                                    const std::string& targets_path, const std::vector<PoseErrorType>& errors);

// Why VSD cannot be computed on the targets of `data` ("" when it can): target images without a
// depth image (names the count and the first missing file), or no depth renderer.
std::string vsd_unavailable_reason(const BopDataset& dataset, const std::string& split, const EvaluationData& data);

}  // namespace rag6d::bop
