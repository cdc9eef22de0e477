#pragma once
// The perspective-three-point problem in closed form (Grunert's formulation): the poses that put
// three model points on three viewing rays. With u = s2 / s1 and v = s3 / s1 for the unknown
// distances s_i along the rays, the law of cosines in the three triangles camera-P_i-P_j gives
// u as a rational function of v and a quartic in v; each positive real root is one pose.
// Called once per hypothesis (10000 per object): no heap memory, no OpenCV arrays.
#include <Eigen/Core>

#include "render/camera.h"

namespace rag6d {

// The real roots of c[4] x^4 + c[3] x^3 + c[2] x^2 + c[1] x + c[0] (c[4] != 0), each polished by
// Newton steps, in no particular order; returns how many (0-4) were written to `roots`.
int real_quartic_roots(const double c[5], double roots[4]);

// `points` are model points, `rays` their unit viewing directions in the camera frame. Writes up
// to four poses (x_cam = R x + t, every point in front of the camera) and returns their number;
// 0 for a degenerate triangle (collinear or coincident points or rays).
int solve_p3p(const Eigen::Vector3d points[3], const Eigen::Vector3d rays[3], Pose poses[4]);

}  // namespace rag6d
