#include "synth/stable_rest.h"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>

namespace rag6d {

namespace {

constexpr int kMaxTips = 32;            // tipping steps before giving up (the pose is then left as it is)
constexpr double kContactFraction = 2e-3;  // contact: within this fraction of the shape's size above the lowest point

double cross2(const Eigen::Vector2d& a, const Eigen::Vector2d& b) { return a.x() * b.y() - a.y() * b.x(); }

// Andrew's monotone chain: the convex hull of 2-D points, counter-clockwise, collinear points dropped.
std::vector<Eigen::Vector2d> convex_hull(std::vector<Eigen::Vector2d> p) {
  std::sort(p.begin(), p.end(), [](const auto& a, const auto& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
  if (p.size() < 3) return p;
  std::vector<Eigen::Vector2d> hull(2 * p.size());
  size_t k = 0;
  for (size_t i = 0; i < p.size(); ++i) {
    while (k >= 2 && cross2(hull[k - 1] - hull[k - 2], p[i] - hull[k - 2]) <= 0) --k;
    hull[k++] = p[i];
  }
  for (size_t i = p.size() - 1, lower = k + 1; i-- > 0;) {
    while (k >= lower && cross2(hull[k - 1] - hull[k - 2], p[i] - hull[k - 2]) <= 0) --k;
    hull[k++] = p[i];
  }
  hull.resize(k - 1);
  return hull;
}

// The point of the polygon (a point, a segment or a counter-clockwise hull) nearest to `q`, and
// whether `q` is strictly inside it.
Eigen::Vector2d nearest_on_polygon(const std::vector<Eigen::Vector2d>& hull, const Eigen::Vector2d& q, bool& inside) {
  inside = hull.size() >= 3;
  Eigen::Vector2d best = hull[0];
  double best_distance = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i < hull.size(); ++i) {
    const Eigen::Vector2d a = hull[i], b = hull[(i + 1) % hull.size()];
    if (hull.size() >= 3 && cross2(b - a, q - a) <= 0) inside = false;
    const Eigen::Vector2d ab = b - a;
    const double t = ab.squaredNorm() > 0 ? std::clamp((q - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
    const Eigen::Vector2d c = a + t * ab;
    if ((q - c).norm() < best_distance) best_distance = (q - c).norm(), best = c;
  }
  return best;
}

}  // namespace

Eigen::Matrix3d settle_on_plane(const std::vector<Eigen::Vector3d>& points, const Eigen::Vector3d& centre_of_mass,
                                const Eigen::Matrix3d& rotation) {
  Eigen::Matrix3d R = rotation;
  double size = 0;
  for (const Eigen::Vector3d& p : points) size = std::max(size, (p - centre_of_mass).norm());
  const double contact = kContactFraction * size;
  for (int step = 0; step < kMaxTips; ++step) {
    std::vector<Eigen::Vector3d> world(points.size());
    double lowest = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < points.size(); ++i) {
      world[i] = R * points[i];
      lowest = std::min(lowest, world[i].z());
    }
    std::vector<Eigen::Vector2d> contacts;
    for (const Eigen::Vector3d& w : world)
      if (w.z() <= lowest + contact) contacts.push_back(w.head<2>());
    const Eigen::Vector3d com = R * centre_of_mass;
    bool inside = false;
    const Eigen::Vector2d pivot = nearest_on_polygon(convex_hull(contacts), com.head<2>(), inside);
    const Eigen::Vector2d offset = com.head<2>() - pivot;
    if (inside || offset.norm() < contact) return R;
    // Tip about the horizontal axis through the pivot, perpendicular to the offset, so that the centre of
    // mass goes down, until the next point touches the plane: a point at horizontal distance a beyond
    // the pivot (along the offset) and height c above it touches after atan2(c, a).
    const Eigen::Vector3d d(offset.x() / offset.norm(), offset.y() / offset.norm(), 0);
    const Eigen::Vector3d axis = Eigen::Vector3d::UnitZ().cross(d);
    const Eigen::Vector3d pivot3(pivot.x(), pivot.y(), lowest);
    double angle = M_PI / 2;
    for (const Eigen::Vector3d& w : world) {
      const double a = (w - pivot3).dot(d), c = w.z() - lowest;
      if (a > contact) angle = std::min(angle, std::atan2(c, a));
    }
    R = Eigen::AngleAxisd(std::max(angle, 1e-4), axis).toRotationMatrix() * R;
  }
  return R;
}

}  // namespace rag6d
