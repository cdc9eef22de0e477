#include "render/mesh_geometry.h"

#include <Eigen/Geometry>
#include <Eigen/LU>

#include <algorithm>
#include <array>
#include <numeric>
#include <random>
#include <stdexcept>

namespace rag6d {

BoundingBox bounding_box(const std::vector<Eigen::Vector3f>& points) {
  if (points.empty()) throw std::invalid_argument("bounding_box: no points");
  BoundingBox box{points[0].cast<double>(), points[0].cast<double>()};
  for (const Eigen::Vector3f& p : points) {
    box.min = box.min.cwiseMin(p.cast<double>());
    box.max = box.max.cwiseMax(p.cast<double>());
  }
  return box;
}

namespace {

using Vec = Eigen::Vector3d;

bool contains(const BoundingSphere& s, const Vec& p) {
  return (p - s.center).norm() <= s.radius * (1 + 1e-10) + 1e-10;  // slack for the rounding of the constructions
}

BoundingSphere sphere_of(const Vec& a, const Vec& b) { return {0.5 * (a + b), 0.5 * (a - b).norm()}; }

// The smallest sphere with a, b, c on its boundary: centred at their circumcentre.
BoundingSphere sphere_of(const Vec& a, const Vec& b, const Vec& c) {
  const Vec ab = b - a, ac = c - a, n = ab.cross(ac);
  const double n2 = n.squaredNorm();
  if (n2 <= 1e-20 * ab.squaredNorm() * ac.squaredNorm()) {  // collinear: the farthest pair decides
    BoundingSphere best = sphere_of(a, b);
    for (const BoundingSphere& s : {sphere_of(a, c), sphere_of(b, c)})
      if (s.radius > best.radius) best = s;
    return best;
  }
  const Vec offset = (ac.squaredNorm() * n.cross(ab) + ab.squaredNorm() * ac.cross(n)) / (2 * n2);
  return {a + offset, offset.norm()};
}

// The sphere through four points; for (nearly) coplanar points the smallest pair/triple sphere holding all four.
BoundingSphere sphere_of(const Vec& a, const Vec& b, const Vec& c, const Vec& d) {
  Eigen::Matrix3d m;
  m.row(0) = (b - a).transpose();
  m.row(1) = (c - a).transpose();
  m.row(2) = (d - a).transpose();
  const Vec rhs(0.5 * (b - a).squaredNorm(), 0.5 * (c - a).squaredNorm(), 0.5 * (d - a).squaredNorm());
  const double scale = (b - a).norm() * (c - a).norm() * (d - a).norm();
  if (std::abs(m.determinant()) > 1e-12 * scale) {
    const Vec offset = m.partialPivLu().solve(rhs);
    return {a + offset, offset.norm()};
  }
  const std::array<Vec, 4> p = {a, b, c, d};
  BoundingSphere best{Vec::Zero(), std::numeric_limits<double>::infinity()};
  auto consider = [&](const BoundingSphere& s) {
    if (s.radius < best.radius && std::all_of(p.begin(), p.end(), [&](const Vec& q) { return contains(s, q); }))
      best = s;
  };
  for (int i = 0; i < 4; ++i)
    for (int j = i + 1; j < 4; ++j) {
      consider(sphere_of(p[i], p[j]));
      for (int k = j + 1; k < 4; ++k) consider(sphere_of(p[i], p[j], p[k]));
    }
  return best;
}

}  // namespace

BoundingSphere bounding_sphere(const std::vector<Eigen::Vector3f>& points) {
  if (points.empty()) throw std::invalid_argument("bounding_sphere: no points");
  // Welzl's algorithm as nested loops over a shuffled copy (expected linear time): each loop level
  // fixes one more point on the boundary, at most four in 3D.
  std::vector<Vec> p(points.size());
  std::transform(points.begin(), points.end(), p.begin(), [](const Eigen::Vector3f& x) { return x.cast<double>(); });
  std::shuffle(p.begin(), p.end(), std::mt19937_64(0x5eed));
  BoundingSphere s{p[0], 0};
  for (size_t i = 1; i < p.size(); ++i) {
    if (contains(s, p[i])) continue;
    s = {p[i], 0};
    for (size_t j = 0; j < i; ++j) {
      if (contains(s, p[j])) continue;
      s = sphere_of(p[i], p[j]);
      for (size_t k = 0; k < j; ++k) {
        if (contains(s, p[k])) continue;
        s = sphere_of(p[i], p[j], p[k]);
        for (size_t l = 0; l < k; ++l)
          if (!contains(s, p[l])) s = sphere_of(p[i], p[j], p[k], p[l]);
      }
    }
  }
  return s;
}

double diameter(const std::vector<Eigen::Vector3f>& points) {
  if (points.size() < 2) return 0;
  // A point p can only be an end of a pair longer than a known pair length L if
  // |p - c| >= L - R (triangle inequality through the enclosing sphere's centre c, radius R).
  const BoundingSphere sphere = bounding_sphere(points);
  auto farthest_from = [&](const Vec& q) {
    size_t best = 0;
    double best_d = -1;
    for (size_t i = 0; i < points.size(); ++i) {
      const double d = (points[i].cast<double>() - q).squaredNorm();
      if (d > best_d) best_d = d, best = i;
    }
    return best;
  };
  const size_t a = farthest_from(sphere.center);
  const size_t b = farthest_from(points[a].cast<double>());
  const double lower = (points[a].cast<double>() - points[b].cast<double>()).norm();
  std::vector<Vec> candidates;
  for (const Eigen::Vector3f& p : points)
    if ((p.cast<double>() - sphere.center).norm() >= lower - sphere.radius - 1e-9 * (1 + lower))
      candidates.push_back(p.cast<double>());
  double best2 = lower * lower;
  for (size_t i = 0; i < candidates.size(); ++i)
    for (size_t j = i + 1; j < candidates.size(); ++j)
      best2 = std::max(best2, (candidates[i] - candidates[j]).squaredNorm());
  return std::sqrt(best2);
}

namespace {

// Surface colour at barycentric (w0, w1, w2) of face f.
Eigen::Vector3f colour_at(const Mesh& mesh, const Eigen::Vector3i& f, float w0, float w1, float w2) {
  if (mesh.has_texture()) {
    const Eigen::Vector2f uv = w0 * mesh.uvs[f[0]] + w1 * mesh.uvs[f[1]] + w2 * mesh.uvs[f[2]];
    const int cols = mesh.texture.cols, rows = mesh.texture.rows;
    const int x = std::clamp(static_cast<int>(uv.x() * cols), 0, cols - 1);
    const int y = std::clamp(static_cast<int>((1.f - uv.y()) * rows), 0, rows - 1);  // v = 0 is the bottom row
    const cv::Vec3b bgr = mesh.texture.at<cv::Vec3b>(y, x);
    return Eigen::Vector3f(bgr[2], bgr[1], bgr[0]) / 255.f;
  }
  if (mesh.has_colors()) return w0 * mesh.colors[f[0]] + w1 * mesh.colors[f[1]] + w2 * mesh.colors[f[2]];
  return Eigen::Vector3f::Ones();
}

}  // namespace

SurfaceSamples sample_surface(const Mesh& mesh, int count, uint64_t seed) {
  if (mesh.faces.empty()) throw std::invalid_argument("sample_surface: the mesh has no faces");
  if (mesh.normals.size() != mesh.vertices.size())
    throw std::invalid_argument("sample_surface: the mesh needs one normal per vertex (load_mesh provides them)");
  std::vector<double> cumulative_area(mesh.faces.size());
  double total = 0;
  for (size_t i = 0; i < mesh.faces.size(); ++i) {
    const Eigen::Vector3i& f = mesh.faces[i];
    total += 0.5 * (mesh.vertices[f[1]] - mesh.vertices[f[0]])
                       .cast<double>()
                       .cross((mesh.vertices[f[2]] - mesh.vertices[f[0]]).cast<double>())
                       .norm();
    cumulative_area[i] = total;
  }
  if (!(total > 0)) throw std::invalid_argument("sample_surface: the mesh has zero surface area");
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uniform(0.0, 1.0);
  SurfaceSamples s;
  for (int n = 0; n < count; ++n) {
    const double at = uniform(rng) * total;
    const size_t i =
        std::min<size_t>(std::upper_bound(cumulative_area.begin(), cumulative_area.end(), at) - cumulative_area.begin(),
                         mesh.faces.size() - 1);
    const Eigen::Vector3i& f = mesh.faces[i];
    // Uniform on the triangle: sqrt warps the first coordinate so the density is flat.
    const float r1 = static_cast<float>(std::sqrt(uniform(rng))), r2 = static_cast<float>(uniform(rng));
    const float w0 = 1 - r1, w1 = r1 * (1 - r2), w2 = r1 * r2;
    const Eigen::Vector3f &a = mesh.vertices[f[0]], &b = mesh.vertices[f[1]], &c = mesh.vertices[f[2]];
    s.points.push_back(w0 * a + w1 * b + w2 * c);
    Eigen::Vector3f normal = (b - a).cross(c - a).normalized();
    // The winding of scanned meshes is not always consistent; the vertex normals say which side is out.
    if (normal.dot(mesh.normals[f[0]] + mesh.normals[f[1]] + mesh.normals[f[2]]) < 0) normal = -normal;
    s.normals.push_back(normal);
    s.colors.push_back(colour_at(mesh, f, w0, w1, w2));
    s.faces.push_back(static_cast<int>(i));
  }
  return s;
}

std::vector<int> farthest_point_subsample(const std::vector<Eigen::Vector3f>& points, int count) {
  const int n = static_cast<int>(points.size());
  if (count >= n) {
    std::vector<int> all(n);
    std::iota(all.begin(), all.end(), 0);
    return all;
  }
  std::vector<int> chosen;
  if (count <= 0) return chosen;
  Eigen::Vector3f centroid = Eigen::Vector3f::Zero();
  for (const Eigen::Vector3f& p : points) centroid += p;
  centroid /= static_cast<float>(n);
  std::vector<float> distance(n);  // squared distance to the nearest chosen point (to the centroid at first)
  for (int i = 0; i < n; ++i) distance[i] = (points[i] - centroid).squaredNorm();
  int next = static_cast<int>(std::max_element(distance.begin(), distance.end()) - distance.begin());
  std::fill(distance.begin(), distance.end(), std::numeric_limits<float>::infinity());
  while (static_cast<int>(chosen.size()) < count) {
    chosen.push_back(next);
    int farthest = 0;
    for (int i = 0; i < n; ++i) {
      distance[i] = std::min(distance[i], (points[i] - points[next]).squaredNorm());
      if (distance[i] > distance[farthest]) farthest = i;
    }
    next = farthest;
  }
  return chosen;
}

}  // namespace rag6d
