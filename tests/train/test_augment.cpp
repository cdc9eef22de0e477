#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

#include "train/augment.h"

using namespace rag6d;

namespace {

// A gradient with a checkerboard, so that blur changes it too.
cv::Mat test_image() {
  cv::Mat rgb(48, 48, CV_32FC3);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) rgb.at<cv::Vec3f>(y, x) = {x / 47.f, y / 47.f, (x / 4 + y / 4) % 2 ? 0.8f : 0.2f};
  return rgb;
}

AugmentConfig only(double AugmentConfig::*probability) {
  AugmentConfig c;
  c.color_probability = c.blur_probability = c.noise_probability = c.dropout_probability = 0;
  c.*probability = 1;
  return c;
}

double difference(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_L1) / a.total(); }

}  // namespace

TEST_CASE("augmentations are deterministic for a seed, stay in [0, 1] and can be switched off") {
  const cv::Mat original = test_image();
  for (double AugmentConfig::*p : {&AugmentConfig::color_probability, &AugmentConfig::blur_probability,
                                   &AugmentConfig::noise_probability, &AugmentConfig::dropout_probability}) {
    cv::Mat a = original.clone(), b = original.clone(), c = original.clone();
    Generator ga(3), gb(3), gc(4);
    augment_crop(a, only(p), ga);
    augment_crop(b, only(p), gb);
    augment_crop(c, only(p), gc);
    CHECK(difference(a, b) == 0);
    CHECK(difference(a, original) > 1e-3);
    CHECK(difference(a, c) > 0);
    double lo = 0, hi = 0;
    cv::minMaxLoc(a.reshape(1), &lo, &hi);
    CHECK(lo >= 0);
    CHECK(hi <= 1);
  }
  AugmentConfig off = only(&AugmentConfig::blur_probability);
  off.blur_probability = 0;
  cv::Mat unchanged = original.clone();
  Generator g(1);
  augment_crop(unchanged, off, g);
  CHECK(difference(unchanged, original) == 0);
}

TEST_CASE("colour jitter with zero ranges and no hue shift keeps the image") {
  AugmentConfig c = only(&AugmentConfig::color_probability);
  c.brightness = c.contrast = c.saturation = c.hue = 0;
  cv::Mat image = test_image();
  Generator g(2);
  augment_crop(image, c, g);
  CHECK(difference(image, test_image()) < 1e-5);
}
