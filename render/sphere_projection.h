#pragma once
// The image region a sphere can cover, for placing objects inside the frame and for rendering an object
// only in the window it can occupy.
#include <Eigen/Core>

#include "render/camera.h"

namespace rag6d {

// The exact extent [u0, u1] x [v0, v1] of the projection of a sphere (camera frame, mm): per image axis,
// the tangents from the camera centre to the sphere in the plane of that axis and the optical axis.
// Returns false when the sphere reaches behind the camera centre's image plane (no finite extent).
bool projected_sphere_extent(const Intrinsics& camera, const Eigen::Vector3d& centre, double radius,
                             Eigen::Vector2d& min, Eigen::Vector2d& max);

}  // namespace rag6d
