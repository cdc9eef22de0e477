#include <catch2/catch.hpp>

#include "pose/depth_refinement.h"
#include "synthetic_scene.h"

using namespace rag6d;
using namespace rag6d::test;

namespace {

struct DepthScene {
  BoxObject box;
  Intrinsics camera{300, 300, 79.5, 60, 160, 120};
  Pose truth;
  cv::Mat sensor, mask;
  DepthRenderer render;

  DepthScene() {
    truth.R = so3_exp(Eigen::Vector3d(0.5, 0.7, 0.2).normalized() * 0.8);
    truth.t = {10, -5, 500};
    sensor = render_box_depth(box, truth, camera);
    cv::Mat inside = sensor > 0;
    inside.convertTo(mask, CV_32F, 1.0 / 255);
    sensor.setTo(800.0f, sensor == 0);  // a background wall
    render = [this](const Pose& pose) { return render_box_depth(box, pose, camera); };
  }
};

}  // namespace

TEST_CASE("the depth step recovers an offset along the viewing ray despite occluders", "[depth]") {
  DepthScene scene;
  // An occluder 50 mm in front of the box over a quarter of the image.
  cv::Mat occluded = scene.sensor(cv::Rect(0, 0, 60, 60));
  occluded -= 50.0f;
  const Pose start = move_along_viewing_ray(scene.truth, -10.0);
  DepthRefinementConfig config;
  config.icp = false;
  const DepthRefinementResult r =
      refine_with_depth(start, scene.sensor, scene.mask, scene.camera, scene.render, config);
  REQUIRE(r.refined);
  // Translating along the central ray changes depth at a fixed pixel by exactly 10 mm only where the
  // surface faces the camera, so the median is close to, not exactly, 10 mm.
  CHECK(r.depth_offset_mm == Approx(10.0).margin(1.0));
  CHECK(translation_error_mm(r.after, scene.truth) < 1.0);
  CHECK(translation_error_mm(r.before, scene.truth) == Approx(10.0 * scene.truth.t.norm() / scene.truth.t.z()));
}

TEST_CASE("depth step and point-to-plane ICP recover a 10 mm / 3 degree offset", "[depth]") {
  DepthScene scene;
  const Pose start = perturb(scene.truth, 3.0, 10.0);
  const DepthRefinementResult r = refine_with_depth(start, scene.sensor, scene.mask, scene.camera, scene.render);
  REQUIRE(r.refined);
  INFO("depth step " << r.depth_offset_mm << " mm; ICP " << r.icp.iterations << " iterations, " << r.icp.correspondences
                     << " pairs, rms " << r.icp.rms_mm << " mm");
  CHECK(rotation_error_deg(r.before, scene.truth) == Approx(3.0));
  CHECK(translation_error_mm(r.before, scene.truth) == Approx(10.0));
  CHECK(translation_error_mm(r.after_depth_step, scene.truth) < translation_error_mm(r.before, scene.truth));
  CHECK(r.icp.converged);
  CHECK(rotation_error_deg(r.after, scene.truth) < 0.2);
  CHECK(translation_error_mm(r.after, scene.truth) < 0.5);
}

TEST_CASE("depth refinement without overlap or with bad images says so", "[depth]") {
  DepthScene scene;
  SECTION("no mask pixel") {
    const DepthRefinementResult r =
        refine_with_depth(scene.truth, scene.sensor, cv::Mat::zeros(120, 160, CV_32F), scene.camera, scene.render);
    CHECK_FALSE(r.refined);
    CHECK_THAT(r.reason, Catch::Contains("have both sensor and rendered depth"));
  }
  SECTION("uint16 depth is rejected with the expected format") {
    cv::Mat raw;
    scene.sensor.convertTo(raw, CV_16U);
    CHECK_THROWS_WITH(refine_with_depth(scene.truth, raw, scene.mask, scene.camera, scene.render),
                      Catch::Contains("sensor depth must be CV_32F 160 x 120"));
  }
  SECTION("a renderer returning the wrong size") {
    const DepthRenderer wrong = [](const Pose&) { return cv::Mat(10, 10, CV_32F, cv::Scalar(0)); };
    CHECK_THROWS_WITH(refine_with_depth(scene.truth, scene.sensor, scene.mask, scene.camera, wrong),
                      Catch::Contains("rendered depth must be CV_32F"));
  }
}
