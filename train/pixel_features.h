#pragma once
// Per-pixel features of the frozen ViT, as the knowledge base reads them: the P x P patch grid
// upsampled bilinearly (align_corners = false) to the view size S x S and read at one pixel,
// evaluated only at the pixels asked for instead of materialising D x S x S maps.
#include <opencv2/core.hpp>
#include <string>
#include <vector>

#include "nn/vit.h"

namespace rag6d {

// Adds to `out` (length D) the upsampled grid `grid` (P*P rows of D values) at pixel (u, v).
void add_upsampled_feature(const float* grid, int P, int D, int S, int u, int v, float* out);

// The features (pixels.size() rows of D values) of an S x S CV_32FC3 RGB view in [0, 1] at `pixels`, the
// view normalised as model.input_normalization says (train/input_normalization.h).
std::vector<float> pixel_features(nn::VisionTransformer& vit, const cv::Mat& rgb, const std::vector<cv::Point>& pixels,
                                  const std::string& input_normalization);

}  // namespace rag6d
