#pragma once
// Distractor shapes for `rag6d synth`: textured boxes, spheres and cylinders that occlude the objects
// and clutter the scene but are not annotated; and the textured ground plane the objects rest on.
#include <opencv2/core.hpp>

#include "core/random.h"
#include "render/mesh.h"

namespace rag6d {

// Primitive meshes centred at the origin (mm), with outward normals, texture coordinates and the
// given texture (CV_8UC3).
Mesh textured_box(const Eigen::Vector3f& size, const cv::Mat& texture);
Mesh textured_sphere(float radius, const cv::Mat& texture, int segments = 32);
Mesh textured_cylinder(float radius, float height, const cv::Mat& texture, int segments = 32);  // axis z

// A box, sphere or cylinder whose largest extent is `size_mm`, with random proportions and a random
// procedural texture.
Mesh random_distractor(float size_mm, Generator& rng);

// A square of the given side in the z = 0 plane, normal +z, its texture repeated `tiles` times per side.
Mesh ground_plane(float side_mm, const cv::Mat& texture, float tiles);

// Four walls of the given height standing on the edges of that square, facing inwards, the texture
// repeated `tiles` times along each.
Mesh room_walls(float side_mm, float height_mm, const cv::Mat& texture, float tiles);

}  // namespace rag6d
