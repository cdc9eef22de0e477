#pragma once
// Point-based pose errors of the BOP benchmark (bop_toolkit_lib/pose_error.py) and the LINEMOD
// metrics. Model points are the columns of a 3xN matrix in model coordinates (mm); poses map model to
// camera coordinates (render/camera.h). Errors are in mm (MSSD, ADD, ADD-S) or pixels (MSPD) and are
// not normalised here: the BOP19 scoring divides MSSD by the object diameter and scales MSPD by
// 640 / image width (see bop/evaluation.h).
#include <Eigen/Core>
#include <vector>

#include "render/camera.h"

namespace rag6d {

// Maximum Symmetry-aware Surface Distance: min over the symmetry transformations S of the largest
// distance between a model point under `est` and under gt * S.
double mssd(const Pose& est, const Pose& gt, const Eigen::Matrix3Xd& points, const std::vector<Pose>& symmetries);

// Maximum Symmetry-aware Projection Distance: as MSSD with the distance between the points'
// projections by K (pixels).
double mspd(const Pose& est, const Pose& gt, const Eigen::Matrix3d& K, const Eigen::Matrix3Xd& points,
            const std::vector<Pose>& symmetries);

// ADD (Hinterstoisser et al.): mean distance between corresponding model points under the two poses.
double add(const Pose& est, const Pose& gt, const Eigen::Matrix3Xd& points);

// ADD-S (ADI): mean distance from each model point under `gt` to the nearest model point under `est`.
double adds(const Pose& est, const Pose& gt, const Eigen::Matrix3Xd& points);

// Model points under a pose: R * points + t.
Eigen::Matrix3Xd transform_points(const Pose& pose, const Eigen::Matrix3Xd& points);

}  // namespace rag6d
