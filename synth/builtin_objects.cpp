#include "synth/builtin_objects.h"

#include <Eigen/Geometry>

#include <cmath>
#include <functional>
#include <unordered_map>

#include "render/mesh_geometry.h"

namespace rag6d {

namespace {

using Vec3 = Eigen::Vector3f;

// A sphere tessellated as a subdivided cube ("cube sphere"): nearly uniform triangles, no poles.
// Grid points on the cube surface have integer coordinates in [0, n]^3, which makes the seams
// between faces exact to merge.
struct UnitSphere {
  std::vector<Vec3> directions;
  std::vector<Eigen::Vector3i> faces;
};

UnitSphere cube_sphere(int n) {
  UnitSphere s;
  std::unordered_map<int64_t, int> index_of;
  auto vertex = [&](int x, int y, int z) {
    const int64_t key = (static_cast<int64_t>(x) * (n + 1) + y) * (n + 1) + z;
    auto [it, inserted] = index_of.emplace(key, static_cast<int>(s.directions.size()));
    if (inserted) {
      // tan warp evens out the triangle sizes between face centres and corners
      auto warp = [n](int c) { return std::tan((2.0f * c / n - 1.0f) * static_cast<float>(M_PI) / 4.0f); };
      s.directions.push_back(Vec3(warp(x), warp(y), warp(z)).normalized());
    }
    return it->second;
  };
  // Each face: the fixed axis, its value (0 or n), and the two free axes.
  for (int axis = 0; axis < 3; ++axis)
    for (int side : {0, n})
      for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j) {
          int q[4];
          const int corners[4][2] = {{i, j}, {i + 1, j}, {i + 1, j + 1}, {i, j + 1}};
          for (int c = 0; c < 4; ++c) {
            int p[3];
            p[axis] = side;
            p[(axis + 1) % 3] = corners[c][0];
            p[(axis + 2) % 3] = corners[c][1];
            q[c] = vertex(p[0], p[1], p[2]);
          }
          for (const Eigen::Vector3i& f : {Eigen::Vector3i(q[0], q[1], q[2]), Eigen::Vector3i(q[0], q[2], q[3])}) {
            const Vec3 &a = s.directions[f[0]], &b = s.directions[f[1]], &c = s.directions[f[2]];
            const bool outward = (b - a).cross(c - a).dot(a + b + c) > 0;
            s.faces.push_back(outward ? f : Eigen::Vector3i(f[0], f[2], f[1]));
          }
        }
  return s;
}

// A recipe: the superquadric radius along a unit direction, a deformation of the resulting point,
// and the colour as a function of the undeformed point.
struct Recipe {
  int id;
  std::string name;
  Vec3 half_size;  // superquadric semi-axes, mm
  float exponent;  // 2 = ellipsoid, larger = boxier
  std::function<Vec3(const Vec3& p, const Vec3& d)> deform;
  std::function<Vec3(const Vec3& p, const Vec3& d)> colour;
};

float superquadric_radius(const Vec3& d, const Vec3& half, float e) {
  float s = 0;
  for (int k = 0; k < 3; ++k) s += std::pow(std::abs(d[k] / half[k]), e);
  return std::pow(s, -1.0f / e);
}

// A smooth bump of the given height (mm) and angular width (radians) around direction `centre`.
float bump(const Vec3& d, const Vec3& centre, float height, float width) {
  const float angle = std::acos(std::clamp(d.dot(centre.normalized()), -1.0f, 1.0f));
  return height * std::exp(-0.5f * (angle / width) * (angle / width));
}

Vec3 mix(const Vec3& a, const Vec3& b, float t) { return a + (b - a) * std::clamp(t, 0.0f, 1.0f); }

// Deterministic value noise in [0, 1] from a 3D point (hash of the lattice cell, trilinear blend).
float value_noise(const Vec3& p) {
  auto hash = [](int x, int y, int z) {
    uint32_t h = static_cast<uint32_t>(x) * 73856093u ^ static_cast<uint32_t>(y) * 19349663u ^
                 static_cast<uint32_t>(z) * 83492791u;
    h ^= h >> 13;
    h *= 0x5bd1e995u;
    h ^= h >> 15;
    return (h & 0xffff) / 65535.0f;
  };
  const Vec3 f(std::floor(p.x()), std::floor(p.y()), std::floor(p.z()));
  const Vec3 t = p - f;
  const int x = static_cast<int>(f.x()), y = static_cast<int>(f.y()), z = static_cast<int>(f.z());
  float v = 0;
  for (int c = 0; c < 8; ++c) {
    const int dx = c & 1, dy = (c >> 1) & 1, dz = (c >> 2) & 1;
    const float w = (dx ? t.x() : 1 - t.x()) * (dy ? t.y() : 1 - t.y()) * (dz ? t.z() : 1 - t.z());
    v += w * hash(x + dx, y + dy, z + dz);
  }
  return v;
}

std::vector<Recipe> recipes() {
  const Vec3 white(0.95f, 0.95f, 0.92f), black(0.08f, 0.08f, 0.1f);
  return {
      {1,
       "brick",
       {70, 45, 30},
       6.0f,
       [](const Vec3& p, const Vec3& d) -> Vec3 {  // a knob on one shoulder of the top face
         return p + d * bump(d, Vec3(0.55f, 0.35f, 0.75f), 22.0f, 0.22f);
       },
       [=](const Vec3& p, const Vec3&) -> Vec3 {  // orange with white stripes along x and a black end cap
         const Vec3 orange(0.95f, 0.45f, 0.1f);
         if (p.x() < -55) return black;
         return std::fmod(std::abs(p.x() + 200.0f), 24.0f) < 6.0f ? white : orange;
       }},
      {2,
       "banana",
       {95, 24, 24},
       2.2f,
       [](const Vec3& p, const Vec3&) -> Vec3 {  // bent in y, tapered towards +x
         const float taper = 1.0f - 0.35f * (p.x() / 95.0f + 1.0f) / 2.0f;
         return Vec3(p.x(), p.y() * taper + 0.0045f * p.x() * p.x(), p.z() * taper);
       },
       [](const Vec3& p, const Vec3&) -> Vec3 {  // yellow, green towards one end, brown spots
         const Vec3 yellow(0.95f, 0.85f, 0.2f), green(0.3f, 0.65f, 0.15f), brown(0.4f, 0.22f, 0.08f);
         const Vec3 base = mix(yellow, green, (p.x() - 40.0f) / 50.0f);
         return value_noise(p / 9.0f) > 0.78f ? brown : base;
       }},
      {3,
       "pear",
       {42, 42, 42},
       2.0f,
       [](const Vec3& p, const Vec3& d) -> Vec3 {  // wide bottom, narrow leaning top, a dent on one side
         const float scale = 1.0f + 0.3f * d.z() - 0.12f * d.x() * d.z();
         Vec3 q = p * scale;
         q.x() += 0.12f * std::max(0.0f, q.z());
         return q - d * bump(d, Vec3(-0.2f, -1.0f, -0.1f), 8.0f, 0.35f);
       },
       [=](const Vec3& p, const Vec3&) -> Vec3 {  // green and white checker, a red band low on one side
         const Vec3 green(0.2f, 0.6f, 0.3f), red(0.85f, 0.1f, 0.15f);
         if (p.z() < -15 && p.z() > -25 && p.y() > 0) return red;
         const int cell = static_cast<int>(std::floor(p.x() / 14)) + static_cast<int>(std::floor(p.y() / 14)) +
                          static_cast<int>(std::floor(p.z() / 14));
         return (cell & 1) ? green : white;
       }},
      {4,
       "wedge",
       {60, 38, 48},
       4.0f,
       [](const Vec3& p, const Vec3&) -> Vec3 {  // tapered towards the top, sheared in x
         const float t = (p.z() / 48.0f + 1.0f) / 2.0f;
         return Vec3(p.x() * (1.0f - 0.45f * t) + 18.0f * t, p.y() * (1.0f - 0.2f * t), p.z());
       },
       [=](const Vec3& p, const Vec3&) -> Vec3 {  // blue, a yellow diagonal band, a white bottom
         const Vec3 blue(0.15f, 0.3f, 0.85f), yellow(0.95f, 0.8f, 0.1f);
         if (p.z() < -40) return white;
         return std::abs(p.x() + 0.8f * p.z() - 10.0f) < 9.0f ? yellow : blue;
       }},
      {5,
       "tooth",
       {34, 30, 52},
       3.0f,
       [](const Vec3& p, const Vec3& d) -> Vec3 {  // twisted about z, two roots of different lengths
         const float angle = 0.7f * (p.z() / 52.0f);
         const float c = std::cos(angle), s = std::sin(angle);
         Vec3 q(c * p.x() - s * p.y(), s * p.x() + c * p.y(), p.z());
         q += d * (bump(d, Vec3(0.45f, 0.3f, -1.0f), 26.0f, 0.22f) + bump(d, Vec3(-0.5f, -0.2f, -1.0f), 14.0f, 0.2f));
         return q;
       },
       [](const Vec3& p, const Vec3&) -> Vec3 {  // purple marbled by noise, pink crown
         const Vec3 purple(0.5f, 0.2f, 0.65f), pink(0.95f, 0.55f, 0.7f), dark(0.2f, 0.05f, 0.3f);
         if (p.z() > 38) return pink;
         return mix(purple, dark, value_noise(p / 7.0f) * 1.6f - 0.4f);
       }},
      {6,
       "boot",
       {55, 28, 40},
       3.5f,
       [](const Vec3& p, const Vec3& d) -> Vec3 {  // a long toe on one side and a high shaft on the other
         Vec3 q = p;
         if (q.x() < 0) q.z() += 0.55f * std::max(0.0f, q.z()) * (-q.x() / 55.0f);
         return q + d * bump(d, Vec3(1.0f, 0.0f, -0.5f), 20.0f, 0.3f);
       },
       [=](const Vec3& p, const Vec3& d) -> Vec3 {  // brown leather, black sole, white laces on the front
         const Vec3 brown(0.55f, 0.32f, 0.15f);
         if (p.z() < -30) return black;
         if (d.y() > 0.6f && std::fmod(std::abs(p.z() + 100.0f), 10.0f) < 3.0f) return white;
         return brown * (0.85f + 0.3f * value_noise(p / 5.0f));
       }},
  };
}

}  // namespace

std::vector<BuiltinObject> builtin_objects(int resolution) {
  const UnitSphere sphere = cube_sphere(resolution);
  std::vector<BuiltinObject> objects;
  for (const Recipe& r : recipes()) {
    BuiltinObject obj;
    obj.id = r.id;
    obj.name = r.name;
    Mesh& m = obj.mesh;
    m.faces = sphere.faces;
    for (const Vec3& d : sphere.directions) {
      const Vec3 p = d * superquadric_radius(d, r.half_size, r.exponent);
      m.vertices.push_back(r.deform(p, d));
      m.colors.push_back(r.colour(p, d));
    }
    // Centre the deformed object on its bounding box so that models sit at the origin, as in BOP.
    const Eigen::Vector3f centre = bounding_box(m.vertices).center().cast<float>();
    for (Vec3& v : m.vertices) v -= centre;
    m.normals = vertex_normals_from_faces(m.vertices, m.faces);
    objects.push_back(std::move(obj));
  }
  return objects;
}

}  // namespace rag6d
