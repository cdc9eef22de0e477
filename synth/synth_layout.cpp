#include "synth/synth_layout.h"

#include <Eigen/Geometry>

#include <cmath>
#include <limits>
#include <optional>

#include "render/sphere_projection.h"
#include "render/view_sampling.h"
#include "synth/stable_rest.h"

namespace rag6d {

namespace {

constexpr int kSupportPoints = 400;
constexpr double kNearClearance = 50;  // mm between the camera and the nearest surface

double radians(double deg) { return deg * M_PI / 180; }

Pose sample_camera(double distance, Generator& rng, const LayoutOptions& o) {
  const double elevation = radians(rng.uniform(o.elevation_min_deg, o.elevation_max_deg));
  const double azimuth = rng.uniform(0, 2 * M_PI);
  const Eigen::Vector3d direction(std::cos(elevation) * std::cos(azimuth), std::cos(elevation) * std::sin(azimuth),
                                  std::sin(elevation));
  const Pose look = look_at_pose(Eigen::Vector3d::Zero(), direction, distance);
  const Pose roll{Eigen::AngleAxisd(radians(rng.uniform(-o.roll_max_deg, o.roll_max_deg)), Eigen::Vector3d::UnitZ())
                      .toRotationMatrix(),
                  Eigen::Vector3d::Zero()};
  return roll * look;
}

// The lowest world z of the shape's support points under the model-to-world pose.
double lowest_point(const Placeable& shape, const Pose& model_to_world) {
  double lowest = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : shape.support_points) lowest = std::min(lowest, model_to_world.apply(p).z());
  return lowest;
}

// Does the sphere (camera frame) project inside the image? `whole`: entirely, else its centre only.
bool in_frame(const Intrinsics& camera, const Eigen::Vector3d& centre, double radius, bool whole) {
  if (centre.z() - radius < kNearClearance) return false;
  Eigen::Vector2d min = camera.project(centre), max = min;
  if (whole && !projected_sphere_extent(camera, centre, radius, min, max)) return false;
  return min.x() >= 0 && min.y() >= 0 && max.x() <= camera.width - 1 && max.y() <= camera.height - 1;
}

}  // namespace

Placeable make_placeable(const Mesh& mesh) {
  Placeable p;
  p.sphere = bounding_sphere(mesh.vertices);
  for (int i : farthest_point_subsample(mesh.vertices, kSupportPoints))
    p.support_points.push_back(mesh.vertices[i].cast<double>());
  double area = 0;
  Eigen::Vector3d weighted = Eigen::Vector3d::Zero();
  for (const Eigen::Vector3i& f : mesh.faces) {
    const Eigen::Vector3d a = mesh.vertices[f[0]].cast<double>(), b = mesh.vertices[f[1]].cast<double>(),
                          c = mesh.vertices[f[2]].cast<double>();
    const double face_area = 0.5 * (b - a).cross(c - a).norm();
    area += face_area;
    weighted += face_area * (a + b + c) / 3;
  }
  p.centre_of_mass = area > 0 ? Eigen::Vector3d(weighted / area) : p.sphere.center;
  return p;
}

Eigen::Matrix3d random_rotation(Generator& rng) {
  Eigen::Quaterniond q(rng.normal(), rng.normal(), rng.normal(), rng.normal());
  q.normalize();
  return q.toRotationMatrix();
}

