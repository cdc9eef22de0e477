#pragma once
// The OpenGL projection that reproduces the pinhole camera of render/camera.h exactly.
#include <Eigen/Core>

#include "render/camera.h"

namespace rag6d {

// Maps camera coordinates (x right, y down, z forward, mm) to clip space so that image pixel (u, v)
// with u = fx x / z + cx, v = fy y / z + cy is rasterised at GL framebuffer pixel (u, v): GL samples
// at pixel centres (i + 0.5 in window coordinates) and our centres are integers, hence the +1 terms.
// Row v of the framebuffer is read back as image row v (rows are not flipped, y is not negated).
// Depth maps z = near to NDC -1 and z = far to +1.
inline Eigen::Matrix4d gl_projection(const Intrinsics& k, double near_mm, double far_mm) {
  const double w = k.width, h = k.height;
  Eigen::Matrix4d p = Eigen::Matrix4d::Zero();
  p(0, 0) = 2 * k.fx / w;
  p(0, 2) = (2 * k.cx + 1) / w - 1;
  p(1, 1) = 2 * k.fy / h;
  p(1, 2) = (2 * k.cy + 1) / h - 1;
  p(2, 2) = (far_mm + near_mm) / (far_mm - near_mm);
  p(2, 3) = -2 * far_mm * near_mm / (far_mm - near_mm);
  p(3, 2) = 1;
  return p;
}

}  // namespace rag6d
