// The depth stages on real data: LM-O test image 3 (Kinect depth), object 5 rendered by the OSMesa
// renderer through the DepthRenderer callback.
#include <catch2/catch.hpp>
#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "pose/depth_refinement.h"
#include "render/renderer.h"
#include "synthetic_scene.h"
#include "test_data.h"

using namespace rag6d;
using namespace rag6d::test;

namespace {

struct LmoDepthCrop {
  Intrinsics crop;  // a 200 x 200 window around the object, in the image's pixel grid
  Pose truth;
  cv::Mat sensor;  // CV_32F mm, 0 = no reading
};

// Object `obj_id` in LM-O scene 2, image 3.
LmoDepthCrop load_lmo_crop(int obj_id) {
  const std::string scene = lmo_dir() + "/test/000002/";
  std::ifstream gt_file(scene + "scene_gt.json"), camera_file(scene + "scene_camera.json");
  const nlohmann::json gt = nlohmann::json::parse(gt_file).at("3"), camera = nlohmann::json::parse(camera_file).at("3");
  LmoDepthCrop c;
  for (const nlohmann::json& entry : gt)
    if (entry.at("obj_id").get<int>() == obj_id) {
      const std::vector<double> r = entry.at("cam_R_m2c"), t = entry.at("cam_t_m2c");
      c.truth.R = Eigen::Map<const Eigen::Matrix<double, 3, 3, Eigen::RowMajor>>(r.data());
      c.truth.t = Eigen::Vector3d(t[0], t[1], t[2]);
    }
  const std::vector<double> k = camera.at("cam_K");
  const Intrinsics image{k[0], k[4], k[2], k[5], 640, 480};
  const Eigen::Vector2d centre = image.project(c.truth.t);
  const int x0 = std::clamp(int(centre.x()) - 100, 0, 440), y0 = std::clamp(int(centre.y()) - 100, 0, 280);
  c.crop = {image.fx, image.fy, image.cx - x0, image.cy - y0, 200, 200};
  cv::Mat depth = cv::imread(scene + "depth/000003.png", cv::IMREAD_ANYDEPTH);
  REQUIRE(depth.type() == CV_16U);
  depth(cv::Rect(x0, y0, 200, 200)).convertTo(c.sensor, CV_32F, camera.at("depth_scale").get<double>());
  return c;
}

// Median |sensor - rendered| over the mask pixels that have both.
double median_depth_gap(const cv::Mat& sensor, const cv::Mat& rendered, const cv::Mat& mask) {
  std::vector<float> gaps;
  for (int v = 0; v < sensor.rows; ++v)
    for (int u = 0; u < sensor.cols; ++u)
      if (mask.at<float>(v, u) > 0 && sensor.at<float>(v, u) > 0 && rendered.at<float>(v, u) > 0)
        gaps.push_back(std::abs(sensor.at<float>(v, u) - rendered.at<float>(v, u)));
  REQUIRE(gaps.size() > 100);
  std::nth_element(gaps.begin(), gaps.begin() + gaps.size() / 2, gaps.end());
  return gaps[gaps.size() / 2];
}

}  // namespace

TEST_CASE("depth step and ICP align a perturbed pose to the real LM-O Kinect depth", "[depth][lmo]") {
  REQUIRE_SHARED_DATA();
  const LmoDepthCrop c = load_lmo_crop(5);
  Renderer renderer;
  const MeshHandle mesh = renderer.upload(load_mesh(lmo_dir() + "/models/obj_000005.ply"));
  RenderOptions options;
  options.rgb = options.labels = false;
  const DepthRenderer render = [&](const Pose& pose) { return renderer.render(c.crop, mesh, pose, options).depth; };

  // The mask a network would predict: where the object is rendered at the ground truth and the
  // sensor agrees (occluders excluded).
  const cv::Mat at_truth = render(c.truth);
  cv::Mat mask(at_truth.size(), CV_32F, cv::Scalar(0));
  mask.setTo(1.0f, (at_truth > 0) & (cv::abs(c.sensor - at_truth) < 20.0f) & (c.sensor > 0));
  REQUIRE(cv::countNonZero(mask) > 1000);

  const Pose start = perturb(c.truth, 3.0, 10.0);
  const DepthRefinementResult r = refine_with_depth(start, c.sensor, mask, c.crop, render);
  REQUIRE(r.refined);
  const double gap_truth = median_depth_gap(c.sensor, at_truth, mask);
  const double gap_start = median_depth_gap(c.sensor, render(start), mask);
  const double gap_after = median_depth_gap(c.sensor, render(r.after), mask);
  INFO("median |sensor - rendered|: truth " << gap_truth << " mm, start " << gap_start << " mm, after " << gap_after
                                            << " mm; ICP " << r.icp.iterations << " iterations, rms " << r.icp.rms_mm
                                            << " mm; after vs truth " << rotation_error_deg(r.after, c.truth) << " deg "
                                            << translation_error_mm(r.after, c.truth) << " mm");
  CHECK(r.icp.converged);
  CHECK(gap_after < gap_start);
  CHECK(gap_after <= gap_truth + 0.5);  // at least as consistent with the sensor as the annotation
  // The annotation itself is off the Kinect depth by millimetres (docs/rendering.md), so the
  // comparison with it is loose.
  CHECK(rotation_error_deg(r.after, c.truth) < 2.0);
  CHECK(translation_error_mm(r.after, c.truth) < 10.0);

  // A different start converges to the same alignment.
  const DepthRefinementResult other = refine_with_depth(perturb(c.truth, -2.0, -8.0), c.sensor, mask, c.crop, render);
  CHECK(rotation_error_deg(other.after, r.after) < 0.3);
  CHECK(translation_error_mm(other.after, r.after) < 1.0);
}
