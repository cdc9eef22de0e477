// The BOP19 scoring rules on hand-made cases, and the official LM-O numbers.
#include <catch2/catch.hpp>

#include <cstdio>

#include "bop/bop_images.h"
#include "bop/bop_scoring.h"
#include "bop/evaluation.h"
#include "bop/model_depth_renderer.h"
#include "pose/pose_error.h"
#include "pose/symmetry.h"
#include "pose/vsd.h"
#include "render/mesh.h"
#include "render/mesh_geometry.h"
#include "render/shapes.h"
#include "test_data.h"

using namespace rag6d;
using namespace rag6d::bop;

namespace {

Pose at(double x, double y, double z) {
  Pose p;
  p.t = Eigen::Vector3d(x, y, z);
  return p;
}

PoseEstimate estimate(int obj_id, double score, const Pose& pose, int im_id = 1) {
  PoseEstimate e;
  e.scene_id = 1;
  e.im_id = im_id;
  e.obj_id = obj_id;
  e.score = score;
  e.pose = pose;
  e.time = 1;
  return e;
}

// Scene 1, image 1: two instances of object 1 (gt 0 more visible than gt 1) at x = 0 and x = 300,
// one barely visible instance of object 2. Object 1 is a 100 mm box (diameter taken as 100).
EvaluationData two_instance_scene(int inst_count) {
  EvaluationData d;
  d.targets = {{1, 1, 1, inst_count}};
  Eigen::Matrix3Xd corners(3, 8);
  for (int i = 0; i < 8; ++i) corners.col(i) = Eigen::Vector3d(i & 1 ? 50 : -50, i & 2 ? 50 : -50, i & 4 ? 50 : -50);
  for (int obj : {1, 2}) {
    d.models_info[obj].diameter = 100;
    d.model_points[obj] = corners;
  }
  d.scene_cameras[1][1].K << 600, 0, 320, 0, 600, 240, 0, 0, 1;
  d.scene_gts[1][1] = {{1, at(0, 0, 1000)}, {1, at(300, 0, 1000)}, {2, at(-300, 0, 1000)}};
  GtInfo visible, partly, hidden;
  visible.visib_fract = 0.9;
  partly.visib_fract = 0.5;
  hidden.visib_fract = 0.05;
  d.scene_gt_infos[1][1] = {visible, partly, hidden};
  return d;
}

EvaluationSettings point_errors() {
  EvaluationSettings s;
  s.errors = {PoseErrorType::mssd, PoseErrorType::mspd};
  return s;
}

}  // namespace

TEST_CASE("BOP19 thresholds are NumPy's arange values") {
  const std::vector<double> f = bop19_fractions();
  REQUIRE(f.size() == 10);
  CHECK(f[0] == 0.05);
  CHECK(f[2] == 0.15000000000000002);  // as np.arange(0.05, 0.51, 0.05)[2] prints
  CHECK(f[9] == 0.5);
  CHECK(bop19_mspd_thresholds().back() == 50.0);
}

TEST_CASE("numpy_mean sums like NumPy: first element plus pairwise blocks of 8") {
  CHECK(numpy_mean({1, 2, 3}) == 2.0);
  // np.mean([0.1] * 10) is 0.1; adding the ten values one after the other would give
  // 0.9999999999999999 / 10 = 0.09999999999999999.
  CHECK(numpy_mean(std::vector<double>(10, 0.1)) == 0.1);
  CHECK_THROWS(numpy_mean({}));
}

TEST_CASE("scoring: an error equal to the threshold is not correct (strictly below)") {
  EvaluationData d = two_instance_scene(2);
  // Exactly 5 mm off in x: MSSD = 5 / 100 = 0.05, the first threshold.
  d.estimates = {estimate(1, 0.9, at(0, 0, 1000)), estimate(1, 0.8, at(305, 0, 1000))};
  const EvaluationReport r = evaluate_bop19(d, point_errors());
  REQUIRE(r.instances == 2);
  const ErrorRecalls& m = r.errors[0];
  CHECK(m.recalls[0] == 0.5);
  for (size_t i = 1; i < 10; ++i) CHECK(m.recalls[i] == 1.0);
  CHECK(m.average_recall == Approx(0.95));
}