namespace {

struct OccupiedSphere {
  Eigen::Vector3d centre;  // world
  double radius;
};

// A point on the viewing ray of a random pixel (10% margin): on the plane when resting, else in the air.
std::optional<Eigen::Vector3d> spot_on_ray(const Intrinsics& camera, const Layout& layout, bool resting, Generator& rng,
                                           const LayoutOptions& o) {
  const Pose camera_to_world = layout.world_to_camera.inverse();
  const Eigen::Vector3d eye = camera_to_world.t;
  const double margin = 0.1;
  const Eigen::Vector3d ray_camera((rng.uniform(margin, 1 - margin) * camera.width - camera.cx) / camera.fx,
                                   (rng.uniform(margin, 1 - margin) * camera.height - camera.cy) / camera.fy, 1);
  const Eigen::Vector3d ray = (camera_to_world.R * ray_camera).normalized();
  const double plane_hit = ray.z() < -1e-6 ? -eye.z() / ray.z() : std::numeric_limits<double>::infinity();
  // Distances stay near the camera distance, so that no object is tiny: a ray hitting the plane far
  // away (near the horizon) takes a floating object, or none.
  const double near = o.distance_min * layout.camera_distance, far = o.distance_max * layout.camera_distance;
  if (resting && plane_hit > far) return std::nullopt;
  const double along = resting ? plane_hit : rng.uniform(near, std::max(near, std::min(far, 0.95 * plane_hit)));
  return eye + along * ray;
}

// Where a shape's centre goes (world): a random point on the plane or in the air near the looked-at
// point; nothing when a sampled spot is unusable.
std::optional<Eigen::Vector3d> clustered_spot(const Layout& layout, double typical_diameter, bool resting,
                                              Generator& rng, const LayoutOptions& o) {
  const double r = o.cluster_radius * typical_diameter * std::sqrt(rng.uniform());
  const double a = rng.uniform(0, 2 * M_PI);
  const double height = resting ? 0 : rng.uniform(0, std::max(o.cluster_radius * typical_diameter, 1e-3));
  const Eigen::Vector3d spot(r * std::cos(a), r * std::sin(a), height);
  if ((spot - layout.world_to_camera.inverse().t).norm() < kNearClearance) return std::nullopt;
  return spot;
}

// One attempt at placing a shape: a random pixel's viewing ray and a point on it (on the plane when
// resting), or a spot near the looked-at point (cluster_radius); a random rotation, settled into a
// stable pose when resting. Returns the model-to-world pose, or nothing when the spot is unusable.
std::optional<Pose> try_placement(const Intrinsics& camera, const Layout& layout, const Placeable& shape,
                                  double typical_diameter, bool whole, bool resting,
                                  const std::vector<OccupiedSphere>& occupied, Generator& rng,
                                  const LayoutOptions& o) {
  Pose model_to_world;
  model_to_world.R = random_rotation(rng);
  if (resting) model_to_world.R = settle_on_plane(shape.support_points, shape.centre_of_mass, model_to_world.R);
  std::optional<Eigen::Vector3d> spot =
      o.cluster_radius > 0 ? clustered_spot(layout, typical_diameter, resting, rng, o) : spot_on_ray(camera, layout, resting, rng, o);
  if (!spot) return std::nullopt;
  model_to_world.t = *spot - model_to_world.R * shape.sphere.center;
  const double lowest = lowest_point(shape, model_to_world);
  if (resting || lowest < 0) model_to_world.t.z() -= lowest;  // touch the plane / do not sink into it
  const Eigen::Vector3d centre = model_to_world.apply(shape.sphere.center);
  if (!in_frame(camera, layout.world_to_camera.apply(centre), shape.sphere.radius, whole)) return std::nullopt;
  for (const OccupiedSphere& s : occupied)
    if ((s.centre - centre).norm() < o.sphere_overlap * (s.radius + shape.sphere.radius)) return std::nullopt;
  return model_to_world;
}
}  // namespace

Layout sample_layout(const Intrinsics& camera, const std::vector<LayoutItem>& items, double typical_diameter,
                     Generator& rng, const LayoutOptions& o) {
  Layout layout;
  if (o.camera_distance_max_mm > 0) {
    layout.camera_distance = rng.uniform(o.camera_distance_min_mm, o.camera_distance_max_mm);
  } else {
    const double fill = rng.uniform(o.fill_min, o.fill_max);
    layout.camera_distance = camera.fy * typical_diameter / (fill * camera.height);
  }
  layout.world_to_camera = sample_camera(layout.camera_distance, rng, o);
  std::vector<OccupiedSphere> occupied;
  for (const LayoutItem& item : items) {
    const Placeable& shape = *item.shape;
    const bool whole = item.annotated && rng.uniform() < o.inside_fraction;
    const bool resting = rng.uniform() < o.resting_fraction;
    std::optional<Pose> placed;
    for (int attempt = 0; attempt < o.attempts && !placed; ++attempt)
      placed = try_placement(camera, layout, shape, typical_diameter, whole, resting, occupied, rng, o);
    layout.placed.push_back(placed.has_value());
    layout.poses.push_back(placed ? layout.world_to_camera * *placed : Pose{});
    if (placed) occupied.push_back({placed->apply(shape.sphere.center), shape.sphere.radius});
  }
  return layout;
}

}  // namespace rag6d
