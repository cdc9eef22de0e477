#include "bop/bop_images.h"

#include <unistd.h>
#include <filesystem>
#include <opencv2/imgcodecs.hpp>
#include <stdexcept>

namespace rag6d::bop {

namespace {

cv::Mat read_image(const std::string& path, int flags, const char* what) {
  if (!std::filesystem::exists(path)) throw std::runtime_error(path + ": " + what + " image not found");
  cv::Mat image = cv::imread(path, flags);
  if (image.empty()) throw std::runtime_error(path + ": cannot decode the " + what + " image");
  return image;
}

// cv::imwrite picks the format from the extension, so the temporary file keeps it.
void write_image_atomic(const std::string& path, const cv::Mat& image, const std::vector<int>& params = {}) {
  namespace fs = std::filesystem;
  const fs::path target(path);
  if (target.has_parent_path()) fs::create_directories(target.parent_path());
  const fs::path temp = target.parent_path() / (".tmp" + std::to_string(::getpid()) + "_" + target.filename().string());
  if (!cv::imwrite(temp.string(), image, params)) {
    fs::remove(temp);
    throw std::runtime_error(path + ": cannot write the image");
  }
  fs::rename(temp, target);
}

}  // namespace

cv::Mat read_rgb(const std::string& path) {
  cv::Mat image = read_image(path, cv::IMREAD_COLOR, "rgb");
  if (image.depth() != CV_8U) throw std::runtime_error(path + ": expected an 8-bit colour image");
  return image;
}

cv::Mat read_depth_mm(const std::string& path, double depth_scale) {
  const cv::Mat raw = read_image(path, cv::IMREAD_ANYDEPTH, "depth");
  if (raw.channels() != 1 || (raw.depth() != CV_16U && raw.depth() != CV_8U))
    throw std::runtime_error(path + ": expected a single-channel 16-bit depth png");
  cv::Mat mm;
  raw.convertTo(mm, CV_32F, depth_scale);
  return mm;
}

cv::Mat read_mask(const std::string& path) {
  const cv::Mat raw = read_image(path, cv::IMREAD_GRAYSCALE, "mask");
  return raw > 0;
}

void write_rgb(const std::string& path, const cv::Mat& bgr, int jpg_quality) {
  if (bgr.type() != CV_8UC3) throw std::invalid_argument(path + ": write_rgb expects an 8-bit 3-channel image");
  write_image_atomic(path, bgr, {cv::IMWRITE_JPEG_QUALITY, jpg_quality});
}

void write_depth_mm(const std::string& path, const cv::Mat& depth_mm, double depth_scale) {
  if (depth_mm.channels() != 1 || !(depth_scale > 0))
    throw std::invalid_argument(path + ": write_depth_mm expects a single-channel image and depth_scale > 0");
  cv::Mat mm;
  depth_mm.convertTo(mm, CV_64F);
  double lo = 0, hi = 0;
  cv::minMaxLoc(mm, &lo, &hi);
  if (lo < 0 || hi / depth_scale > 65535.0)
    throw std::invalid_argument(path + ": depth range [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                "] mm does not fit 16 bits with depth_scale " + std::to_string(depth_scale));
  cv::Mat raw;
  mm.convertTo(raw, CV_16U, 1.0 / depth_scale);  // rounds to nearest
  write_image_atomic(path, raw);
}

void write_mask(const std::string& path, const cv::Mat& mask) {
  if (mask.channels() != 1) throw std::invalid_argument(path + ": write_mask expects a single-channel image");
  cv::Mat binary = mask != 0;
  write_image_atomic(path, binary);
}

}  // namespace rag6d::bop
