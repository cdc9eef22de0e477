#pragma once
// camera.json of a BOP dataset: the default intrinsics, image size and depth scale of the split.
#include <string>

#include "render/camera.h"

namespace rag6d::bop {

struct DatasetCamera {
  Intrinsics intrinsics;   // fx, fy, cx, cy, width, height
  double depth_scale = 1;  // depth png value * depth_scale = mm
};

DatasetCamera read_camera(const std::string& path);
void write_camera(const std::string& path, const DatasetCamera& camera);

}  // namespace rag6d::bop
