#include "train/occluding_patches.h"

#include <opencv2/imgproc.hpp>

#include <algorithm>

namespace rag6d {

namespace {

cv::Scalar random_colour(Generator& rng) { return {rng.uniform(), rng.uniform(), rng.uniform()}; }

// A random colour field of 2..6 cells a side, upsampled smoothly, with a little fine grain.
cv::Mat smooth_texture(cv::Size size, Generator& rng) {
  const int cells = static_cast<int>(rng.randint(2, 7));
  cv::Mat coarse(cells, cells, CV_32FC3);
  cv::RNG cv_rng(rng.engine()());
  cv_rng.fill(coarse, cv::RNG::UNIFORM, 0.0, 1.0);
  cv::Mat texture, grain(size, CV_32FC3);
  cv::resize(coarse, texture, size, 0, 0, cv::INTER_CUBIC);
  cv_rng.fill(grain, cv::RNG::NORMAL, 0.0, 0.03);
  return texture + grain;
}

cv::Mat patch_fill(const cv::Mat& rgb, cv::Size size, Generator& rng) {
  switch (rng.randint(0, 4)) {
    case 0:
      return cv::Mat(size, CV_32FC3, random_colour(rng));
    case 1: {
      cv::Mat noise(size, CV_32FC3);
      cv::RNG(rng.engine()()).fill(noise, cv::RNG::UNIFORM, 0.0, 1.0);
      return noise;
    }
    case 2:
      return smooth_texture(size, rng);
    default: {  // another part of the crop, flipped about a random axis
      const int x = static_cast<int>(rng.randint(0, rgb.cols - size.width + 1));
      const int y = static_cast<int>(rng.randint(0, rgb.rows - size.height + 1));
      cv::Mat copy;
      cv::flip(rgb(cv::Rect(x, y, size.width, size.height)), copy, static_cast<int>(rng.randint(-1, 2)));
      return copy;
    }
  }
}

}  // namespace

cv::Mat paste_occluding_patches(cv::Mat& rgb, int max_patches, double max_size, Generator& rng) {
  cv::Mat covered = cv::Mat::zeros(rgb.size(), CV_8U);
  const int side = std::min(rgb.rows, rgb.cols);
  const int largest = std::max(2, static_cast<int>(max_size * side)), smallest = std::max(1, side / 20);
  const int patches = static_cast<int>(rng.randint(1, std::max(1, max_patches) + 1));
  for (int i = 0; i < patches; ++i) {
    // Braced initialisers evaluate left to right: the draws keep their order on every compiler.
    const cv::Size size{static_cast<int>(rng.randint(std::min(smallest, largest), largest + 1)),
                        static_cast<int>(rng.randint(std::min(smallest, largest), largest + 1))};
    const cv::Rect where{static_cast<int>(rng.randint(0, rgb.cols - size.width + 1)),
                         static_cast<int>(rng.randint(0, rgb.rows - size.height + 1)), size.width, size.height};
    cv::Mat shape(size, CV_8U, cv::Scalar(255));
    if (rng.uniform() < 0.5) {
      shape.setTo(0);
      cv::ellipse(shape, cv::Point(size.width / 2, size.height / 2), cv::Size(size.width / 2, size.height / 2), 0, 0,
                  360, cv::Scalar(255), cv::FILLED);
    }
    patch_fill(rgb, size, rng).copyTo(rgb(where), shape);
    covered(where).setTo(255, shape);
  }
  return covered;
}

}  // namespace rag6d
