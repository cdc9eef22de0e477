#include <catch2/catch.hpp>

#include <Eigen/Geometry>
#include <cmath>
#include <opencv2/imgproc.hpp>

#include "synth/camera_model.h"
#include "synth/stable_rest.h"
#include "synth/synth_distractors.h"
#include "synth/synth_layout.h"
#include "synth/synth_lighting.h"

using namespace rag6d;

namespace {

const Intrinsics kCamera{286.2, 286.8, 159.5, 119.5, 320, 240};

cv::Mat grey_texture() { return cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(128)); }

// A smooth test image with edges: gradients and a few rectangles.
cv::Mat test_image() {
  cv::Mat image(60, 80, CV_8UC3);
  for (int v = 0; v < image.rows; ++v)
    for (int u = 0; u < image.cols; ++u) image.at<cv::Vec3b>(v, u) = cv::Vec3b(2 * u, 3 * v, 128);
  cv::rectangle(image, {10, 10}, {30, 40}, cv::Scalar(250, 250, 250), cv::FILLED);
  return image;
}

// Camera-model options with everything off.
CameraModelOptions no_camera_effects() {
  CameraModelOptions o;
  o.defocus_probability = o.motion_probability = 0;
  o.shot_noise_max = o.read_noise_max = 0;
  o.gamma_min = o.gamma_max = 1;
  return o;
}

double mean_abs_difference(const cv::Mat& a, const cv::Mat& b) {
  cv::Mat d;
  cv::absdiff(a, b, d);
  return cv::mean(d.reshape(1))[0];
}

double high_frequency_energy(const cv::Mat& bgr) {
  cv::Mat grey, laplacian;
  cv::cvtColor(bgr, grey, cv::COLOR_BGR2GRAY);
  cv::Laplacian(grey, laplacian, CV_32F);
  return cv::norm(laplacian);
}

}  // namespace

TEST_CASE("stable rest: a box let go at any orientation comes to rest on one of its faces") {
  const Placeable box = make_placeable(textured_box({100, 60, 30}, grey_texture()));
  Generator rng(5);
  for (int i = 0; i < 30; ++i) {
    const Eigen::Matrix3d R = settle_on_plane(box.support_points, box.centre_of_mass, random_rotation(rng));
    CHECK((R.transpose() * R - Eigen::Matrix3d::Identity()).norm() < 1e-9);
    // one of the box's axes points straight up or down
    CHECK(R.row(2).cwiseAbs().maxCoeff() > 0.999);
  }
  // a box standing on a corner tips onto a face; one lying flat stays as it is
  const Eigen::Matrix3d flat = Eigen::Matrix3d::Identity();
  CHECK((settle_on_plane(box.support_points, box.centre_of_mass, flat) - flat).norm() < 1e-12);
}

TEST_CASE("layout options: camera distance and elevation ranges, clustered items resting in stable poses") {
  const Placeable box = make_placeable(textured_box({60, 40, 20}, grey_texture()));
  const std::vector<LayoutItem> items(5, LayoutItem{&box, true});
  LayoutOptions o;
  o.camera_distance_min_mm = 700, o.camera_distance_max_mm = 900;
  o.elevation_min_deg = 30, o.elevation_max_deg = 40;
  o.resting_fraction = 1;
  o.cluster_radius = 2;
  int placed = 0;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    Generator rng(seed);
    const Layout layout = sample_layout(kCamera, items, 60, rng, o);
    CHECK(layout.camera_distance >= 700);
    CHECK(layout.camera_distance <= 900);
    const Pose camera_to_world = layout.world_to_camera.inverse();
    const double elevation = std::asin(camera_to_world.t.z() / camera_to_world.t.norm()) * 180 / M_PI;
    CHECK(elevation >= 30 - 1e-6);
    CHECK(elevation <= 40 + 1e-6);
    for (size_t i = 0; i < items.size(); ++i) {
      if (!layout.placed[i]) continue;
      ++placed;
      const Pose model_to_world = camera_to_world * layout.poses[i];
      CHECK(model_to_world.apply(box.sphere.center).head<2>().norm() <= 2 * 60 + 1e-6);  // within the cluster
      CHECK(model_to_world.R.row(2).cwiseAbs().maxCoeff() > 0.999);                      // on a face
    }
  }
  CHECK(placed >= 30);
  // the same seed gives the same layout
  Generator a(3), b(3);
  CHECK(sample_layout(kCamera, items, 60, a, o).world_to_camera.t ==
        sample_layout(kCamera, items, 60, b, o).world_to_camera.t);
}

