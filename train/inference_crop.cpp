#include "train/inference_crop.h"

#include "train/training_batch.h"

namespace rag6d {

InferenceCrop inference_crop(const cv::Mat& bgr, const Intrinsics& camera, const CropBox& box, double crop_scale,
                             int size, const std::string& input_normalization, double angle) {
  InferenceCrop crop;
  crop.camera = crop_camera(camera, box_crop_window(box, crop_scale, angle), size);
  crop.rgb = crop_rgb(bgr, crop.camera);
  crop.image = image_tensor({crop.rgb}, input_normalization);
  return crop;
}

}  // namespace rag6d
