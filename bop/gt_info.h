#pragma once
// Ground-truth visibility of the annotated instances of an image, computed exactly as the BOP toolkit
// does (scripts/calc_gt_info.py and calc_gt_masks.py with bop_toolkit_lib/visibility.py, mode "bop19"):
// each object is rendered alone at its GT pose, and a silhouette pixel is visible where the scene depth
// is missing or the rendered surface is at most delta behind the scene surface. Depths are compared as
// distances from the camera centre, not as z.
#include <array>
#include <opencv2/core.hpp>

#include "bop/bop_scene.h"
#include "render/camera.h"
#include "render/mesh_geometry.h"
#include "render/renderer.h"

namespace rag6d {

// The visibility tolerance delta (mm): the BOP toolkit uses 15 mm for sensor depth; synthetic depth is
// exact, so a tighter 5 mm keeps an object just in front of another from counting as visible.
constexpr double kVisibilityDeltaReal = 15;
constexpr double kVisibilityDeltaSynthetic = 5;

// Per pixel (u, v), the distance from the camera centre of the 3D point with depth z there:
// z * |((u - cx) / fx, (v - cy) / fy, 1)|; 0 where the depth is 0. CV_32F.
cv::Mat distance_image(const cv::Mat& depth_mm, const Intrinsics& camera);

// The BOP19 visible-surface mask (CV_8U, 255 = visible): object distance > 0 and (object distance -
// scene distance <= delta or scene distance == 0).
cv::Mat visible_surface_mask(const cv::Mat& scene_distance, const cv::Mat& object_distance, double delta_mm);

// One object rendered alone at its pose: its depth in the image, and the size and box of its whole
// silhouette, including the part outside the image (BOP counts that part on a canvas of three times
// the image size, the image in its centre; so do we).
struct ObjectSilhouette {
  cv::Mat depth;                                // CV_32F, mm, on the image; 0 where the object is not
  int px_count_all = 0;                         // silhouette pixels on the large canvas
  std::array<int, 4> bbox_obj{-1, -1, -1, -1};  // x, y, w, h of those pixels in image coordinates (may
                                                // reach outside the image); w = x_max - x_min as BOP
};

// Renders only the window the object's bounding sphere can cover (clipped to the large canvas), which
// is much cheaper than the image, let alone the large canvas. `sphere`: of the mesh, model coordinates.
ObjectSilhouette render_silhouette(Renderer& renderer, MeshHandle mesh, const BoundingSphere& sphere, const Pose& pose,
                                   const Intrinsics& camera);

// The scene depth of an image and its distance image, computed once for all its instances.
struct SceneDepth {
  cv::Mat depth_mm;  // CV_32F, 0 = missing
  cv::Mat distance;  // distance_image(depth_mm)
};
SceneDepth scene_depth(const cv::Mat& depth_mm, const Intrinsics& camera);

struct GtInstance {
  bop::GtInfo info;    // the scene_gt_info.json entry
  cv::Mat mask;        // CV_8U 0/255: the silhouette in the image (mask/)
  cv::Mat mask_visib;  // CV_8U 0/255: its visible part (mask_visib/)
};

// The GT info and masks of one instance from its silhouette and the scene depth.
// As in BOP, bbox_obj is reported only when some pixel is visible.
GtInstance gt_instance(const ObjectSilhouette& silhouette, const SceneDepth& scene, const Intrinsics& camera,
                       double delta_mm);

// "x, y, w, h" of the non-zero pixels of a mask, as BOP (w = x_max - x_min); -1s when there are none.
std::array<int, 4> mask_bbox(const cv::Mat& mask);

}  // namespace rag6d
