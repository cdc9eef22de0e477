#include <catch2/catch.hpp>

#include "pose/hypotheses.h"
#include "pose/hypothesis_scoring.h"
#include "pose/surface_projection.h"
#include "synthetic_scene.h"

using namespace rag6d;
using namespace rag6d::test;

TEST_CASE("the z-buffer keeps the nearest point and skips points facing away", "[hypotheses]") {
  ObjectKeys object;
  object.keys = RowMatrixXf::Zero(3, 2);
  object.points.resize(3, 3);
  object.points << 0, 0, 0,  //
      0, 0, 0,               //
      10, 0, -20;            // three points on the optical axis
  object.normals.resize(3, 3);
  object.normals << 0, 0, 0,  //
      0, 0, 0,                //
      -1, -1, 1;              // the nearest one (z = -20) faces away
  object.diameter = 1;
  Pose pose;
  pose.t = {0, 0, 100};
  PointZBuffer buffer;
  project_surface_points(object, pose, Intrinsics{100, 100, 2, 2, 5, 5}, buffer);
  CHECK(buffer.covered == 1);
  CHECK(buffer.point[2 * 5 + 2] == 1);  // z = 100 beats z = 110; z = 80 faces away
  CHECK(buffer.depth[2 * 5 + 2] == Approx(100));
}

TEST_CASE("the true pose outscores perturbed poses", "[hypotheses]") {
  const SyntheticScene scene = make_scene(0.5);
  const CorrespondenceDistribution distribution(scene.query, scene.object.keys);
  const PoseScorer scorer(distribution, scene.object, scene.camera);
  PointZBuffer scratch;
  const double truth = scorer.score(scene.truth, scratch);
  for (const auto& [angle, shift] : {std::pair{3.0, 0.0}, {0.0, 5.0}, {10.0, 10.0}, {90.0, 0.0}}) {
    INFO(angle << " deg, " << shift << " mm");
    CHECK(scorer.score(perturb(scene.truth, angle, shift), scratch) < truth);
  }
  Pose behind = scene.truth;
  behind.t.z() = -400;
  CHECK(scorer.score(behind, scratch) == -std::numeric_limits<double>::infinity());
}

TEST_CASE("hypotheses from clean correspondences include poses near the truth", "[hypotheses]") {
  const SyntheticScene scene = make_scene(0.0);
  const CorrespondenceDistribution distribution(scene.query, scene.object.keys);
  HypothesisConfig config;
  config.count = 2000;
  const HypothesisSet set =
      generate_hypotheses(distribution, distribution.mask_pixels(0.5f), scene.object, scene.camera, config);
  const HypothesisCounts& c = set.counts;
  CHECK(c.sampled <= 2000);  // solving stops once max_kept are valid
  CHECK(c.too_clustered + c.unsolved + c.depth_out_of_range + c.facing_away + c.valid == c.sampled);
  CHECK(set.poses.size() == size_t(std::min(c.valid, config.max_kept)));
  int near = 0;
  for (const Pose& pose : set.poses)
    near += rotation_error_deg(pose, scene.truth) < 5 && translation_error_mm(pose, scene.truth) < 10;
  INFO(near << " of " << set.poses.size() << " near the truth");
  CHECK(near > int(set.poses.size()) / 4);
  // Every kept pose has the object in front of the camera at a plausible depth.
  for (const Pose& pose : set.poses) CHECK(pose.t.z() > 0);
}

TEST_CASE("hypotheses are pruned by depth range and spread", "[hypotheses]") {
  const SyntheticScene scene = make_scene(0.0);
  const CorrespondenceDistribution distribution(scene.query, scene.object.keys);
  HypothesisConfig config;
  config.count = 300;
  config.max_projected_diameter = 0.1;  // the box projects to about 0.9 of the crop
  HypothesisSet set =
      generate_hypotheses(distribution, distribution.mask_pixels(0.5f), scene.object, scene.camera, config);
  CHECK(set.counts.depth_out_of_range > 200);
  CHECK(set.counts.valid == 0);
  config = {};
  config.count = 300;
  config.min_spread = 0.5;
  set = generate_hypotheses(distribution, distribution.mask_pixels(0.5f), scene.object, scene.camera, config);
  CHECK(set.counts.too_clustered > 250);
}

TEST_CASE("solving stops once max_kept are valid and keeps the same hypotheses", "[hypotheses]") {
  const SyntheticScene scene = make_scene(0.5);
  const CorrespondenceDistribution distribution(scene.query, scene.object.keys);
  HypothesisConfig all;
  all.count = 4000;
  all.max_kept = all.count;  // every hypothesis solved
  const HypothesisSet reference =
      generate_hypotheses(distribution, distribution.mask_pixels(0.5f), scene.object, scene.camera, all);
  REQUIRE(reference.counts.sampled == all.count);
  HypothesisConfig few = all;
  few.max_kept = 100;
  REQUIRE(reference.counts.valid > few.max_kept);
  const HypothesisSet early =
      generate_hypotheses(distribution, distribution.mask_pixels(0.5f), scene.object, scene.camera, few);
  CHECK(early.counts.sampled < all.count);
  REQUIRE(early.poses.size() == size_t(few.max_kept));
  for (int i = 0; i < few.max_kept; ++i) {
    CHECK(early.poses[i].R == reference.poses[i].R);
    CHECK(early.poses[i].t == reference.poses[i].t);
  }
}
