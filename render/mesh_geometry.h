#pragma once
// Geometry of a mesh or a point set: bounds, the BOP diameter, surface sampling and spreading.
#include <Eigen/Core>
#include <cstdint>
#include <vector>

#include "render/mesh.h"

namespace rag6d {

struct BoundingBox {
  Eigen::Vector3d min = Eigen::Vector3d::Zero(), max = Eigen::Vector3d::Zero();
  Eigen::Vector3d size() const { return max - min; }
  Eigen::Vector3d center() const { return 0.5 * (min + max); }
};
BoundingBox bounding_box(const std::vector<Eigen::Vector3f>& points);

// The smallest sphere enclosing all points (Welzl's algorithm, exact up to rounding). Object
// coordinates are normalised by it: (x - center) / radius lies in [-1, 1].
struct BoundingSphere {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double radius = 0;
};
BoundingSphere bounding_sphere(const std::vector<Eigen::Vector3f>& points);

// The largest distance between two points, exactly as the BOP toolkit's calc_pts_diameter (a maximum
// over all pairs), computed over the few points that can be part of the farthest pair.
double diameter(const std::vector<Eigen::Vector3f>& points);

// Points drawn uniformly by area on the mesh surface (deterministic for a seed), with the normal of
// the face they lie on (turned to the side of its vertex normals) and the surface colour there
// (vertex colours or texture; white if neither).
struct SurfaceSamples {
  std::vector<Eigen::Vector3f> points, normals, colors;
  std::vector<int> faces;  // the face each point lies on
};
SurfaceSamples sample_surface(const Mesh& mesh, int count, uint64_t seed);

// Indices of `count` well-spread points chosen by farthest-point sampling, starting from the point
// farthest from the centroid (deterministic). Returns all indices when count >= points.size().
std::vector<int> farthest_point_subsample(const std::vector<Eigen::Vector3f>& points, int count);

}  // namespace rag6d
