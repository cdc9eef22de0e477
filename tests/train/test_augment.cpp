#include <catch2/catch.hpp>

#include <opencv2/imgproc.hpp>

#include "train/augment.h"
#include "train/image_degradations.h"
#include "train/occluding_patches.h"

using namespace rag6d;

namespace {

// A gradient with a checkerboard, so that blur changes it too.
cv::Mat test_image() {
  cv::Mat rgb(48, 48, CV_32FC3);
  for (int y = 0; y < 48; ++y)
    for (int x = 0; x < 48; ++x) rgb.at<cv::Vec3f>(y, x) = {x / 47.f, y / 47.f, (x / 4 + y / 4) % 2 ? 0.8f : 0.2f};
  return rgb;
}

AugmentConfig none() {
  AugmentConfig c;
  for (const auto& [key, probability] : augment_probabilities()) c.*probability = 0;
  return c;
}

AugmentConfig only(double AugmentConfig::*probability) {
  AugmentConfig c = none();
  c.*probability = 1;
  return c;
}

double difference(const cv::Mat& a, const cv::Mat& b) { return cv::norm(a, b, cv::NORM_L1) / a.total(); }

// Energy of the Laplacian: how much fine detail there is.
double detail(const cv::Mat& rgb) {
  cv::Mat grey, laplacian;
  cv::cvtColor(rgb, grey, cv::COLOR_RGB2GRAY);
  cv::Laplacian(grey, laplacian, CV_32F);
  return cv::norm(laplacian(cv::Rect(4, 4, grey.cols - 8, grey.rows - 8)), cv::NORM_L2SQR);
}

cv::Mat augmented(double AugmentConfig::*probability, uint64_t seed, const cv::Mat& image = test_image()) {
  cv::Mat out = image.clone();
  Generator g(seed);
  augment_crop(out, only(probability), g);
  return out;
}

}  // namespace

TEST_CASE("every augmentation is deterministic for a seed, changes the crop, stays in [0, 1] and switches off") {
  const cv::Mat original = test_image();
  for (const auto& [key, p] : augment_probabilities()) {
    INFO(key);
    const cv::Mat a = augmented(p, 3), b = augmented(p, 3), c = augmented(p, 4);
    CHECK(difference(a, b) == 0);
    CHECK(difference(a, original) > 1e-3);
    CHECK(difference(a, c) > 0);
    double lo = 0, hi = 0;
    cv::minMaxLoc(a.reshape(1), &lo, &hi);
    CHECK(lo >= 0);
    CHECK(hi <= 1);
  }
  cv::Mat unchanged = original.clone();
  Generator g(1);
  CHECK(cv::countNonZero(augment_crop(unchanged, none(), g)) == 0);
  CHECK(difference(unchanged, original) == 0);
}

TEST_CASE("the default augmentation is deterministic per seed and varies between seeds") {
  const AugmentConfig defaults;
  cv::Mat a = test_image(), b = test_image(), c = test_image();
  Generator ga(11), gb(11), gc(12);
  const cv::Mat ma = augment_crop(a, defaults, ga), mb = augment_crop(b, defaults, gb);
  augment_crop(c, defaults, gc);
  CHECK(difference(a, b) == 0);
  CHECK(cv::countNonZero(ma != mb) == 0);
  CHECK(difference(a, c) > 0);
}

TEST_CASE("colour jitter with zero ranges and no hue shift keeps the image") {
  AugmentConfig c = only(&AugmentConfig::color_probability);
  c.brightness = c.contrast = c.saturation = c.hue = 0;
  cv::Mat image = test_image();
  Generator g(2);
  augment_crop(image, c, g);
  CHECK(difference(image, test_image()) < 1e-5);
}

TEST_CASE("white balance scales each channel by one factor, and warms or cools the image") {
  const cv::Mat original =
      cv::Mat(16, 16, CV_32FC3, cv::Scalar(0.5, 0.5, 0.5)) + test_image()(cv::Rect(0, 0, 16, 16)) * 0.3;
  AugmentConfig c = only(&AugmentConfig::white_balance_probability);
  c.max_channel_gain = 0;
  double warmest = 1, coolest = 1;
  for (uint64_t seed = 0; seed < 8; ++seed) {
    cv::Mat image = original.clone();
    Generator g(seed);
    augment_crop(image, c, g);
    std::vector<cv::Mat> in, out;
    cv::split(original, in);
    cv::split(image, out);
    const double red = out[0].at<float>(3, 5) / in[0].at<float>(3, 5);
    for (int ch = 0; ch < 3; ++ch) {
      const double gain = out[ch].at<float>(3, 5) / in[ch].at<float>(3, 5);
      CHECK(cv::norm(out[ch], in[ch] * gain, cv::NORM_INF) < 1e-5);
    }
    CHECK(cv::norm(out[1], in[1], cv::NORM_INF) < 1e-6);  // green keeps its gain without max_channel_gain
    warmest = std::max(warmest, red);
    coolest = std::min(coolest, red);
  }
  CHECK(warmest > 1.05);
  CHECK(coolest < 0.95);
}

TEST_CASE("gamma keeps black, white and the order of intensities") {
  cv::Mat ramp(1, 256, CV_32FC3);
  for (int x = 0; x < 256; ++x) ramp.at<cv::Vec3f>(0, x) = cv::Vec3f::all(x / 255.f);
  const cv::Mat out = augmented(&AugmentConfig::gamma_probability, 5, ramp);
  CHECK(out.at<cv::Vec3f>(0, 0)[0] == Approx(0).margin(1e-6));
  CHECK(out.at<cv::Vec3f>(0, 255)[0] == Approx(1));
  for (int x = 1; x < 256; ++x) CHECK(out.at<cv::Vec3f>(0, x)[0] >= out.at<cv::Vec3f>(0, x - 1)[0]);
  CHECK(difference(out, ramp) > 1e-3);
}