TEST_CASE("scoring: greedy one-to-one matching in descending score") {
  EvaluationData d = two_instance_scene(2);
  // The best-scored estimate takes gt 0; the second, also closest to gt 0, cannot take it again and is
  // far from gt 1.
  d.estimates = {estimate(1, 0.8, at(1, 0, 1000)), estimate(1, 0.9, at(0, 0, 1000))};
  const EvaluationReport r = evaluate_bop19(d, point_errors());
  for (double recall : r.errors[0].recalls) CHECK(recall == 0.5);
  CHECK(r.errors[0].object_average_recall.at(1) == 0.5);
}

TEST_CASE("scoring: only the inst_count best-scored estimates count and the most visible instances are the targets") {
  EvaluationData d = two_instance_scene(1);
  d.estimates = {estimate(1, 0.5, at(0, 0, 1000)), estimate(1, 0.9, at(0, 0, 800))};
  EvaluationReport r = evaluate_bop19(d, point_errors());
  CHECK(r.instances == 1);
  CHECK(r.estimates_evaluated == 1);
  CHECK(r.errors[0].average_recall == 0.0);  // the good estimate scored lower and was cut

  // An estimate on the less visible instance matches nothing that counts.
  d.estimates = {estimate(1, 0.9, at(300, 0, 1000))};
  r = evaluate_bop19(d, point_errors());
  CHECK(r.errors[0].average_recall == 0.0);
  d.estimates = {estimate(1, 0.9, at(0, 0, 1000))};
  CHECK(evaluate_bop19(d, point_errors()).errors[0].average_recall == 1.0);
}

TEST_CASE("scoring: estimates of other objects and images than the targets are ignored") {
  EvaluationData d = two_instance_scene(2);
  d.estimates = {estimate(1, 0.9, at(0, 0, 1000)), estimate(2, 0.9, at(-300, 0, 1000)),
                 estimate(1, 0.9, at(300, 0, 1000), 7)};
  const EvaluationReport r = evaluate_bop19(d, point_errors());
  CHECK(r.estimates == 3);
  CHECK(r.estimates_evaluated == 1);
  CHECK(r.instances == 2);
  CHECK(r.errors[0].average_recall == 0.5);
  CHECK(r.object_instances.count(2) == 0);
}

TEST_CASE("scoring: MSPD is scaled to a 640-pixel-wide image and MSSD beyond a diameter is infinite") {
  EvaluationData d = two_instance_scene(2);
  // 10 mm in x at z from 950 to 1050: the nearest corners move 600 * 10 / 950 = 6.3 px.
  d.estimates = {estimate(1, 0.9, at(10, 0, 1000))};
  EvaluationReport r = evaluate_bop19(d, point_errors());
  CHECK(r.errors[1].recalls[0] == 0.0);  // 6.3 px >= 5 px
  CHECK(r.errors[1].recalls[1] == 0.5);
  d.image_width = 1280;  // half the scale: 3.2 px
  r = evaluate_bop19(d, point_errors());
  CHECK(r.errors[1].recalls[0] == 0.5);
  CHECK_FALSE(r.average_recall);  // no VSD, no overall AR
}

TEST_CASE("valid_gt_instances keeps the inst_count most visible instances of each target object") {
  std::vector<GtPose> gts = {{1, {}}, {1, {}}, {2, {}}, {1, {}}};
  std::vector<GtInfo> infos(4);
  infos[0].visib_fract = 0.2;
  infos[1].visib_fract = 0.8;
  infos[2].visib_fract = 1.0;
  infos[3].visib_fract = 0.8;  // tie with gt 1: annotation order decides
  CHECK(valid_gt_instances(gts, infos, {{1, 1}}) == std::vector<bool>{false, true, false, false});
  CHECK(valid_gt_instances(gts, infos, {{1, 2}, {2, 1}}) == std::vector<bool>{false, true, true, true});
}

