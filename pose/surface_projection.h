#pragma once
// Which surface point is seen at each pixel under a pose: every point is splatted to its nearest
// pixel through a z-buffer (the nearest point wins). Points whose normal faces away from the camera
// are skipped so the far side cannot show through gaps between points; the points must therefore
// be dense enough that neighbours land at most about a pixel apart (down-sampling helps).
#include <vector>

#include "pose/pose_inputs.h"

namespace rag6d {

struct PointZBuffer {
  int width = 0, height = 0;
  std::vector<int> point;    // per pixel (v * width + u): index of the visible point, -1 where none
  std::vector<float> depth;  // per pixel: camera z of that point (mm)
  int covered = 0;           // pixels with a point
};

// Fills `buffer` (reusing its memory) with the visible points of `object` under `pose`.
void project_surface_points(const ObjectKeys& object, const Pose& pose, const Intrinsics& camera, PointZBuffer& buffer);

// Closes one-pixel holes of the splat: an empty pixel whose 4 neighbours are all covered takes the
// nearest of them. A sampled surface leaves such holes wherever it is sparser than the pixels (a
// near or large object), and a hole inside the silhouette would count as "not rendered".
void fill_single_pixel_holes(PointZBuffer& buffer);

}  // namespace rag6d
