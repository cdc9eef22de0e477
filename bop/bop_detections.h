#pragma once
// 2D detections in the BOP-22/23 format (COCO-style JSON list): scene_id, image_id, category_id
// (= obj_id), score, bbox [x, y, width, height] in pixels, an optional segmentation as COCO RLE
// {"counts": string or list, "size": [height, width]}, and the image's time in seconds.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "bop/coco_rle.h"

namespace rag6d::bop {

struct Detection {
  int scene_id = 0;
  int image_id = 0;
  int category_id = 0;
  double score = 0;
  std::array<double, 4> bbox{0, 0, 0, 0};  // x, y, width, height
  std::optional<Rle> segmentation;         // decode with rle_decode()
  double time = -1;                        // seconds for the image; -1 when the file has none
};

// Accepts compressed (string) and uncompressed (list) RLE counts; errors name the file and entry.
std::vector<Detection> read_detections(const std::string& path);
// Writes segmentations with compressed string counts, as pycocotools does.
void write_detections(const std::string& path, const std::vector<Detection>& detections);

}  // namespace rag6d::bop
