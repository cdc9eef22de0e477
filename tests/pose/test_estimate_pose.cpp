#include <catch2/catch.hpp>

#include "core/parallel.h"
#include "pose/hypothesis_scoring.h"
#include "synthetic_scene.h"

using namespace rag6d;
using namespace rag6d::test;

namespace {

void require_close_to_truth(const PoseEstimate& estimate, const SyntheticScene& scene) {
  INFO("reason: " << estimate.reason);
  REQUIRE(estimate.found);
  const double rotation = rotation_error_deg(estimate.pose, scene.truth);
  const double translation = translation_error_mm(estimate.pose, scene.truth);
  INFO("rotation error " << rotation << " deg, translation error " << translation << " mm, hypothesis errors "
                         << rotation_error_deg(estimate.hypothesis, scene.truth) << " deg "
                         << translation_error_mm(estimate.hypothesis, scene.truth) << " mm, valid hypotheses "
                         << estimate.counts.valid << "; refinement " << estimate.refinement.objective_before << " -> "
                         << estimate.refinement.objective_after << " in " << estimate.refinement.iterations
                         << " iterations (" << estimate.refinement.stop_reason << "), refined errors "
                         << rotation_error_deg(estimate.refinement.pose, scene.truth) << " deg "
                         << translation_error_mm(estimate.refinement.pose, scene.truth) << " mm; score "
                         << estimate.score << " dt " << (estimate.pose.t - scene.truth.t).transpose());
  CHECK(rotation < 2.0);
  CHECK(translation < 0.02 * scene.box.diameter());
}

}  // namespace

TEST_CASE("estimate_pose recovers the pose with 0%, 50% and 80% outlier pixels", "[estimate_pose]") {
  for (const double outliers : {0.0, 0.5, 0.8}) {
    DYNAMIC_SECTION("outliers " << outliers) {
      const SyntheticScene scene = make_scene(outliers);
      require_close_to_truth(estimate_pose(scene.query, scene.object, scene.camera), scene);
    }
  }
}

TEST_CASE("estimate_pose works on a down-sampled image (factor 3, as SurfEmb)", "[estimate_pose]") {
  // Three times the resolution, so that the working image is again 64 x 64.
  SceneOptions options;
  options.outlier_fraction = 0.5;
  options.camera = {540, 540, 94.5, 96, 192, 192};
  const SyntheticScene scene = make_scene(options);
  PoseEstimationConfig config;
  config.down_sample = 3;
  require_close_to_truth(estimate_pose(scene.query, scene.object, scene.camera, config), scene);
}

TEST_CASE("estimate_pose skips pixels with non-finite features", "[estimate_pose]") {
  SyntheticScene scene = make_scene(0.0);
  for (int p = 0; p < scene.query.pixel_count(); p += 3) scene.query.embeddings(p, p % 64) = NAN;
  scene.query.mask_logits.at<float>(10, 10) = INFINITY;
  require_close_to_truth(estimate_pose(scene.query, scene.object, scene.camera), scene);
}

TEST_CASE("estimate_pose reports no pose for an empty mask", "[estimate_pose]") {
  SyntheticScene scene = make_scene(0.0);
  scene.query.mask_logits.setTo(-8.0f);
  const PoseEstimate estimate = estimate_pose(scene.query, scene.object, scene.camera);
  CHECK_FALSE(estimate.found);
  CHECK_THAT(estimate.reason, Catch::Contains("only 0 usable pixels"));
}

TEST_CASE("estimate_pose reports no pose with fewer than 4 usable pixels", "[estimate_pose]") {
  SyntheticScene scene = make_scene(0.0);
  scene.query.embeddings.setConstant(NAN);
  for (int p : {100, 2000, 3000}) scene.query.embeddings.row(p).setZero();
  const PoseEstimate estimate = estimate_pose(scene.query, scene.object, scene.camera);
  CHECK_FALSE(estimate.found);
  CHECK_THAT(estimate.reason, Catch::Contains("usable pixels") && Catch::Contains("need 4"));
}

TEST_CASE("estimate_pose reports no pose when every hypothesis is pruned", "[estimate_pose]") {
  SyntheticScene scene = make_scene(0.0);
  PoseEstimationConfig config;
  config.hypotheses.count = 500;
  config.hypotheses.min_spread = 2.0;  // no three pixels of a 64 x 64 crop are 128 pixels apart
  const PoseEstimate estimate = estimate_pose(scene.query, scene.object, scene.camera, config);
  CHECK_FALSE(estimate.found);
  CHECK_THAT(estimate.reason, Catch::Contains("no plausible hypothesis") && Catch::Contains("500 too clustered"));
}

