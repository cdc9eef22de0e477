#pragma once
// Camera viewpoints around an object, for rendering its knowledge base and for view-based tests.
#include <Eigen/Core>
#include <vector>

#include "render/camera.h"

namespace rag6d {

// Unit vectors of a subdivided icosahedron: level 0, 1, 2 give 12, 42, 162 nearly uniform directions
// (each level splits every triangle into four). Deterministic order.
std::vector<Eigen::Vector3d> icosphere_directions(int level);

// The pose (model to camera) of a camera at model point `center + distance * direction` looking at
// `center`: the centre lands on the optical axis at depth `distance`. The model's +z axis points up
// in the image (towards -y); for views along +-z, where that is undefined, the model's +y points up.
Pose look_at_pose(const Eigen::Vector3d& center, const Eigen::Vector3d& direction, double distance);

// The camera distance at which a sphere of the given diameter spans `fill` (0..1] of the smaller
// image side.
double distance_to_fit(double diameter, const Intrinsics& camera, double fill = 0.8);

// One pose per icosphere direction and in-plane angle (2 pi k / inplane_steps about the optical
// axis, k = 0 .. inplane_steps - 1): level 2 with 4 steps gives 648 poses. Direction-major order.
std::vector<Pose> sample_view_poses(const Eigen::Vector3d& center, double distance, int level, int inplane_steps = 1);

}  // namespace rag6d
