#include <catch2/catch.hpp>

#include <Eigen/Geometry>

#include "render/sphere_projection.h"
#include "synth/synth_distractors.h"
#include "synth/synth_layout.h"
#include "synth/synth_textures.h"

using namespace rag6d;

namespace {
const Intrinsics kCamera{572.4114, 573.57043, 325.2611, 242.04899, 640, 480};
}  // namespace

TEST_CASE("projected_sphere_extent is the tight box of the sphere's projection") {
  Generator rng(3);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::Vector3d centre(rng.uniform(-300, 300), rng.uniform(-300, 300), rng.uniform(400, 1500));
    const double radius = rng.uniform(20, 150);
    Eigen::Vector2d min, max;
    REQUIRE(projected_sphere_extent(kCamera, centre, radius, min, max));
    Eigen::Vector2d seen_min = Eigen::Vector2d::Constant(1e9), seen_max = -seen_min;
    for (int i = 0; i < 20000; ++i) {
      const Eigen::Vector3d p =
          centre + radius * Eigen::Vector3d(rng.normal(), rng.normal(), rng.normal()).normalized();
      const Eigen::Vector2d uv = kCamera.project(p);
      seen_min = seen_min.cwiseMin(uv);
      seen_max = seen_max.cwiseMax(uv);
    }
    CHECK((seen_min - min).minCoeff() >= -1e-6);  // encloses
    CHECK((max - seen_max).minCoeff() >= -1e-6);
    CHECK((seen_min - min).maxCoeff() < 0.5);  // and is tight
    CHECK((max - seen_max).maxCoeff() < 0.5);
  }
  Eigen::Vector2d min, max;
  CHECK_FALSE(projected_sphere_extent(kCamera, {0, 0, 50}, 60, min, max));  // contains the camera centre
}

TEST_CASE("procedural textures: every kind has the size asked for, varies, and repeats for a seed") {
  for (int kind = 0; kind < kTextureKinds; ++kind) {
    INFO("kind " << kind);
    Generator a(11), b(11);
    const cv::Mat t = procedural_texture(static_cast<TextureKind>(kind), 96, 64, a);
    CHECK(t.type() == CV_8UC3);
    CHECK(t.size() == cv::Size(96, 64));
    cv::Scalar mean, stddev;
    cv::meanStdDev(t, mean, stddev);
    CHECK(stddev[0] + stddev[1] + stddev[2] > 1);  // not a flat colour
    CHECK(cv::norm(t, procedural_texture(static_cast<TextureKind>(kind), 96, 64, b), cv::NORM_INF) == 0);
  }
}

TEST_CASE("distractor meshes are closed, with outward faces and normals") {
  const cv::Mat texture(8, 8, CV_8UC3, cv::Scalar(1, 2, 3));
  for (const Mesh& m :
       {textured_box({80, 40, 20}, texture), textured_sphere(30, texture), textured_cylinder(20, 70, texture)}) {
    REQUIRE(m.has_texture());
    REQUIRE(m.uvs.size() == m.vertices.size());
    // outward: every face's geometric normal points away from the centre and agrees with its vertex normals
    double volume = 0;
    for (const Eigen::Vector3i& f : m.faces) {
      const Eigen::Vector3f &a = m.vertices[f[0]], &b = m.vertices[f[1]], &c = m.vertices[f[2]];
      const Eigen::Vector3f n = (b - a).cross(c - a);
      volume += a.dot(b.cross(c)) / 6.0;
      CHECK(n.norm() > 1e-3f);  // no degenerate triangles
      CHECK(n.dot(a + b + c) > 0);
      CHECK(n.dot(m.normals[f[0]] + m.normals[f[1]] + m.normals[f[2]]) > 0);
    }
    CHECK(volume > 0);
  }
  CHECK(textured_box({80, 40, 20}, texture).vertices.size() == 24);
  double box_volume = 0;
  const Mesh box = textured_box({80, 40, 20}, texture);
  for (const Eigen::Vector3i& f : box.faces)
    box_volume += box.vertices[f[0]].dot(box.vertices[f[1]].cross(box.vertices[f[2]])) / 6.0;
  CHECK(box_volume == Approx(80 * 40 * 20));
}

TEST_CASE("layouts keep objects in view, apart, and resting ones on the plane") {
  const Mesh box = textured_box({100, 60, 40}, cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(128)));
  const Placeable shape = make_placeable(box);
  const std::vector<LayoutItem> items(6, LayoutItem{&shape, true});
  LayoutOptions options;
  options.inside_fraction = 1;
  int placed = 0, resting = 0;
  for (uint64_t seed = 0; seed < 20; ++seed) {
    Generator rng(seed);
    const Layout layout = sample_layout(kCamera, items, 120, rng, options);
    const Pose camera_to_world = layout.world_to_camera.inverse();
    CHECK(camera_to_world.t.z() > 0);  // the camera is above the plane
    std::vector<Eigen::Vector3d> centres;
    for (size_t i = 0; i < items.size(); ++i) {
      if (!layout.placed[i]) continue;
      ++placed;
      const Eigen::Vector3d c = layout.poses[i].apply(shape.sphere.center);
      Eigen::Vector2d min, max;
      REQUIRE(projected_sphere_extent(kCamera, c, shape.sphere.radius, min, max));
      CHECK(min.minCoeff() >= 0);  // entirely inside the image
      CHECK(max.x() <= kCamera.width - 1);
      CHECK(max.y() <= kCamera.height - 1);
      for (const Eigen::Vector3d& other : centres) CHECK((c - other).norm() >= 0.8 * 2 * shape.sphere.radius - 1e-6);
      centres.push_back(c);
      double lowest = 1e9;  // world z of the box's corners
      for (const Eigen::Vector3f& v : box.vertices)
        lowest = std::min(lowest, (camera_to_world * layout.poses[i]).apply(v.cast<double>()).z());
      CHECK(lowest >= -1e-6);
      resting += lowest < 1e-6;
    }
  }
  CHECK(placed >= 20 * 6 * 0.7);
  CHECK(resting >= placed / 4);
}