TEST_CASE("LM-O: the official BOP19 AR_MSSD and AR_MSPD of the cnos-fastsammegapose results") {
  REQUIRE_SHARED_DATA();
  const BopDataset ds(test::lmo_dir());
  const EvaluationSettings settings = point_errors();
  const EvaluationData data = load_evaluation_data(
      ds, "test",
      test::shared_data() + "/bop_results/cnos-fastsammegapose_lmo-test_16ab01bd-f020-4194-9750-d42fc7f875d2.csv", "",
      settings.errors);
  const EvaluationReport r = evaluate_bop19(data, settings);
  CHECK(r.instances == 1445);
  CHECK(r.estimates == 1645);
  CHECK(r.errors[0].average_recall == Approx(0.49411764705882344).margin(1e-9));
  CHECK(r.errors[1].average_recall == Approx(0.6067128027681661).margin(1e-9));
  std::printf("LM-O cnos-fastsammegapose: AR_MSSD %.17g AR_MSPD %.17g\n", r.errors[0].average_recall,
              r.errors[1].average_recall);
}

TEST_CASE("LM-O: the ground truth as results scores 1") {
  REQUIRE_SHARED_DATA();
  const BopDataset ds(test::lmo_dir());
  const EvaluationSettings settings = point_errors();
  const EvaluationData data = load_evaluation_data(
      ds, "test", test::shared_data() + "/bop_results/gt-pbrreal-rgb-mmodel_lmo-test_lmo.csv", "", settings.errors);
  const EvaluationReport r = evaluate_bop19(data, settings);
  CHECK(r.errors[0].average_recall == 1.0);
  CHECK(r.errors[1].average_recall == 1.0);
}

TEST_CASE("LM-O: objects 10 and 11 have the identity and one discrete symmetry, which maps the model onto itself") {
  REQUIRE_SHARED_DATA();
  const BopDataset ds(test::lmo_dir());
  const ModelsInfo info = read_models_info(ds.eval_models_dir() + "/models_info.json");
  for (int obj_id : {10, 11}) {
    const auto syms = symmetry_transformations(info.at(obj_id).symmetries, 0.01);
    REQUIRE(syms.size() == 2);
    CHECK(syms[0].R.isIdentity(0));
    const Mesh mesh = load_mesh(ds.model_path(ds.eval_models_dir(), obj_id));
    Eigen::Matrix3Xd pts(3, mesh.vertices.size());
    for (size_t i = 0; i < mesh.vertices.size(); ++i) pts.col(i) = mesh.vertices[i].cast<double>();
    // The symmetric copy lies on the surface (mean nearest-vertex distance about a vertex spacing)...
    CHECK(adds(syms[1], Pose{}, pts) < 3.0);
    // ...though the vertices themselves move a lot.
    CHECK(add(syms[1], Pose{}, pts) > 0.2 * info.at(obj_id).diameter);
  }
  for (int obj_id : {1, 5, 6, 8, 9, 12}) CHECK(symmetry_transformations(info.at(obj_id).symmetries, 0.01).size() == 1);
}

TEST_CASE("LM-O: diameters computed from models_eval, boxes from models, match models_info.json") {
  REQUIRE_SHARED_DATA();
  const BopDataset ds(test::lmo_dir());
  const ModelsInfo given = read_models_info(ds.eval_models_dir() + "/models_info.json");
  const ModelsInfo from_eval = compute_models_info(ds.eval_models_dir(), given);
  const ModelsInfo from_models = compute_models_info(ds.models_dir());
  REQUIRE(from_eval.size() == given.size());
  for (const auto& [obj_id, info] : given) {
    INFO("obj_id " << obj_id);
    CHECK(from_eval.at(obj_id).diameter == Approx(info.diameter).epsilon(1e-3));
    CHECK(from_eval.at(obj_id).symmetries.discrete.size() == info.symmetries.discrete.size());
    CHECK((from_models.at(obj_id).min - info.min).norm() < 1e-3);
    CHECK((from_models.at(obj_id).size - info.size).norm() < 1e-3);
  }
}

