#include "pose/p3p.h"

#include <algorithm>
#include <cmath>

#include <Eigen/Geometry>

namespace rag6d {
namespace {

// Polynomials as coefficients, lowest power first.
template <int A, int B>
Eigen::Matrix<double, A + B - 1, 1> multiply(const Eigen::Matrix<double, A, 1>& a, const Eigen::Matrix<double, B, 1>& b) {
  Eigen::Matrix<double, A + B - 1, 1> p = Eigen::Matrix<double, A + B - 1, 1>::Zero();
  for (int i = 0; i < A; ++i)
    for (int j = 0; j < B; ++j) p[i + j] += a[i] * b[j];
  return p;
}

double evaluate(const double c[5], double x, double& derivative) {
  double value = c[4];
  derivative = 0;
  for (int i = 3; i >= 0; --i) derivative = derivative * x + value, value = value * x + c[i];
  return value;
}

// The largest real root of m^3 + a2 m^2 + a1 m + a0 (Cardano, or the trigonometric form when all
// three roots are real).
double largest_cubic_root(double a2, double a1, double a0) {
  const double q = (3 * a1 - a2 * a2) / 9, r = (9 * a2 * a1 - 27 * a0 - 2 * a2 * a2 * a2) / 54;
  const double discriminant = q * q * q + r * r;
  double m;
  if (discriminant >= 0) {
    const double s = std::sqrt(discriminant);
    m = std::cbrt(r + s) + std::cbrt(r - s) - a2 / 3;
  } else {
    const double theta = std::acos(std::clamp(r / std::sqrt(-q * q * q), -1.0, 1.0));
    m = 2 * std::sqrt(-q) * std::cos(theta / 3) - a2 / 3;
  }
  for (int i = 0; i < 2; ++i) {  // Newton: the closed form loses digits when roots are close
    const double f = ((m + a2) * m + a1) * m + a0, df = (3 * m + 2 * a2) * m + a1;
    if (df != 0) m -= f / df;
  }
  return m;
}

// Roots of x^2 + b x + c; a slightly negative discriminant (rounding at a double root) counts as 0.
int quadratic_roots(double b, double c, double* roots) {
  double discriminant = b * b - 4 * c;
  if (discriminant < -1e-12 * std::max(1.0, b * b)) return 0;
  discriminant = std::sqrt(std::max(0.0, discriminant));
  roots[0] = (-b + discriminant) / 2;
  roots[1] = (-b - discriminant) / 2;
  return 2;
}

// A right-handed orthonormal frame of a triangle: first axis along p1 - p0, third its normal.
Eigen::Matrix3d triangle_frame(const Eigen::Vector3d& p0, const Eigen::Vector3d& p1, const Eigen::Vector3d& p2) {
  Eigen::Matrix3d f;
  f.col(0) = (p1 - p0).normalized();
  f.col(2) = f.col(0).cross(p2 - p0).normalized();
  f.col(1) = f.col(2).cross(f.col(0));
  return f;
}

// The three laws of cosines s_i^2 + s_j^2 - 2 s_i s_j cos_ij = d_ij^2 for the distances s along
// the rays (ray pairs 1-2, 1-3, 2-3: angles gamma, beta, alpha; squared sides c2, b2, a2).
struct RayTriangle {
  double cos_alpha, cos_beta, cos_gamma, a2, b2, c2;

