#include "train/training_batch.h"

#include <stdexcept>

#include "train/input_normalization.h"

namespace rag6d {

namespace {

// Copies the channels of an interleaved float image into the planes of one batch item.
void copy_planes(const cv::Mat& image, float* planes) {
  const int64_t area = static_cast<int64_t>(image.rows) * image.cols;
  const int channels = image.channels();
  for (int y = 0; y < image.rows; ++y) {
    const float* row = image.ptr<float>(y);
    for (int x = 0; x < image.cols; ++x)
      for (int c = 0; c < channels; ++c)
        planes[c * area + static_cast<int64_t>(y) * image.cols + x] = row[x * channels + c];
  }
}

}  // namespace

Tensor image_tensor(const std::vector<cv::Mat>& rgb_crops, const std::string& input_normalization) {
  if (rgb_crops.empty()) throw std::invalid_argument("image_tensor: no crops");
  const int size = rgb_crops.front().rows;
  const int64_t b = static_cast<int64_t>(rgb_crops.size()), area = static_cast<int64_t>(size) * size;
  Tensor rgb = Tensor::empty({b, 3, size, size});
  for (int64_t i = 0; i < b; ++i) {
    const cv::Mat& crop = rgb_crops[i];
    if (crop.rows != size || crop.cols != size || crop.type() != CV_32FC3)
      throw std::invalid_argument("image_tensor: every crop must be " + std::to_string(size) + "x" +
                                  std::to_string(size) + " CV_32FC3");
    copy_planes(crop, rgb.data<float>() + i * 3 * area);
  }
  return normalize_input(rgb, input_normalization);
}

TrainingBatch collate(std::vector<TrainingSample> samples, const std::string& input_normalization) {
  if (samples.empty()) throw std::invalid_argument("collate: no samples");
  const int size = samples.front().rgb.rows;
  const int64_t b = static_cast<int64_t>(samples.size()), area = static_cast<int64_t>(size) * size;
  std::vector<cv::Mat> crops;
  TrainingBatch batch;
  batch.masks = Tensor::empty({b, 1, size, size});
  batch.whole_masks = Tensor::empty({b, 1, size, size});
  for (int64_t i = 0; i < b; ++i) {
    TrainingSample& s = samples[i];
    crops.push_back(s.rgb);
    cv::Mat mask;
    s.mask.convertTo(mask, CV_32F);
    copy_planes(mask, batch.masks.data<float>() + i * area);
    s.whole_mask.convertTo(mask, CV_32F);
    copy_planes(mask, batch.whole_masks.data<float>() + i * area);
    batch.obj_ids.push_back(s.instance.obj_id);
    batch.samples.push_back(std::move(s.samples));
    batch.crops.push_back(s.crop);
    batch.poses.push_back(s.pose);
    batch.instances.push_back(s.instance);
  }
  batch.images = image_tensor(crops, input_normalization);
  return batch;
}

}  // namespace rag6d
