#include "synth/synth_distractors.h"

#include <cmath>

#include "synth/synth_textures.h"

namespace rag6d {

namespace {

constexpr int kDistractorTextureSize = 256;

using Vec3 = Eigen::Vector3f;

int add_vertex(Mesh& mesh, const Vec3& position, const Vec3& normal, float u, float v) {
  mesh.vertices.push_back(position);
  mesh.normals.push_back(normal);
  mesh.uvs.emplace_back(u, v);
  return static_cast<int>(mesh.vertices.size()) - 1;
}

// Two counter-clockwise triangles (seen from the side `normal` points to) over the quad a b c d.
void add_quad(Mesh& mesh, int a, int b, int c, int d) {
  mesh.faces.emplace_back(a, b, c);
  mesh.faces.emplace_back(a, c, d);
}

// A flat disc cap of a cylinder at height z, facing +z (up) or -z.
void add_cap(Mesh& mesh, float radius, float z, bool up, int segments) {
  const Vec3 normal(0, 0, up ? 1.f : -1.f);
  const int centre = add_vertex(mesh, Vec3(0, 0, z), normal, 0.5f, 0.5f);
  const int first = static_cast<int>(mesh.vertices.size());
  for (int i = 0; i < segments; ++i) {
    const float a = 2 * static_cast<float>(M_PI) * i / segments;
    add_vertex(mesh, Vec3(radius * std::cos(a), radius * std::sin(a), z), normal, 0.5f + 0.5f * std::cos(a),
               0.5f + 0.5f * std::sin(a));
  }
  for (int i = 0; i < segments; ++i) {
    const int p = first + i, q = first + (i + 1) % segments;
    mesh.faces.push_back(up ? Eigen::Vector3i(centre, p, q) : Eigen::Vector3i(centre, q, p));
  }
}

}  // namespace

Mesh textured_box(const Vec3& size, const cv::Mat& texture) {
  Mesh mesh;
  mesh.texture = texture;
  const Vec3 h = size / 2;
  for (int axis = 0; axis < 3; ++axis)
    for (float sign : {-1.f, 1.f}) {
      Vec3 n = Vec3::Zero();
      n[axis] = sign;
      // u, v span the face so that u x v = n: the quad is counter-clockwise seen from outside
      Vec3 u = Vec3::Unit((axis + 1) % 3), v = Vec3::Unit((axis + 2) % 3);
      if (sign < 0) std::swap(u, v);
      int q[4];
      const float corners[4][2] = {{-1, -1}, {1, -1}, {1, 1}, {-1, 1}};
      for (int c = 0; c < 4; ++c)
        q[c] = add_vertex(mesh, (n + corners[c][0] * u + corners[c][1] * v).cwiseProduct(h), n,
                          0.5f + 0.5f * corners[c][0], 0.5f + 0.5f * corners[c][1]);
      add_quad(mesh, q[0], q[1], q[2], q[3]);
    }
  return mesh;
}

Mesh textured_sphere(float radius, const cv::Mat& texture, int segments) {
  Mesh mesh;
  mesh.texture = texture;
  const int rings = segments / 2;
  // a latitude-longitude grid with a duplicated seam column, so that u runs 0..1 without wrapping
  for (int r = 0; r <= rings; ++r)
    for (int s = 0; s <= segments; ++s) {
      const float theta = static_cast<float>(M_PI) * r / rings, phi = 2 * static_cast<float>(M_PI) * s / segments;
      const Vec3 d(std::sin(theta) * std::cos(phi), std::sin(theta) * std::sin(phi), std::cos(theta));
      add_vertex(mesh, radius * d, d, static_cast<float>(s) / segments, 1 - static_cast<float>(r) / rings);
    }
  const int row = segments + 1;
  for (int r = 0; r < rings; ++r)
    for (int s = 0; s < segments; ++s) {
      const int a = r * row + s, b = a + row;
      // theta grows downwards from +z: (a, b, b+1) is counter-clockwise seen from outside; at the poles
      // one of the two triangles of a grid cell collapses to a line and is left out
      if (r < rings - 1) mesh.faces.emplace_back(a, b, b + 1);
      if (r > 0) mesh.faces.emplace_back(a, b + 1, a + 1);
    }
  return mesh;
}

Mesh textured_cylinder(float radius, float height, const cv::Mat& texture, int segments) {
  Mesh mesh;
  mesh.texture = texture;
  const float h = height / 2;
  for (int s = 0; s <= segments; ++s) {
    const float a = 2 * static_cast<float>(M_PI) * s / segments;
    const Vec3 n(std::cos(a), std::sin(a), 0);
    add_vertex(mesh, Vec3(radius * n.x(), radius * n.y(), -h), n, static_cast<float>(s) / segments, 0);
    add_vertex(mesh, Vec3(radius * n.x(), radius * n.y(), h), n, static_cast<float>(s) / segments, 1);
  }
  for (int s = 0; s < segments; ++s) add_quad(mesh, 2 * s, 2 * s + 2, 2 * s + 3, 2 * s + 1);
  add_cap(mesh, radius, h, true, segments);
  add_cap(mesh, radius, -h, false, segments);
  return mesh;
}

Mesh random_distractor(float size_mm, Generator& rng) {
  const cv::Mat texture = random_texture(kDistractorTextureSize, kDistractorTextureSize, rng);
  auto proportion = [&] { return static_cast<float>(rng.uniform(0.25, 1.0)); };
  switch (rng.randint(0, 3)) {
    case 0:
      return textured_box(size_mm * Vec3(1, proportion(), proportion()), texture);
    case 1:
      return textured_sphere(size_mm / 2, texture);
    default: {
      const float diameter = size_mm * proportion();
      return rng.uniform() < 0.5 ? textured_cylinder(diameter / 2, size_mm, texture)
                                 : textured_cylinder(size_mm / 2, diameter, texture);
    }
  }
}

Mesh ground_plane(float side_mm, const cv::Mat& texture, float tiles) {
  Mesh mesh;
  mesh.texture = texture;
  const float h = side_mm / 2;
  const Vec3 up(0, 0, 1);
  const int a = add_vertex(mesh, Vec3(-h, -h, 0), up, 0, 0), b = add_vertex(mesh, Vec3(h, -h, 0), up, tiles, 0),
            c = add_vertex(mesh, Vec3(h, h, 0), up, tiles, tiles), d = add_vertex(mesh, Vec3(-h, h, 0), up, 0, tiles);
  add_quad(mesh, a, b, c, d);
  return mesh;
}

Mesh room_walls(float side_mm, float height_mm, const cv::Mat& texture, float tiles) {
  Mesh mesh;
  mesh.texture = texture;
  const float h = side_mm / 2, v_tiles = tiles * height_mm / side_mm;
  for (int wall = 0; wall < 4; ++wall) {
    // wall `wall` stands at distance h from the centre along `out`, its normal pointing back in
    const float angle = static_cast<float>(M_PI) / 2 * wall;
    const Vec3 out(std::cos(angle), std::sin(angle), 0), along(-std::sin(angle), std::cos(angle), 0);
    const Vec3 n = -out, up(0, 0, 1);
    // a -> b runs against `along`: (b - a) x (d - a) points inwards, counter-clockwise seen from inside
    const int a = add_vertex(mesh, h * out + h * along, n, 0, 0);
    const int b = add_vertex(mesh, h * out - h * along, n, tiles, 0);
    const int c = add_vertex(mesh, h * out - h * along + height_mm * up, n, tiles, v_tiles);
    const int d = add_vertex(mesh, h * out + h * along + height_mm * up, n, 0, v_tiles);
    add_quad(mesh, a, b, c, d);
  }
  return mesh;
}

}  // namespace rag6d