  Eigen::Vector3d residual(const Eigen::Vector3d& s) const {
    return {s[0] * s[0] + s[1] * s[1] - 2 * s[0] * s[1] * cos_gamma - c2,
            s[0] * s[0] + s[2] * s[2] - 2 * s[0] * s[2] * cos_beta - b2,
            s[1] * s[1] + s[2] * s[2] - 2 * s[1] * s[2] * cos_alpha - a2};
  }
  // Newton steps, each kept only when better: a root of an ill-conditioned quartic can be off in
  // the fifth digit.
  Eigen::Vector3d polish(Eigen::Vector3d s) const {
    Eigen::Vector3d r = residual(s);
    for (int step = 0; step < 2; ++step) {
      Eigen::Matrix3d J;
      J << 2 * (s[0] - s[1] * cos_gamma), 2 * (s[1] - s[0] * cos_gamma), 0,  //
          2 * (s[0] - s[2] * cos_beta), 0, 2 * (s[2] - s[0] * cos_beta),      //
          0, 2 * (s[1] - s[2] * cos_alpha), 2 * (s[2] - s[1] * cos_alpha);
      const Eigen::Vector3d next = s - J.partialPivLu().solve(r), next_r = residual(next);
      if (!(next_r.norm() < r.norm())) break;
      s = next, r = next_r;
    }
    return s;
  }
};

}  // namespace

int real_quartic_roots(const double c[5], double roots[4]) {
  // Ferrari: x = y - A/4 gives y^4 + p y^2 + q y + r; with m > 0 a root of the resolvent cubic
  // 8m^3 + 8p m^2 + (2p^2 - 8r) m - q^2, it factors into y^2 -+ s y + p/2 + m +- q / (2s), s = sqrt(2m).
  const double A = c[3] / c[4], B = c[2] / c[4], C = c[1] / c[4], D = c[0] / c[4];
  const double p = B - 3 * A * A / 8, q = C - A * B / 2 + A * A * A / 8,
               r = D - A * C / 4 + A * A * B / 16 - 3 * A * A * A * A / 256;
  double y[4];
  int n = 0;
  if (std::abs(q) < 1e-14 * std::max({1.0, p * p, std::abs(r)})) {  // biquadratic: y^2 is a root of z^2 + p z + r
    double z[2];
    for (int i = 0, k = quadratic_roots(p, r, z); i < k; ++i)
      if (z[i] >= 0) y[n++] = std::sqrt(z[i]), y[n++] = -std::sqrt(z[i]);
  } else {
    const double m = largest_cubic_root(p, p * p / 4 - r, -q * q / 8);
    if (!(m > 0)) return 0;
    const double s = std::sqrt(2 * m);
    n += quadratic_roots(-s, p / 2 + m + q / (2 * s), y);
    n += quadratic_roots(s, p / 2 + m - q / (2 * s), y + n);
  }
  for (int i = 0; i < n; ++i) {
    // Newton steps, each kept only when it brings the value closer to 0: near another root a
    // step can jump to it.
    double x = y[i] - A / 4, derivative;
    double f = evaluate(c, x, derivative);
    for (int step = 0; step < 3 && f != 0 && derivative != 0; ++step) {
      const double next = x - f / derivative;
      double next_derivative;
      const double next_f = evaluate(c, next, next_derivative);
      if (!(std::abs(next_f) < std::abs(f))) break;
      x = next, f = next_f, derivative = next_derivative;
    }
    roots[i] = x;
  }
  return n;
}

int solve_p3p(const Eigen::Vector3d points[3], const Eigen::Vector3d rays[3], Pose poses[4]) {
  const double a2 = (points[1] - points[2]).squaredNorm(), b2 = (points[0] - points[2]).squaredNorm(),
               c2 = (points[0] - points[1]).squaredNorm();
  if (!(a2 > 0 && b2 > 0 && c2 > 0)) return 0;
  const double cos_alpha = rays[1].dot(rays[2]), cos_beta = rays[0].dot(rays[2]), cos_gamma = rays[0].dot(rays[1]);
  const RayTriangle triangle{cos_alpha, cos_beta, cos_gamma, a2, b2, c2};
  // Subtracting the triangles (1, 2) and (2, 3) leaves u = N(v) / D(v); putting it into (1, 2),
  // times D^2, gives the quartic b^2 (D^2 + N^2 - 2 cos_gamma N D) - c^2 (1 - 2 cos_beta v + v^2) D^2.
  const double K = (a2 - c2) / b2;
  const Eigen::Vector3d N(K + 1, -2 * K * cos_beta, K - 1);
  const Eigen::Vector2d D(2 * cos_gamma, -2 * cos_alpha);
  const Eigen::Vector3d Q(1, -2 * cos_beta, 1);
  const Eigen::Vector3d DD = multiply(D, D);
  Eigen::Matrix<double, 5, 1> quartic = b2 * multiply(N, N) - c2 * multiply(Q, DD);
  quartic.head<3>() += b2 * DD;
  quartic.head<4>() -= 2 * cos_gamma * b2 * multiply(N, D);
  if (!(std::abs(quartic[4]) > 1e-15 * quartic.cwiseAbs().maxCoeff())) return 0;
  double roots[4];
  const int n = real_quartic_roots(quartic.data(), roots);
  const Eigen::Matrix3d model_frame = triangle_frame(points[0], points[1], points[2]);
  int solutions = 0;
  for (int i = 0; i < n; ++i) {
    const double v = roots[i], d = D[0] + D[1] * v;
    if (!(v > 0) || std::abs(d) < 1e-12) continue;
    const double u = (N[0] + (N[1] + N[2] * v) * v) / d, q = 1 + (Q[1] + v) * v;
    if (!(u > 0) || !(q > 0)) continue;
    const Eigen::Vector3d s = triangle.polish(Eigen::Vector3d(1, u, v) * std::sqrt(b2 / q));
    // A root that polishing could not make exact (two close roots merged) is no solution.
    if (!(s.minCoeff() > 0) || !(triangle.residual(s).cwiseAbs().maxCoeff() < 1e-9 * (a2 + b2 + c2))) continue;
    const Eigen::Vector3d x0 = s[0] * rays[0], x1 = s[1] * rays[1], x2 = s[2] * rays[2];
    Pose& pose = poses[solutions];
    pose.R = triangle_frame(x0, x1, x2) * model_frame.transpose();
    pose.t = (x0 + x1 + x2 - pose.R * (points[0] + points[1] + points[2])) / 3;
    if (pose.R.allFinite() && pose.t.allFinite()) ++solutions;
  }
  return solutions;
}

}  // namespace rag6d
