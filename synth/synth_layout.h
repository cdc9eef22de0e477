#pragma once
// Where things go in a synthetic image: a camera looking down at a ground plane, and objects and
// distractors either resting on the plane or floating above it, spread over the image without
// interpenetrating (bounding spheres may overlap a little, so occlusions are frequent).
#include <Eigen/Core>
#include <vector>

#include "core/random.h"
#include "render/camera.h"
#include "render/mesh.h"
#include "render/mesh_geometry.h"

namespace rag6d {

// What placement needs to know about a mesh: its bounding sphere, a few well-spread vertices to find
// its lowest point and support when it rests on the plane, and its centre of mass (of the surface).
struct Placeable {
  BoundingSphere sphere;
  std::vector<Eigen::Vector3d> support_points;
  Eigen::Vector3d centre_of_mass = Eigen::Vector3d::Zero();
};
Placeable make_placeable(const Mesh& mesh);

struct LayoutOptions {
  double elevation_min_deg = 20, elevation_max_deg = 80;  // camera above the plane
  double roll_max_deg = 20;                               // camera rotation about its optical axis
  double fill_min = 0.15, fill_max = 0.35;  // a typical object's diameter as a fraction of the image height
  double camera_distance_min_mm = 0, camera_distance_max_mm = 0;  // when set (> 0): the camera's distance
                                                                  // to the looked-at point, instead of fill
  double resting_fraction = 0.6;  // objects resting stably on the plane; the rest float above it
  double cluster_radius = 0;      // > 0: items gather within this many typical diameters of the looked-at
                                  // point (close together: frequent occlusion); 0: anywhere in the image
  double distance_min = 0.5, distance_max = 1.6;  // object distances, relative to the camera distance
  double inside_fraction = 0.85;                  // annotated objects kept entirely inside the image; the others
                                                  // only have their centre inside (truncated instances)
  double sphere_overlap = 0.8;                    // bounding-sphere centres at least this times the radii sum apart
  int attempts = 50;                              // placements tried per item before it is left out
};

struct LayoutItem {
  const Placeable* shape = nullptr;
  bool annotated = false;  // objects with GT; false for distractors
};

struct Layout {
  Pose world_to_camera;        // world = the plane's frame: z up, plane z = 0, looked-at point at the origin
  double camera_distance = 0;  // to the looked-at point, mm
  std::vector<Pose> poses;     // model to camera, one per item
  std::vector<bool> placed;    // false for an item without a free spot (leave it out of the image)
};

// `typical_diameter` sets the camera distance. Items are placed in order (put annotated ones first).
Layout sample_layout(const Intrinsics& camera, const std::vector<LayoutItem>& items, double typical_diameter,
                     Generator& rng, const LayoutOptions& options = {});

// A rotation drawn uniformly from SO(3) (a normalised Gaussian quaternion).
Eigen::Matrix3d random_rotation(Generator& rng);

}  // namespace rag6d
