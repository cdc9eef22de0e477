#include "pose/depth_renderer.h"

#include <stdexcept>

namespace rag6d {

void check_depth_like(const cv::Mat& image, const Intrinsics& camera, const std::string& what) {
  if (image.type() != CV_32F || image.cols != camera.width || image.rows != camera.height)
    throw std::invalid_argument(what + " must be CV_32F " + std::to_string(camera.width) + " x " +
                                std::to_string(camera.height) + " (the camera's size), got type " +
                                std::to_string(image.type()) + " " + std::to_string(image.cols) + " x " +
                                std::to_string(image.rows));
}

}  // namespace rag6d
