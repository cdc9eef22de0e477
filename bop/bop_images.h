#pragma once
// The images of a BOP scene, through OpenCV: rgb/ (png or jpg, 8-bit), depth/ (16-bit png, value *
// depth_scale = mm) and mask/ / mask_visib/ (8-bit png, 255 = object). Writers are atomic.
#include <opencv2/core.hpp>
#include <string>

namespace rag6d::bop {

cv::Mat read_rgb(const std::string& path);                           // CV_8UC3, BGR as OpenCV
cv::Mat read_depth_mm(const std::string& path, double depth_scale);  // CV_32F, mm, 0 = no data
cv::Mat read_mask(const std::string& path);                          // CV_8U, 0 or 255

void write_rgb(const std::string& path, const cv::Mat& bgr, int jpg_quality = 95);
// depth_mm: any single-channel type in mm; stored as round(mm / depth_scale), which must fit 16 bits.
void write_depth_mm(const std::string& path, const cv::Mat& depth_mm, double depth_scale);
void write_mask(const std::string& path, const cv::Mat& mask);  // non-zero -> 255

}  // namespace rag6d::bop