TEST_CASE("blurs remove detail and sharpening adds it") {
  const cv::Mat original = test_image();
  CHECK(detail(augmented(&AugmentConfig::blur_probability, 1)) < 0.8 * detail(original));
  CHECK(detail(augmented(&AugmentConfig::motion_blur_probability, 1)) < 0.8 * detail(original));
  CHECK(detail(augmented(&AugmentConfig::sharpen_probability, 1)) > 1.1 * detail(original));
  cv::Mat horizontal = original.clone();
  motion_blur(horizontal, 5, 0);  // along x only: the rows of a vertical gradient stay flat
  cv::Mat rows(48, 48, CV_32FC3);
  for (int y = 0; y < 48; ++y) rows.row(y).setTo(cv::Scalar::all(y / 47.0));
  cv::Mat blurred_rows = rows.clone();
  motion_blur(blurred_rows, 5, 0);
  CHECK(cv::norm(blurred_rows, rows, cv::NORM_INF) < 1e-5);
}

TEST_CASE("noise keeps the mean, and shot noise grows with the intensity and leaves black black") {
  const cv::Mat grey(64, 64, CV_32FC3, cv::Scalar::all(0.5));
  for (double AugmentConfig::*p : {&AugmentConfig::noise_probability, &AugmentConfig::shot_noise_probability}) {
    const cv::Mat out = augmented(p, 7, grey);
    CHECK(cv::mean(out)[0] == Approx(0.5).margin(0.01));
    CHECK(difference(out, grey) > 1e-3);
  }
  cv::Mat split(64, 64, CV_32FC3, cv::Scalar::all(0));
  split(cv::Rect(32, 0, 32, 64)).setTo(cv::Scalar::all(0.8));
  cv::Mat noisy = split.clone();
  Generator g(3);
  shot_noise(noisy, 0.1, g);
  CHECK(cv::norm(noisy(cv::Rect(0, 0, 32, 64)), cv::NORM_INF) == 0);
  cv::Scalar mean, stddev;
  cv::meanStdDev(noisy(cv::Rect(32, 0, 32, 64)).reshape(1), mean, stddev);
  CHECK(stddev[0] == Approx(0.1 * std::sqrt(0.8)).epsilon(0.1));
}

TEST_CASE("Bayer demosaicking keeps a flat colour and blurs colour at edges, for every phase") {
  const cv::Mat flat(16, 16, CV_32FC3, cv::Scalar(0.2, 0.6, 0.8));
  for (int phase = 0; phase < 4; ++phase)
    for (bool edge_aware : {false, true}) {
      INFO("phase " << phase << " edge-aware " << edge_aware);
      cv::Mat out = flat.clone();
      bayer_demosaic(out, phase, edge_aware);
      CHECK(cv::norm(out(cv::Rect(2, 2, 12, 12)), flat(cv::Rect(2, 2, 12, 12)), cv::NORM_INF) < 1.5 / 255);
      cv::Mat edges = test_image();
      bayer_demosaic(edges, phase, edge_aware);
      CHECK(difference(edges, test_image()) > 1e-3);
    }
}

TEST_CASE("CLAHE raises the contrast of a dim, flat crop") {
  cv::Mat dim = test_image() * 0.2 + cv::Scalar::all(0.1);
  cv::Scalar mean_before, before, mean_after, after;
  cv::meanStdDev(dim.reshape(1), mean_before, before);
  cv::meanStdDev(augmented(&AugmentConfig::clahe_probability, 2, dim).reshape(1), mean_after, after);
  CHECK(after[0] > 1.2 * before[0]);
}

TEST_CASE("JPEG re-compression quantises to 8 bits and keeps the picture") {
  const cv::Mat out = augmented(&AugmentConfig::jpeg_probability, 4);
  CHECK(cv::PSNR(out, test_image(), 1.0) > 20);  // dB
  cv::Mat scaled = out * 255, rounded;
  scaled.convertTo(rounded, CV_8UC3);
  rounded.convertTo(rounded, CV_32FC3);
  CHECK(cv::norm(scaled, rounded, cv::NORM_INF) < 1e-3);
}

TEST_CASE("occluding patches change only the pixels of the mask they return, and are not all flat") {
  const cv::Mat original = test_image();
  int flat = 0, textured = 0;
  for (uint64_t seed = 0; seed < 16; ++seed) {
    cv::Mat image = original.clone();
    Generator g(seed);
    const cv::Mat covered = paste_occluding_patches(image, 1, 0.4, g);
    REQUIRE(cv::countNonZero(covered) > 0);
    std::vector<cv::Mat> changed;
    cv::split(image != original, changed);
    CHECK(cv::countNonZero((changed[0] | changed[1] | changed[2]) & ~covered) == 0);
    cv::Mat grey;
    cv::cvtColor(image, grey, cv::COLOR_RGB2GRAY);
    cv::Scalar mean, stddev;
    cv::meanStdDev(grey, mean, stddev, covered);
    ++(stddev[0] < 1e-6 ? flat : textured);
  }
  CHECK(flat >= 1);
  CHECK(textured >= 6);
}