TEST_CASE("lighting: colour temperature, exposure and ambient ranges") {
  const cv::Scalar white = colour_temperature(6500), warm = colour_temperature(3000), cold = colour_temperature(12000);
  for (int c = 0; c < 3; ++c) CHECK(white[c] == Approx(1));
  CHECK(warm[2] > warm[0]);  // BGR: more red than blue
  CHECK(cold[0] > cold[2]);
  LightingOptions o;
  o.ambient_min = 0.05, o.ambient_max = 0.1;
  o.exposure_min = 0.3, o.exposure_max = 0.4;
  o.temperature_min_k = o.temperature_max_k = 12000;
  Generator rng(1), same(1);
  const SceneLighting light = random_lighting(Pose{}, 500, rng, o);
  CHECK(light.lighting.ambient >= 0.05);
  CHECK(light.lighting.ambient <= 0.1);
  CHECK(std::max({light.gain[0], light.gain[1], light.gain[2]}) >= 0.3);
  CHECK(std::max({light.gain[0], light.gain[1], light.gain[2]}) <= 0.4);
  CHECK(light.gain[0] > light.gain[2]);  // blue-ish
  CHECK(random_lighting(Pose{}, 500, same, o).gain == light.gain);
}

TEST_CASE("camera model: each effect changes the image as it should, and repeats for a seed") {
  const cv::Mat original = test_image();
  auto apply = [&](const CameraModelOptions& o, uint64_t seed = 1) {
    cv::Mat image = original.clone();
    Generator rng(seed);
    apply_camera_model(image, rng, o);
    return image;
  };
  const CameraModelOptions off = no_camera_effects();
  CHECK(mean_abs_difference(apply(off), original) == 0);

  CameraModelOptions noise = off;
  noise.read_noise_max = 8;
  CHECK(mean_abs_difference(apply(noise, 2), original) > 0.5);
  CHECK(mean_abs_difference(apply(noise, 2), apply(noise, 2)) == 0);  // deterministic per seed
  CHECK(mean_abs_difference(apply(noise, 2), apply(noise, 3)) > 0);

  CameraModelOptions shot = off;
  shot.shot_noise_max = 2;
  CHECK(mean_abs_difference(apply(shot, 2), original) > 0.5);

  CameraModelOptions defocus = off;
  defocus.defocus_probability = 1, defocus.defocus_max_px = 2;
  CHECK(high_frequency_energy(apply(defocus)) < 0.8 * high_frequency_energy(original));
  CameraModelOptions motion = off;
  motion.motion_probability = 1, motion.motion_max_px = 8;
  CHECK(high_frequency_energy(apply(motion)) < 0.9 * high_frequency_energy(original));

  CameraModelOptions dark = off;
  dark.gamma_min = dark.gamma_max = 2;
  CHECK(cv::mean(apply(dark))[1] < cv::mean(original)[1] - 10);

  CameraModelOptions quality = off;
  quality.jpeg_quality_min = 40, quality.jpeg_quality_max = 60;
  for (uint64_t seed = 0; seed < 10; ++seed) {
    cv::Mat image = original.clone();
    Generator rng(seed);
    const int q = apply_camera_model(image, rng, quality);
    CHECK(q >= 40);
    CHECK(q <= 60);
  }
}