TEST_CASE("VSD on rendered scenes: 0 for the GT pose, the hand-computed fraction for a shifted one") {
  // A 40 mm cube whose front face is at z = 1000 mm, on the optical axis: with f = 500 px the face
  // spans exactly 20 x 20 pixels (edges at half-pixel positions, so no pixel centre is on an edge),
  // and the side faces hide behind it. The scene is the GT cube in front of a wall at 2000 mm.
  ModelDepthRenderer renderer({{1, test::box_mesh({40, 40, 40})}});
  const Intrinsics k{500, 500, 319.5, 239.5, 640, 480};
  const Pose gt = at(0, 0, 1020);
  cv::Mat scene = renderer.render(1, gt, k);
  REQUIRE(cv::countNonZero(scene > 0) == 400);
  scene.setTo(2000, scene == 0);
  const DepthRenderer render = [&](const Pose& p) { return renderer.render(1, p, k); };

  for (double e : vsd(gt, gt, scene, k, 15, bop19_fractions(), 69.3, render)) CHECK(e == 0.0);
  // 10 mm to the right = 5 columns: the estimate is visible on its 20 x 20 pixels (in front of the
  // wall), 15 x 20 overlap at equal distance, union 25 x 20: error (500 - 300) / 500 = 0.4.
  for (double e : vsd(at(10, 0, 1020), gt, scene, k, 15, bop19_fractions(), 69.3, render)) CHECK(e == Approx(0.4));
}

TEST_CASE("LM-O: VSD on the real depth image 000003: the GT visibility matches scene_gt_info") {
  REQUIRE_SHARED_DATA();
  const BopDataset ds(test::lmo_dir());
  const SceneGt gts = read_scene_gt(ds.scene_file("test", 2, "scene_gt.json"));
  const SceneGtInfo infos = read_scene_gt_info(ds.scene_file("test", 2, "scene_gt_info.json"));
  const SceneCamera cams = read_scene_camera(ds.scene_file("test", 2, "scene_camera.json"));
  const cv::Mat depth = read_depth_mm(ds.depth_path("test", 2, 3), cams.at(3).depth_scale);
  const Intrinsics k = Intrinsics::from_K(cams.at(3).K, depth.cols, depth.rows);
  const ModelsInfo models_info = read_models_info(ds.eval_models_dir() + "/models_info.json");

  const GtPose& gt = gts.at(3)[1];  // object 5, 96% visible
  REQUIRE(gt.obj_id == 5);
  // BOP computed scene_gt_info from the full models/ meshes with the same visibility rule (delta 15).
  ModelDepthRenderer renderer({{5, load_mesh(ds.model_path(ds.models_dir(), 5))}});
  const cv::Mat rendered = renderer.render(5, gt.pose, k);
  const GtInfo& info = infos.at(3)[1];
  CHECK(cv::countNonZero(rendered > 0) == Approx(info.px_count_all).epsilon(0.02));
  CHECK(cv::countNonZero(visibility_mask(rendered, depth, k, 15)) == Approx(info.px_count_visib).epsilon(0.02));

  const double diameter = models_info.at(5).diameter;
  const DepthRenderer render = [&](const Pose& p) { return renderer.render(5, p, k); };
  for (double e : vsd(gt.pose, gt.pose, depth, k, 15, bop19_fractions(), diameter, render)) CHECK(e == 0.0);
  Pose shifted = gt.pose;
  shifted.t.x() += 20;  // 0.1 of the diameter sideways
  const std::vector<double> e = vsd(shifted, gt.pose, depth, k, 15, bop19_fractions(), diameter, render);
  CHECK(e.front() > 0.1);
  CHECK(e.back() < 1.0);
  for (size_t i = 1; i < e.size(); ++i) CHECK(e[i] <= e[i - 1]);
}
