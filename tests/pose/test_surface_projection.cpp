// The z-buffer splat of pose scoring at its edges: pixel borders, points behind the camera or at
// infinity, depth ties, a non-finite pose, and closing one-pixel holes.
#include <catch2/catch.hpp>
#include <limits>
#include <vector>

#include "pose/surface_projection.h"

using namespace rag6d;

namespace {

// Points facing the camera (normal -z) at the given model coordinates.
ObjectKeys facing_points(const std::vector<Eigen::Vector3f>& points) {
  ObjectKeys object;
  const int n = int(points.size());
  object.keys = RowMatrixXf::Zero(n, 2);
  object.points.resize(3, n);
  object.normals.resize(3, n);
  for (int i = 0; i < n; ++i) {
    object.points.col(i) = points[i];
    object.normals.col(i) = Eigen::Vector3f(0, 0, -1);
  }
  object.diameter = 1;
  return object;
}

// fx = fy = 100 at z = 100 maps model x to pixel coordinate x + cx exactly; pixel u covers
// [u - 0.5, u + 0.5).
const Intrinsics kCamera{100, 100, 2, 2, 5, 5};

Pose at_depth(double z) {
  Pose pose;
  pose.t = {0, 0, z};
  return pose;
}

}  // namespace

TEST_CASE("surface projection: a point lands on its nearest pixel, the borders belong to the pixel above them") {
  // u = x + 2 rounded half up: x = -2.5 -> pixel 0 (in), -2.51 -> out; 2.49 -> pixel 4, 2.5 -> out.
  const ObjectKeys object = facing_points({{-2.5f, 0, 0}, {-2.51f, 1, 0}, {2.49f, -1, 0}, {2.5f, -2, 0}, {0, 2.5f, 0}});
  PointZBuffer buffer;
  project_surface_points(object, at_depth(100), kCamera, buffer);
  CHECK(buffer.covered == 2);
  CHECK(buffer.point[2 * 5 + 0] == 0);
  CHECK(buffer.point[1 * 5 + 4] == 2);
  CHECK(buffer.depth[2 * 5 + 0] == 100.0f);
  CHECK(buffer.point.size() == 25);  // the spare pixel of dropped points is not part of the buffer
  CHECK(buffer.depth.size() == 25);
}

TEST_CASE(
    "surface projection: points behind the camera, on its plane or at infinity are not drawn, and the first of two "
    "ties wins") {
  PointZBuffer buffer;
  project_surface_points(facing_points({{0, 0, -100}, {0, 0, -150}}), at_depth(100), kCamera, buffer);
  CHECK(buffer.covered == 0);  // z = 0 and z = -50
  project_surface_points(facing_points({{0, 0, std::numeric_limits<float>::infinity()}}), at_depth(100), kCamera,
                         buffer);
  CHECK(buffer.covered == 0);
  project_surface_points(facing_points({{1, 0, 0}, {1, 0, 0}, {1, 0, -1}}), at_depth(100), kCamera, buffer);
  CHECK(buffer.covered == 1);
  CHECK(buffer.point[2 * 5 + 3] == 2);  // nearer (z = 99) beats both ties
  project_surface_points(facing_points({{1, 0, 0}, {1, 0, 0}}), at_depth(100), kCamera, buffer);
  CHECK(buffer.point[2 * 5 + 3] == 0);
}

TEST_CASE("surface projection: a non-finite pose draws nothing") {
  PointZBuffer buffer;
  Pose pose = at_depth(100);
  pose.t.x() = std::numeric_limits<double>::quiet_NaN();
  project_surface_points(facing_points({{0, 0, 0}, {1, 1, 0}}), pose, kCamera, buffer);
  CHECK(buffer.covered == 0);
  for (int j : buffer.point) CHECK(j == -1);
}

TEST_CASE("surface projection: a one-pixel hole takes its nearest neighbour, larger or open gaps stay") {
  // 5 x 5 camera: a ring of 8 points around the centre pixel (2, 2), the one below it nearer.
  std::vector<Eigen::Vector3f> ring;
  for (int dv = -1; dv <= 1; ++dv)
    for (int du = -1; du <= 1; ++du)
      if (du || dv) ring.push_back(Eigen::Vector3f(du, dv, dv == 1 && du == 0 ? -10.0f : 0.0f));
  PointZBuffer buffer;
  project_surface_points(facing_points(ring), at_depth(100), kCamera, buffer);
  REQUIRE(buffer.point[2 * 5 + 2] == -1);
  REQUIRE(buffer.covered == 8);
  fill_single_pixel_holes(buffer);
  const int below = buffer.point[3 * 5 + 2];
  CHECK(buffer.point[2 * 5 + 2] == below);
  CHECK(buffer.depth[2 * 5 + 2] == buffer.depth[3 * 5 + 2]);
  CHECK(buffer.covered == 9);
  // The corners of the ring's box have two covered neighbours only, the image border none outside:
  // nothing else is filled.
  CHECK(buffer.point[0] == -1);
  CHECK(buffer.point[1 * 5 + 0] == -1);

  // A row with two adjacent empty pixels: neither has four covered neighbours.
  std::vector<Eigen::Vector3f> gap;
  for (int v = -1; v <= 1; ++v)
    for (int u = -2; u <= 2; ++u)
      if (v || (u != 0 && u != 1)) gap.push_back(Eigen::Vector3f(u, v, 0));
  project_surface_points(facing_points(gap), at_depth(100), kCamera, buffer);
  fill_single_pixel_holes(buffer);
  CHECK(buffer.point[2 * 5 + 2] == -1);
  CHECK(buffer.point[2 * 5 + 3] == -1);
}
