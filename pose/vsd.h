#pragma once
// Visible Surface Discrepancy (Hodan et al., ECCVW'16 / BOP'18) with the step cost and the BOP19
// visibility rule, as bop_toolkit_lib/pose_error.py (vsd) and visibility.py compute it.
//
// Depth images are single-channel (any numeric type, converted to float32 like the toolkit) in mm
// with 0 where there is no measurement or no object; all three must have the same size. Rendered
// depths come either as images or from a callback, so this file needs no renderer.
#include <functional>
#include <opencv2/core.hpp>
#include <vector>

#include "render/camera.h"

namespace rag6d {

// One VSD error per misalignment tolerance tau. All comparisons are on distance images (distance
// from the camera centre, not depth), as in the toolkit. Pixel distances |dist_gt - dist_est| are
// divided by `diameter` when it is > 0, so taus are then fractions of the diameter. delta is the
// visibility tolerance (mm, 15 for BOP real data). Visibility (BOP19): see visibility_mask(); the
// estimate is also visible wherever the GT is visible and the estimate is rendered.
// Error per tau = (#pixels of the union with distance >= tau + #union - #intersection) / #union,
// and 1 for every tau when the union is empty.
std::vector<double> vsd(const cv::Mat& depth_est, const cv::Mat& depth_gt, const cv::Mat& depth_test,
                        const Intrinsics& intrinsics, double delta, const std::vector<double>& taus, double diameter);

// Renders the object's depth (mm, 0 = background) at a pose, at the test image's size and intrinsics.
using DepthRenderer = std::function<cv::Mat(const Pose& pose)>;

// The full BOP procedure for one estimate and one GT pose: error 1 for every tau when the
// projections of the two bounding spheres cannot overlap (no rendering then), otherwise renders
// both poses and calls vsd() above.
std::vector<double> vsd(const Pose& est, const Pose& gt, const cv::Mat& depth_test, const Intrinsics& intrinsics,
                        double delta, const std::vector<double>& taus, double diameter,
                        const DepthRenderer& render_depth);

// Whether the image projections of two spheres of `radius` centred at c1 and c2 (camera frame) may
// overlap, with the toolkit's approximation (misc.overlapping_sphere_projections).
bool sphere_projections_overlap(double radius, const Eigen::Vector3d& c1, const Eigen::Vector3d& c2);

// The visible part (CV_8U, 255) of a rendered object in a scene (BOP19 rule, visibility.py): where
// the object is rendered and its distance is at most delta beyond the scene's, or the scene has no
// depth there. Both depths in mm, same size.
cv::Mat visibility_mask(const cv::Mat& depth_model, const cv::Mat& depth_test, const Intrinsics& intrinsics,
                        double delta);

// Depth image -> distance from the camera centre per pixel (CV_64F), 0 where the depth is 0.
cv::Mat depth_to_distance(const cv::Mat& depth, const Intrinsics& intrinsics);

}  // namespace rag6d
