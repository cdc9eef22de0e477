#pragma once
// Resting poses without a physics engine: an object let go at some orientation on a horizontal plane
// tips over its lowest point or edge, quasi-statically, until its centre of mass lies above the
// support polygon of its contact points. The result is a stable pose a real object could stand in.
#include <Eigen/Core>
#include <vector>

namespace rag6d {

// `points`: the shape's support points (model frame), `centre_of_mass` in the same frame, `rotation`:
// model to world at release (world z up). Returns the model-to-world rotation it comes to rest in
// (translation free: put its lowest point on the plane afterwards).
Eigen::Matrix3d settle_on_plane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& centre_of_mass,
                                const Eigen::Matrix3d& rotation);

}  // namespace rag6d
