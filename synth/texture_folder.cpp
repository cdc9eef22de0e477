#include "synth/texture_folder.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <stdexcept>

#include "core/input_file.h"

namespace fs = std::filesystem;

namespace rag6d {

namespace {

bool is_image_name(const fs::path& path) {
  std::string ext = path.extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}

}  // namespace

std::vector<cv::Mat> load_texture_folder(const std::string& dir, int max_side) {
  check_input_folder(dir, "the texture folder");
  std::vector<fs::path> paths;
  for (const auto& entry : fs::directory_iterator(dir))
    if (entry.is_regular_file() && is_image_name(entry.path())) paths.push_back(entry.path());
  if (paths.empty()) throw std::runtime_error(dir + ": the texture folder holds no .jpg, .jpeg or .png image");
  std::sort(paths.begin(), paths.end());
  std::vector<cv::Mat> images;
  for (const fs::path& path : paths) {
    check_input_file(path.string());
    cv::Mat image = cv::imread(path.string(), cv::IMREAD_COLOR);
    if (image.empty()) throw std::runtime_error(path.string() + ": not a readable image (texture folder " + dir + ")");
    const int side = std::max(image.cols, image.rows);
    if (side > max_side) {
      const double scale = static_cast<double>(max_side) / side;
      cv::resize(image, image, cv::Size(), scale, scale, cv::INTER_AREA);
    }
    images.push_back(image);
  }
  return images;
}

}  // namespace rag6d
