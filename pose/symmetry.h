#pragma once
// Object symmetries as BOP states them (models_info.json) and the finite set of symmetry
// transformations the symmetry-aware errors (MSSD, MSPD) minimise over.
#include <vector>

#include "render/camera.h"

namespace rag6d {

// A continuous rotational symmetry: any rotation about `axis` through the point `offset` (model
// frame, mm) maps the model onto itself.
struct ContinuousSymmetry {
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();
  Eigen::Vector3d offset = Eigen::Vector3d::Zero();
};

struct ObjectSymmetries {
  std::vector<Pose> discrete;  // each maps the model onto itself (R, t in mm); identity not included
  std::vector<ContinuousSymmetry> continuous;
};

// The transformations S such that the model under R*S, R*t_S + t looks the same as under (R, t), as
// the BOP toolkit builds them (misc.get_symmetry_transformations): the identity followed by the
// discrete symmetries; each continuous symmetry is sampled at n = ceil(pi / max_sym_disc_step)
// angles 2*pi*i/n, i = 0..n-1 (so a vertex on the far side of the model moves at most
// max_sym_disc_step * diameter between samples), and every discrete transformation is composed with
// every continuous sample (cont * disc). Without continuous symmetries the result is
// 1 + discrete.size() transformations; with them (1 + discrete.size()) * n * continuous.size().
std::vector<Pose> symmetry_transformations(const ObjectSymmetries& symmetries, double max_sym_disc_step = 0.01);

// Rotation by `angle` (radians) about `axis` (normalised here), computed as the toolkit's
// transform.rotation_matrix does (cos I + (1 - cos) a a^T + sin [a]x).
Eigen::Matrix3d axis_angle_rotation(double angle, const Eigen::Vector3d& axis);

}  // namespace rag6d
