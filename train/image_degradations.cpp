#include "train/image_degradations.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

namespace rag6d {

namespace {

cv::Mat to_8bit(const cv::Mat& rgb) {
  cv::Mat out;
  rgb.convertTo(out, CV_8UC3, 255.0);  // saturates
  return out;
}

cv::Mat normal_noise(cv::Size size, double stddev, Generator& rng) {
  cv::Mat noise(size, CV_32FC3);
  cv::RNG cv_rng(rng.engine()());
  cv_rng.fill(noise, cv::RNG::NORMAL, 0.0, stddev);
  return noise;
}

}  // namespace

void motion_blur(cv::Mat& rgb, int length, double angle) {
  if (length < 3 || length % 2 == 0) throw std::invalid_argument("motion_blur: the length must be odd and >= 3");
  cv::Mat kernel = cv::Mat::zeros(length, length, CV_32F);
  const double r = 0.5 * (length - 1), c = std::cos(angle) * r, s = std::sin(angle) * r;
  cv::line(kernel, cv::Point(cvRound(r - c), cvRound(r - s)), cv::Point(cvRound(r + c), cvRound(r + s)), cv::Scalar(1),
           1, cv::LINE_AA);
  kernel /= cv::sum(kernel)[0];
  cv::filter2D(rgb, rgb, -1, kernel, cv::Point(-1, -1), 0, cv::BORDER_REFLECT);
}

void shot_noise(cv::Mat& rgb, double k, Generator& rng) {
  cv::Mat amplitude;
  cv::sqrt(cv::max(rgb, 0.0), amplitude);
  rgb += normal_noise(rgb.size(), k, rng).mul(amplitude);
}

void gaussian_noise(cv::Mat& rgb, double stddev, Generator& rng) { rgb += normal_noise(rgb.size(), stddev, rng); }

void bayer_demosaic(cv::Mat& rgb, int phase, bool edge_aware) {
  if (phase < 0 || phase > 3) throw std::invalid_argument("bayer_demosaic: the phase must be 0..3");
  // OpenCV names a pattern by the second row's second and third pixels (for BGR output): red at (0, 0)
  // of the 2 x 2 cell is BayerBG, at (0, 1) BayerGB, at (1, 0) BayerGR, at (1, 1) BayerRG.
  const int codes[2][4] = {
      {cv::COLOR_BayerBG2BGR, cv::COLOR_BayerGB2BGR, cv::COLOR_BayerGR2BGR, cv::COLOR_BayerRG2BGR},
      {cv::COLOR_BayerBG2BGR_EA, cv::COLOR_BayerGB2BGR_EA, cv::COLOR_BayerGR2BGR_EA, cv::COLOR_BayerRG2BGR_EA}};
  const int red_y = phase / 2, red_x = phase % 2;
  const cv::Mat rgb8 = to_8bit(rgb);
  cv::Mat mosaic(rgb.size(), CV_8U);
  for (int y = 0; y < rgb.rows; ++y) {
    const cv::Vec3b* in = rgb8.ptr<cv::Vec3b>(y);
    uint8_t* out = mosaic.ptr<uint8_t>(y);
    for (int x = 0; x < rgb.cols; ++x) {
      const bool red_row = y % 2 == red_y, red_column = x % 2 == red_x;
      const int channel = red_row && red_column ? 0 : (!red_row && !red_column ? 2 : 1);
      out[x] = in[x][channel];
    }
  }
  cv::Mat bgr;
  cv::cvtColor(mosaic, bgr, codes[edge_aware][phase]);
  cv::cvtColor(bgr, rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(rgb, CV_32FC3, 1.0 / 255);
}

void clahe(cv::Mat& rgb, double clip_limit) {
  cv::Mat lab;
  cv::cvtColor(cv::min(cv::max(rgb, 0.0), 1.0), lab, cv::COLOR_RGB2Lab);  // float: L in [0, 100]
  std::vector<cv::Mat> channels;
  cv::split(lab, channels);
  cv::Mat lightness;
  channels[0].convertTo(lightness, CV_8U, 2.55);
  const int tiles = std::clamp(std::min(rgb.rows, rgb.cols) / 28, 1, 8);
  cv::createCLAHE(clip_limit, cv::Size(tiles, tiles))->apply(lightness, lightness);
  lightness.convertTo(channels[0], CV_32F, 1 / 2.55);
  cv::merge(channels, lab);
  cv::cvtColor(lab, rgb, cv::COLOR_Lab2RGB);
}

void unsharp_mask(cv::Mat& rgb, double sigma, double amount) {
  cv::Mat blurred;
  cv::GaussianBlur(rgb, blurred, cv::Size(0, 0), sigma, sigma, cv::BORDER_REFLECT);
  cv::addWeighted(rgb, 1 + amount, blurred, -amount, 0, rgb);
}

void jpeg_recompress(cv::Mat& rgb, int quality) {
  cv::Mat bgr;
  cv::cvtColor(to_8bit(rgb), bgr, cv::COLOR_RGB2BGR);
  std::vector<uchar> bytes;
  if (!cv::imencode(".jpg", bgr, bytes, {cv::IMWRITE_JPEG_QUALITY, quality}))
    throw std::runtime_error("jpeg_recompress: OpenCV cannot encode JPEG (quality " + std::to_string(quality) + ")");
  cv::cvtColor(cv::imdecode(bytes, cv::IMREAD_COLOR), rgb, cv::COLOR_BGR2RGB);
  rgb.convertTo(rgb, CV_32FC3, 1.0 / 255);
}

}  // namespace rag6d
