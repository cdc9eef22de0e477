#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

#include "core/random.h"
#include "train/crop.h"
#include "train/inference_crop.h"
#include "train/input_normalization.h"
#include "train/training_batch.h"

using namespace rag6d;

namespace {

const Intrinsics kCamera{572.4, 573.6, 325.3, 242.0, 640, 480};
const CropBox kBox = box_from_detection({280, 180, 80, 60});

// A textured scene: smooth colour blobs with some grain, values well inside (0, 255).
cv::Mat scene() {
  cv::Mat coarse(12, 16, CV_8UC3), bgr;
  cv::RNG(5).fill(coarse, cv::RNG::UNIFORM, 60, 200);
  cv::resize(coarse, bgr, cv::Size(kCamera.width, kCamera.height), 0, 0, cv::INTER_CUBIC);
  return bgr;
}

double max_difference(const Tensor& a, const Tensor& b) {
  const std::vector<float> x = a.to_floats(), y = b.to_floats();
  double m = 0;
  for (size_t i = 0; i < x.size(); ++i) m = std::max(m, std::abs(double(x[i]) - y[i]));
  return m;
}

}  // namespace

TEST_CASE("per_crop normalisation standardises each channel of each crop") {
  Generator g(3);
  cv::Mat a(8, 8, CV_32FC3), b(8, 8, CV_32FC3, cv::Scalar(0.3, 0.3, 0.3));
  cv::RNG(1).fill(a, cv::RNG::UNIFORM, 0.0, 1.0);
  const Tensor t = image_tensor({a, b}, "per_crop");
  for (int c = 0; c < 3; ++c) {
    const std::vector<float> plane = t.select(0, 0).select(0, c).contiguous().to_floats();
    double sum = 0, sum_sq = 0;
    for (float v : plane) sum += v, sum_sq += double(v) * v;
    CHECK(sum / plane.size() == Approx(0).margin(1e-5));
    CHECK(sum_sq / plane.size() == Approx(1).epsilon(1e-4));
    // a flat crop maps to zeros, not to amplified rounding noise (the std floor)
    for (float v : t.select(0, 1).select(0, c).contiguous().to_floats()) CHECK(std::abs(v) < 1e-4);
  }
  CHECK_THROWS_WITH(image_tensor({a}, "global"), Catch::Contains("model.input_normalization 'global'"));
}

TEST_CASE("training batches and inference crops are normalised by the same code") {
  const cv::Mat bgr = scene();
  for (const std::string mode : {"imagenet", "per_crop"}) {
    const InferenceCrop crop = inference_crop(bgr, kCamera, kBox, 1.2, 32, mode);
    TrainingSample sample;
    sample.rgb = crop.rgb.clone();
    sample.mask = cv::Mat::ones(32, 32, CV_8U);
    const TrainingBatch batch = collate({sample}, mode);
    CHECK(max_difference(batch.images, crop.image) == 0);
  }
}

TEST_CASE("per_crop normalisation undoes a global gain, offset and colour cast of the camera") {
  const cv::Mat bgr = scene();
  cv::Mat cast;  // dim, blue-tinted, with a black level: B x 0.7 + 12, G x 0.5 + 8, R x 0.35 + 5
  bgr.convertTo(cast, CV_32FC3);
  cv::multiply(cast, cv::Scalar(0.7, 0.5, 0.35), cast);
  cast += cv::Scalar(12, 8, 5);
  cast.convertTo(cast, CV_8UC3);
  const Tensor reference = inference_crop(bgr, kCamera, kBox, 1.2, 32, "per_crop").image;
  const Tensor shifted = inference_crop(cast, kCamera, kBox, 1.2, 32, "per_crop").image;
  // 8-bit rounding of the dimmed image is all that is left (a channel of std ~30 levels: ~0.05)
  CHECK(max_difference(reference, shifted) < 0.1);
  const double imagenet = max_difference(inference_crop(bgr, kCamera, kBox, 1.2, 32, "imagenet").image,
                                         inference_crop(cast, kCamera, kBox, 1.2, 32, "imagenet").image);
  CHECK(imagenet > 1);
}

TEST_CASE("inference refuses a checkpoint trained with another input normalisation") {
  ModelConfig model;
  model.input_normalization = "per_crop";
  CHECK_NOTHROW(check_input_normalization(R"({"model": {"input_normalization": "per_crop"}})", model, "c.safetensors"));
  CHECK_THROWS_WITH(
      check_input_normalization(R"({"model": {"input_normalization": "imagenet"}})", model, "c.safetensors"),
      Catch::Contains("c.safetensors: the checkpoint was trained with model.input_normalization \"imagenet\""));
  // checkpoints from before the option were trained on ImageNet-normalised crops
  CHECK_THROWS_WITH(check_input_normalization(R"({"model": {"crop": 64}})", model, "old.safetensors"),
                    Catch::Contains("\"imagenet\""));
  model.input_normalization = "imagenet";
  CHECK_NOTHROW(check_input_normalization(R"({"model": {"crop": 64}})", model, "old.safetensors"));
}
