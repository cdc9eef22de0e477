#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

#include <cmath>

#include "bop/gt_info.h"
#include "core/random.h"
#include "render/renderer.h"
#include "synth/builtin_objects.h"
#include "train/crop.h"
#include "train/crop_window.h"
#include "train/inference_crop.h"

using namespace rag6d;

namespace {

// Slightly different focal lengths, so that a crop rotation is not a plain image rotation.
const Intrinsics kCamera{572.4, 573.6, 325.3, 242.0, 640, 480};

Pose pose_at(const Eigen::Vector3d& axis_angle, const Eigen::Vector3d& t) {
  Pose p;
  p.R = Eigen::AngleAxisd(axis_angle.norm(), axis_angle.normalized()).toRotationMatrix();
  p.t = t;
  return p;
}

cv::Mat filled_circle(cv::Point centre, int radius) {
  cv::Mat mask = cv::Mat::zeros(kCamera.height, kCamera.width, CV_8U);
  cv::ellipse(mask, centre, cv::Size(radius, radius / 2), 30, 0, 360, cv::Scalar(255), cv::FILLED);
  return mask;
}

}  // namespace

TEST_CASE("a crop's K and pose map a 3D point to the crop pixel of its image pixel, with and without rotation") {
  Generator rng(5);
  for (double angle : {0.0, 0.7, -2.5, M_PI}) {
    const CropWindow window{{410.3, 150.8}, 173.4, angle};
    const CropCamera crop = crop_camera(kCamera, window, 112);
    INFO("angle " << angle);
    CHECK(crop.intrinsics.width == 112);
    CHECK(crop.intrinsics.fx == Approx(kCamera.fx * 112 / 173.4));
    // the window centre lands on the crop centre
    const Eigen::Vector2d centre = crop.crop_pixel(window.center);
    CHECK(centre.x() == Approx(55.5).margin(1e-9));
    CHECK(centre.y() == Approx(55.5).margin(1e-9));
    const Pose pose = pose_at({0.3, -1.2, 0.5}, {60, -40, 700});
    const Pose in_crop = crop.to_crop(pose);
    for (int i = 0; i < 20; ++i) {
      const Eigen::Vector3d x(rng.uniform(-80, 80), rng.uniform(-80, 80), rng.uniform(-80, 80));
      const Eigen::Vector2d in_image = kCamera.project(pose.apply(x));
      const Eigen::Vector2d through_crop = crop.intrinsics.project(in_crop.apply(x));
      CHECK((through_crop - crop.crop_pixel(in_image)).norm() < 1e-9);
    }
    const Pose back = crop.to_image(in_crop);
    CHECK((back.R - pose.R).norm() < 1e-12);
    CHECK((back.t - pose.t).norm() < 1e-12);
  }
}

TEST_CASE("rendering in the crop camera matches warping the full rendering") {
  const std::vector<BuiltinObject> objects = builtin_objects(12);
  Renderer renderer;
  const MeshHandle mesh = renderer.upload(objects[0].mesh);
  const Pose pose = pose_at({0.9, 0.4, -0.3}, {40, 20, 600});
  RenderOptions options;
  options.rgb = false;
  const cv::Mat full = renderer.render(kCamera, mesh, pose, options).depth > 0;
  for (double angle : {0.0, 0.9}) {
    const CropCamera crop = crop_camera(kCamera, mask_crop_window(full, kCamera, angle, 1.2), 96);
    const cv::Mat rendered = renderer.render(crop.intrinsics, mesh, crop.to_crop(pose), options).depth > 0;
    const cv::Mat warped = warp_to_crop(full, crop, cv::INTER_NEAREST);
    const double overlap = cv::countNonZero(rendered & warped), either = cv::countNonZero(rendered | warped);
    INFO("angle " << angle);
    CHECK(either > 2000);
    CHECK(overlap / either > 0.97);  // only the resampled boundary differs
  }
}

