#pragma once
// models_info.json of a BOP dataset: per object the diameter, the bounding box and the symmetries.
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "pose/symmetry.h"

namespace rag6d::bop {

struct ModelInfo {
  double diameter = 0;                             // largest distance between two vertices (mm)
  Eigen::Vector3d min = Eigen::Vector3d::Zero();   // min_x, min_y, min_z
  Eigen::Vector3d size = Eigen::Vector3d::Zero();  // size_x, size_y, size_z
  ObjectSymmetries symmetries;                     // symmetries_discrete / symmetries_continuous
};

using ModelsInfo = std::map<int, ModelInfo>;  // by obj_id

// Reads models_info.json. "symmetries_discrete" entries are 4x4 row-major matrices with the
// translation in mm; "symmetries_continuous" entries are {"axis": [3], "offset": [3]}.
ModelsInfo read_models_info(const std::string& path);
void write_models_info(const std::string& path, const ModelsInfo& info);

// Diameter and bounding box computed from the model's vertices as the BOP toolkit does
// (scripts/calc_model_info.py: exact largest pairwise vertex distance); symmetries are left empty.
ModelInfo compute_model_info(const std::vector<Eigen::Vector3f>& vertices);

// models_info for every obj_*.ply of a models folder, keeping the symmetries (and nothing else) of
// `known` for objects it lists: the BOP toolkit annotates symmetries by hand, they cannot be computed.
ModelsInfo compute_models_info(const std::string& models_dir, const ModelsInfo& known = {});

}  // namespace rag6d::bop
