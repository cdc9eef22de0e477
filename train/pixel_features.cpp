#include "train/pixel_features.h"

#include <algorithm>

#include "core/autograd.h"
#include "train/training_batch.h"

namespace rag6d {

void add_upsampled_feature(const float* grid, int P, int D, int S, int u, int v, float* out) {
  const double scale = static_cast<double>(P) / S;
  auto source = [&](int i, int& i0, int& i1, float& w1) {
    const double s = std::max(0.0, (i + 0.5) * scale - 0.5);
    i0 = std::min(static_cast<int>(s), P - 1);
    i1 = std::min(i0 + 1, P - 1);
    w1 = static_cast<float>(s - i0);
  };
  int x0, x1, y0, y1;
  float wx, wy;
  source(u, x0, x1, wx);
  source(v, y0, y1, wy);
  const float w[4] = {(1 - wx) * (1 - wy), wx * (1 - wy), (1 - wx) * wy, wx * wy};
  const int cells[4] = {y0 * P + x0, y0 * P + x1, y1 * P + x0, y1 * P + x1};
  for (int k = 0; k < 4; ++k) {
    const float* f = grid + static_cast<size_t>(cells[k]) * D;
    for (int d = 0; d < D; ++d) out[d] += w[k] * f[d];
  }
}

std::vector<float> pixel_features(nn::VisionTransformer& vit, const cv::Mat& rgb, const std::vector<cv::Point>& pixels,
                                  const std::string& input_normalization) {
  Tensor tokens;
  {
    NoGradGuard no_grad;
    tokens = vit.forward(image_tensor({rgb}, input_normalization)).patch_tokens.contiguous();  // (1, P*P, D)
  }
  const int S = rgb.rows, P = S / static_cast<int>(vit.options.patch), D = static_cast<int>(vit.options.embed_dim);
  std::vector<float> out(pixels.size() * D, 0.0f);
  for (size_t i = 0; i < pixels.size(); ++i)
    add_upsampled_feature(tokens.data<float>(), P, D, S, pixels[i].x, pixels[i].y, &out[i * D]);
  return out;
}

}  // namespace rag6d
