#include "train/input_normalization.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "models/rag6d_model.h"

namespace rag6d {

namespace {

Tensor normalize_per_crop(const Tensor& rgb01) {
  if (rgb01.dim() != 4) throw std::invalid_argument("normalize_input: expected (B, 3, H, W)");
  Tensor out = rgb01.contiguous().clone();
  const int64_t planes = out.size(0) * out.size(1), area = out.size(2) * out.size(3);
  float* p = out.data<float>();
  for (int64_t i = 0; i < planes; ++i, p += area) {
    double sum = 0, sum_sq = 0;
    for (int64_t j = 0; j < area; ++j) {
      sum += p[j];
      sum_sq += static_cast<double>(p[j]) * p[j];
    }
    const double mean = sum / area, variance = std::max(0.0, sum_sq / area - mean * mean);
    const float m = static_cast<float>(mean),
                inv_std = 1.0f / std::max(kMinCropStd, static_cast<float>(std::sqrt(variance)));
    for (int64_t j = 0; j < area; ++j) p[j] = (p[j] - m) * inv_std;
  }
  return out;
}

}  // namespace

Tensor normalize_input(const Tensor& rgb01, const std::string& input_normalization) {
  if (input_normalization == "imagenet") return normalize_imagenet(rgb01);
  if (input_normalization == "per_crop") return normalize_per_crop(rgb01);
  throw std::invalid_argument("normalize_input: unknown model.input_normalization '" + input_normalization +
                              "' (imagenet, per_crop)");
}

void check_input_normalization(const std::string& checkpoint_config_json, const ModelConfig& model,
                               const std::string& where) {
  const nlohmann::json config = nlohmann::json::parse(checkpoint_config_json, nullptr, false);
  // A checkpoint that records no run config (written by hand or by a test) has nothing to compare.
  if (!config.is_object() || !config.contains("model") || !config["model"].is_object()) return;
  std::string trained = "imagenet";  // a run from before the option existed
  if (config["model"].contains("input_normalization"))
    trained = config["model"]["input_normalization"].get<std::string>();
  if (trained != model.input_normalization)
    throw std::runtime_error(where + ": the checkpoint was trained with model.input_normalization \"" + trained +
                             "\" but the config asks for \"" + model.input_normalization + "\"; set it to \"" +
                             trained + "\" in the config");
}

}  // namespace rag6d
