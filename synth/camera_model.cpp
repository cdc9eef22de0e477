#include "synth/camera_model.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>

namespace rag6d {

namespace {

void motion_blur(cv::Mat& image, double length, double angle) {
  const int size = std::max(3, static_cast<int>(std::ceil(length)) | 1);
  cv::Mat kernel = cv::Mat::zeros(size, size, CV_32F);
  const cv::Point2d centre(size / 2.0, size / 2.0), half(0.5 * length * std::cos(angle), 0.5 * length * std::sin(angle));
  cv::line(kernel, centre - half, centre + half, cv::Scalar(1), 1, cv::LINE_AA);
  kernel /= cv::sum(kernel)[0];
  cv::filter2D(image, image, -1, kernel);
}

}  // namespace

int apply_camera_model(cv::Mat& bgr, Generator& rng, const CameraModelOptions& o) {
  if (rng.uniform() < o.defocus_probability && o.defocus_max_px > 0)
    cv::GaussianBlur(bgr, bgr, cv::Size(0, 0), rng.uniform(std::min(0.3, o.defocus_max_px), o.defocus_max_px));
  if (rng.uniform() < o.motion_probability && o.motion_max_px >= 1)
    motion_blur(bgr, rng.uniform(1, o.motion_max_px), rng.uniform(0, M_PI));

  cv::Mat image;
  bgr.convertTo(image, CV_32FC3);
  const double shot = rng.uniform(0, o.shot_noise_max), read = rng.uniform(0, o.read_noise_max);
  if (shot > 0 || read > 0) {
    // Gaussian approximations: shot noise of variance shot * intensity, read noise of variance read^2
    cv::Mat unit(image.size(), CV_32FC3);
    cv::RNG local(rng.engine()());
    local.fill(unit, cv::RNG::NORMAL, 0, 1);
    cv::Mat sigma;
    cv::sqrt(shot * cv::max(image, 0.0) + read * read, sigma);
    image += unit.mul(sigma);
  }
  const double gamma = rng.uniform(o.gamma_min, o.gamma_max);
  if (gamma != 1) {
    cv::max(image, 0.0, image);
    cv::pow(image / 255.0, gamma, image);
    image *= 255.0;
  }
  image.convertTo(bgr, CV_8UC3);  // rounds and saturates
  return static_cast<int>(rng.randint(o.jpeg_quality_min, o.jpeg_quality_max + 1));
}

}  // namespace rag6d
