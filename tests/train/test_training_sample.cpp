#include <catch2/catch.hpp>

#include <filesystem>
#include <opencv2/imgproc.hpp>

#include "bop/bop_images.h"
#include "test_data.h"
#include "train/test_datasets.h"
#include "train/training_sample.h"

using namespace rag6d;
namespace fs = std::filesystem;

namespace {

SampleOptions options(bool augment) {
  SampleOptions o;
  o.crop_size = 64;
  o.n_pos = 300;
  o.n_neg = 200;
  o.augment = augment;
  return o;
}

}  // namespace

TEST_CASE("positive coordinates are the normalised model points seen at the sampled crop pixels") {
  test::TinyTrainingSet& f = test::tiny_training_set();
  REQUIRE(f.instances.size() >= 4);
  for (bool augment : {false, true}) {
    TrainingSampleBuilder builder(f.data, "train", f.models, options(augment));
    for (size_t n = 0; n < 4; ++n) {
      const TrainingInstance& instance = f.instances[n];
      const std::optional<TrainingSample> s = builder.build(instance, 100 + n);
      REQUIRE(s);
      INFO("augment " << augment << " instance " << n);
      const ObjectModel& model = f.models.at(instance.obj_id);
      const Intrinsics camera = Intrinsics::from_K(instance.K, 320, 240);
      REQUIRE(s->samples.pixels.size() == 300);
      REQUIRE(s->samples.positive_coords.shape() == Shape{300, 3});
      const std::vector<float> coords = s->samples.positive_coords.to_floats();
      double worst_crop = 0, worst_image = 0;
      for (size_t i = 0; i < 300; ++i) {
        const int64_t pixel = s->samples.pixels[i];
        const Eigen::Vector2d at(pixel % 64, pixel / 64);
        CHECK(s->mask.at<uint8_t>(static_cast<int>(at.y()), static_cast<int>(at.x())) == 1);
        const Eigen::Vector3d normalised(coords[3 * i], coords[3 * i + 1], coords[3 * i + 2]);
        CHECK(normalised.norm() <= 1.0001);
        const Eigen::Vector3d x_mm = model.sphere.center + model.sphere.radius * normalised;
        // the point seen at the pixel projects back onto it, in the crop camera...
        worst_crop = std::max(worst_crop, (s->crop.intrinsics.project(s->pose.apply(x_mm)) - at).norm());
        // ... and through the original camera and pose, mapped into the crop
        const Eigen::Vector2d via_image = s->crop.crop_pixel(camera.project(instance.pose.apply(x_mm)));
        worst_image = std::max(worst_image, (via_image - at).norm());
      }
      CHECK(worst_crop < 0.01);
      CHECK(worst_image < 0.01);
      CHECK(s->samples.negative_coords.shape() == Shape{200, 3});
      const std::vector<float> negatives = s->samples.negative_coords.to_floats();
      for (size_t i = 0; i < 200; ++i)
        CHECK(Eigen::Vector3d(negatives[3 * i], negatives[3 * i + 1], negatives[3 * i + 2]).norm() <= 1.0001);
    }
  }
}

TEST_CASE("the crop mask is the warped mask_visib within the rendered object, and samples depend only on the seed") {
  test::TinyTrainingSet& f = test::tiny_training_set();
  TrainingSampleBuilder builder(f.data, "train", f.models, options(true));
  const TrainingInstance& instance = f.instances[1];
  const TrainingSample a = *builder.build(instance, 9), b = *builder.build(instance, 9),
                       c = *builder.build(instance, 10);
  CHECK(cv::norm(a.rgb, b.rgb, cv::NORM_INF) == 0);
  CHECK(a.samples.pixels == b.samples.pixels);
  CHECK(a.samples.negative_coords.to_floats() == b.samples.negative_coords.to_floats());
  CHECK(a.samples.pixels != c.samples.pixels);
  const cv::Mat visib =
      bop::read_mask(f.data.mask_path("train", instance.scene_id, instance.im_id, instance.gt_id, true));
  const cv::Mat warped = warp_to_crop(visib, a.crop, cv::INTER_NEAREST) > 0;
  CHECK(cv::countNonZero((a.mask > 0) & ~warped) == 0);
  CHECK(cv::countNonZero(a.mask) > 0.9 * cv::countNonZero(warped));
  double lo = 0, hi = 0;
  cv::minMaxLoc(a.rgb.reshape(1), &lo, &hi);
  CHECK(lo >= 0);
  CHECK(hi <= 1);
}

TEST_CASE("the whole mask is the rendered silhouette: it holds the visible mask and matches BOP's full mask") {
  test::TinyTrainingSet& f = test::tiny_training_set();
  TrainingSampleBuilder builder(f.data, "train", f.models, options(false));
  int occluded = 0;
  for (const TrainingInstance& instance : f.instances) {
    const std::optional<TrainingSample> s = builder.build(instance, 3);
    if (!s) continue;
    CHECK(cv::countNonZero(s->mask & ~s->whole_mask) == 0);
    const cv::Mat full = warp_to_crop(
        bop::read_mask(f.data.mask_path("train", instance.scene_id, instance.im_id, instance.gt_id, false)), s->crop,
        cv::INTER_NEAREST) > 0;
    const double both = cv::countNonZero(full & (s->whole_mask > 0)), either = cv::countNonZero(full | (s->whole_mask > 0));
    CHECK(both > 0.9 * either);
    occluded += cv::countNonZero(s->whole_mask) > cv::countNonZero(s->mask);
  }
  CHECK(occluded > 0);  // some instances are partly hidden, so the two masks differ
}

TEST_CASE("a crop of an instance whose mask_visib is empty gives no sample") {
  test::TinyTrainingSet& f = test::tiny_training_set();
  const TrainingInstance& instance = f.instances[0];
  const fs::path copy = f.root / "empty_mask";
  fs::copy(f.data.root(), copy, fs::copy_options::recursive);
  const bop::BopDataset broken(copy.string());
  const std::string mask = broken.mask_path("train", instance.scene_id, instance.im_id, instance.gt_id, true);
  bop::write_mask(mask, cv::Mat::zeros(240, 320, CV_8U));
  TrainingSampleBuilder builder(broken, "train", f.models, options(false));
  CHECK_FALSE(builder.build(instance, 1).has_value());
  CHECK(builder.build(f.instances[1], 1).has_value());
}