TEST_CASE("the centred mask crop is the box crop of the mask's BOP box, and rotated the mask stays tight and centred") {
  const cv::Mat mask = filled_circle({300, 200}, 80);
  const CropWindow from_mask = mask_crop_window(mask, kCamera, 0, 1.2);
  const CropWindow from_box = box_crop_window(box_from_bop_bbox(mask_bbox(mask)), 1.2);
  CHECK(from_mask.center.x() == Approx(from_box.center.x()));
  CHECK(from_mask.center.y() == Approx(from_box.center.y()));
  CHECK(from_mask.side == Approx(from_box.side));
  const std::array<int, 4> box = mask_bbox(mask);
  CHECK(from_box.side == Approx(1.2 * (std::max(box[2], box[3]) + 1)));  // w + 1 pixel columns

  for (double angle : {0.0, 0.6, 2.0}) {
    const CropCamera crop = crop_camera(kCamera, mask_crop_window(mask, kCamera, angle, 1.25), 100);
    const cv::Mat in_crop = warp_to_crop(mask, crop, cv::INTER_NEAREST);
    const cv::Rect box = cv::boundingRect(in_crop);
    INFO("angle " << angle << " box " << box);
    CHECK(std::max(box.width, box.height) == Approx(80).margin(1.5));  // 100 / 1.25
    CHECK(box.x + 0.5 * box.width == Approx(50).margin(1.5));
    CHECK(box.y + 0.5 * box.height == Approx(50).margin(1.5));
    CHECK(cv::countNonZero(in_crop) > 0.5 * 80 * 40);
  }
  CHECK_THROWS_WITH(mask_crop_window(cv::Mat::zeros(10, 10, CV_8U), kCamera, 0, 1.2), Catch::Contains("empty"));
}

TEST_CASE("a detection box (pixel edges at integers) and a BOP box (pixel centres) give the same crop") {
  const CropBox bop = box_from_bop_bbox({100, 50, 39, 19});         // pixels 100..139, 50..69
  const CropBox detection = box_from_detection({100, 50, 40, 20});  // the same pixels as a COCO box
  CHECK(bop.center.x() == Approx(detection.center.x()));
  CHECK(bop.center.y() == Approx(detection.center.y()));
  CHECK(bop.width == Approx(detection.width));
  CHECK(bop.height == Approx(detection.height));
}

TEST_CASE("random rotated-mask crops keep the whole mask in the crop and vary with the seed") {
  const cv::Mat mask = filled_circle({200, 300}, 60);
  const int area = cv::countNonZero(mask);
  CropJitter jitter;
  std::vector<double> angles;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    Generator rng(seed);
    const CropWindow w = random_mask_crop_window(mask, kCamera, 1.2, jitter, rng);
    angles.push_back(w.angle);
    const CropCamera crop = crop_camera(kCamera, w, 64);
    const cv::Mat in_crop = warp_to_crop(mask, crop, cv::INTER_LINEAR);
    // all of the mask's mass arrives in the crop (up to resampling at its edge)
    const double mass = cv::sum(in_crop)[0] / 255 / std::pow(crop.intrinsics.fx / kCamera.fx, 2);
    INFO("seed " << seed);
    CHECK(mass == Approx(area).epsilon(0.06));
    CHECK(std::abs(w.angle) <= M_PI);
  }
  CHECK(*std::max_element(angles.begin(), angles.end()) - *std::min_element(angles.begin(), angles.end()) > 1);
  Generator a(7), b(7);
  CHECK(random_mask_crop_window(mask, kCamera, 1.2, jitter, a).center ==
        random_mask_crop_window(mask, kCamera, 1.2, jitter, b).center);
}

TEST_CASE("the inference crop is the network input of the centred box crop, and poses go back to the image") {
  cv::Mat bgr(kCamera.height, kCamera.width, CV_8UC3, cv::Scalar(0, 0, 0));
  cv::rectangle(bgr, cv::Rect(300, 200, 40, 20), cv::Scalar(255, 128, 0), cv::FILLED);  // blue-ish in BGR
  const CropBox box = box_from_detection({300, 200, 40, 20});
  const InferenceCrop crop = inference_crop(bgr, kCamera, box, 1.5, 56, "imagenet", 0.3);
  CHECK(crop.image.shape() == Shape{1, 3, 56, 56});
  CHECK(crop.camera.intrinsics.fx == Approx(kCamera.fx * 56 / 60));
  const Eigen::Vector2d centre = crop.camera.crop_pixel(box.center);
  CHECK(centre.x() == Approx(27.5));
  CHECK(centre.y() == Approx(27.5));
  // RGB order: the rectangle's red is 0, its blue 1
  const cv::Vec3f inside = crop.rgb.at<cv::Vec3f>(27, 27);
  CHECK(inside[0] == Approx(0).margin(1e-6));
  CHECK(inside[2] == Approx(1).margin(1e-6));
  CHECK(crop.image.at({0, 2, 27, 27}) == Approx((1 - 0.406) / 0.225).epsilon(1e-5));
  const Pose pose = pose_at({0.2, 0.1, 0.4}, {5, 5, 500});
  const Pose back = crop.camera.to_image(crop.camera.to_crop(pose));
  CHECK((back.R - pose.R).norm() < 1e-12);
}