TEST_CASE("estimate_pose rejects inconsistent inputs with a clear error", "[estimate_pose]") {
  SyntheticScene scene = make_scene(0.0);
  SECTION("NaN in the object keys") {
    scene.object.keys(5, 3) = NAN;
    CHECK_THROWS_WITH(estimate_pose(scene.query, scene.object, scene.camera),
                      Catch::Contains("object keys has a non-finite value at (5, 3)"));
  }
  SECTION("key width differs from the embedding width") {
    scene.object.keys = RowMatrixXf::Zero(scene.object.size(), 32);
    CHECK_THROWS_WITH(estimate_pose(scene.query, scene.object, scene.camera),
                      Catch::Contains("object keys have width 32, query embeddings 64"));
  }
  SECTION("intrinsics for another image size") {
    Intrinsics camera = scene.camera;
    camera.width = 100;
    CHECK_THROWS_WITH(estimate_pose(scene.query, scene.object, camera), Catch::Contains("intrinsics are for 100 x 64"));
  }
  SECTION("mask of the wrong size") {
    scene.query.mask_logits = cv::Mat(10, 10, CV_32F, cv::Scalar(0));
    CHECK_THROWS_WITH(estimate_pose(scene.query, scene.object, scene.camera), Catch::Contains("mask logits"));
  }
  SECTION("too few keys") {
    scene.object.keys.conservativeResize(3, Eigen::NoChange);
    CHECK_THROWS_WITH(estimate_pose(scene.query, scene.object, scene.camera),
                      Catch::Contains("at least 4 object keys"));
  }
}

TEST_CASE("estimate_pose gives the same result for any number of threads", "[estimate_pose]") {
  const SyntheticScene scene = make_scene(0.5);
  PoseEstimationConfig config;
  config.hypotheses.count = 2000;
  config.hypotheses.max_kept = 300;
  const int threads = num_threads();
  set_num_threads(1);
  const PoseEstimate one = estimate_pose(scene.query, scene.object, scene.camera, config);
  set_num_threads(2);
  const PoseEstimate two = estimate_pose(scene.query, scene.object, scene.camera, config);
  set_num_threads(threads);
  REQUIRE(one.found);
  REQUIRE(two.found);
  CHECK(one.score == two.score);
  CHECK(one.hypothesis.R == two.hypothesis.R);
  CHECK(one.pose.t == two.pose.t);
}

TEST_CASE(
    "with a whole-silhouette mask the score of an occluded object peaks at its true depth, by more than with the "
    "visible mask",
    "[estimate_pose]") {
  // The left half of the box hidden by an occluder: the visible mask says background there and the
  // pixels carry random embeddings; the whole mask still covers the box.
  SyntheticScene s = make_scene({});
  s.query.whole_mask_logits = s.query.mask_logits.clone();
  std::mt19937_64 rng(5);
  std::normal_distribution<float> noise(0.0f, 1.0f);
  for (int v = 0; v < s.camera.height; ++v)
    for (int u = 0; u < s.camera.width / 2; ++u) {
      s.query.mask_logits.at<float>(v, u) = -6.0f;
      for (Eigen::Index e = 0; e < s.query.embeddings.cols(); ++e)
        s.query.embeddings(v * s.camera.width + u, e) = 0.1f * noise(rng);
    }
  const auto scores_along_the_ray = [&](const QueryImage& query) {
    const CorrespondenceDistribution distribution(query, s.object.keys);
    const PoseScorer scorer(distribution, s.object, s.camera);
    std::vector<Pose> poses;
    for (double scale : {0.9, 1.0, 1.1, 1.2}) poses.push_back({s.truth.R, s.truth.t * scale});
    return scorer.score_all(poses);
  };
  const std::vector<double> whole = scores_along_the_ray(s.query);
  QueryImage visible_only = s.query;
  visible_only.whole_mask_logits = cv::Mat();
  const std::vector<double> visible = scores_along_the_ray(visible_only);
  CHECK(whole[1] > whole[0]);
  CHECK(whole[1] > whole[2]);
  CHECK(whole[1] > whole[3]);
  // Against the visible mask the hidden half counts as disagreement at the true pose, so poses
  // further away lose less to it (the correspondence term still peaks at the truth here).
  CHECK(whole[1] - whole[2] > visible[1] - visible[2] + 0.1);
  CHECK(whole[1] - whole[3] > visible[1] - visible[3] + 0.1);
}
