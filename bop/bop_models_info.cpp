#include "bop/bop_models_info.h"

#include <filesystem>
#include <stdexcept>

#include "bop/json_file.h"
#include "core/input_file.h"
#include "render/mesh.h"
#include "render/mesh_geometry.h"

namespace rag6d::bop {

namespace {

Pose read_discrete_symmetry(const JsonAt& j) {
  const std::vector<double> m = j.as_doubles(16);
  Pose p;
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) p.R(r, c) = m[4 * r + c];
    p.t(r) = m[4 * r + 3];
  }
  if (m[12] != 0 || m[13] != 0 || m[14] != 0 || m[15] != 1)
    j.fail("a rigid 4x4 row-major transformation with last row 0 0 0 1");
  return p;
}

ContinuousSymmetry read_continuous_symmetry(const JsonAt& j) {
  ContinuousSymmetry s;
  const std::vector<double> axis = j.at("axis").as_doubles(3), offset = j.at("offset").as_doubles(3);
  s.axis = Eigen::Vector3d(axis[0], axis[1], axis[2]);
  s.offset = Eigen::Vector3d(offset[0], offset[1], offset[2]);
  if (s.axis.norm() == 0) j.at("axis").fail("a non-zero axis");
  return s;
}

ModelInfo read_model_info(const JsonAt& j) {
  ModelInfo info;
  info.diameter = j.at("diameter").as_double();
  if (!(info.diameter > 0)) j.at("diameter").fail("a positive diameter");
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    // The bounding box is informative only; datasets without it are still usable for evaluation.
    if (j.has(std::string("min_") + axes[a])) info.min(a) = j.at(std::string("min_") + axes[a]).as_double();
    if (j.has(std::string("size_") + axes[a])) info.size(a) = j.at(std::string("size_") + axes[a]).as_double();
  }
  if (j.has("symmetries_discrete")) {
    const JsonAt list = j.at("symmetries_discrete");
    list.expect_array();
    for (size_t i = 0; i < list.size(); ++i) info.symmetries.discrete.push_back(read_discrete_symmetry(list.at(i)));
  }
  if (j.has("symmetries_continuous")) {
    const JsonAt list = j.at("symmetries_continuous");
    list.expect_array();
    for (size_t i = 0; i < list.size(); ++i) info.symmetries.continuous.push_back(read_continuous_symmetry(list.at(i)));
  }
  return info;
}

nlohmann::json model_info_json(const ModelInfo& info) {
  nlohmann::json j;
  j["diameter"] = info.diameter;
  const char* axes[3] = {"x", "y", "z"};
  for (int a = 0; a < 3; ++a) {
    j[std::string("min_") + axes[a]] = info.min(a);
    j[std::string("size_") + axes[a]] = info.size(a);
  }
  if (!info.symmetries.discrete.empty()) {
    nlohmann::json list = nlohmann::json::array();
    for (const Pose& p : info.symmetries.discrete) {
      std::vector<double> m;
      for (int r = 0; r < 3; ++r) {
        for (int c = 0; c < 3; ++c) m.push_back(p.R(r, c));
        m.push_back(p.t(r));
      }
      m.insert(m.end(), {0.0, 0.0, 0.0, 1.0});
      list.push_back(m);
    }
    j["symmetries_discrete"] = list;
  }
  if (!info.symmetries.continuous.empty()) {
    nlohmann::json list = nlohmann::json::array();
    for (const ContinuousSymmetry& s : info.symmetries.continuous)
      list.push_back(
          {{"axis", {s.axis.x(), s.axis.y(), s.axis.z()}}, {"offset", {s.offset.x(), s.offset.y(), s.offset.z()}}});
    j["symmetries_continuous"] = list;
  }
  return j;
}

}  // namespace

ModelsInfo read_models_info(const std::string& path) {
  const nlohmann::json root = read_json_file(path);
  const JsonAt j(root, path);
  j.expect_object();
  ModelsInfo out;
  for (const auto& item : root.items()) out[JsonAt::key_to_int(item.key(), path)] = read_model_info(j.at(item.key()));
  return out;
}

void write_models_info(const std::string& path, const ModelsInfo& info) {
  std::vector<std::pair<int, nlohmann::json>> entries;
  for (const auto& [obj_id, m] : info) entries.emplace_back(obj_id, model_info_json(m));
  write_text_file_atomic(path, format_bop_json_by_id(entries));
}

ModelInfo compute_model_info(const std::vector<Eigen::Vector3f>& vertices) {
  if (vertices.empty()) throw std::invalid_argument("compute_model_info: the model has no vertices");
  const BoundingBox box = bounding_box(vertices);
  ModelInfo info;
  info.min = box.min;
  info.size = box.size();
  info.diameter = diameter(vertices);
  return info;
}

ModelsInfo compute_models_info(const std::string& models_dir, const ModelsInfo& known) {
  namespace fs = std::filesystem;
  check_input_folder(models_dir, "the models folder");
  ModelsInfo out;
  for (const auto& entry : fs::directory_iterator(models_dir)) {
    const std::string name = entry.path().filename().string();
    // obj_000001.ply -> 1
    if (name.size() != 14 || name.rfind("obj_", 0) != 0 || entry.path().extension() != ".ply") continue;
    const std::string digits = name.substr(4, 6);
    if (digits.find_first_not_of("0123456789") != std::string::npos) continue;
    const int obj_id = std::stoi(digits);
    ModelInfo info = compute_model_info(load_mesh(entry.path().string()).vertices);
    const auto it = known.find(obj_id);
    if (it != known.end()) info.symmetries = it->second.symmetries;
    out[obj_id] = info;
  }
  if (out.empty()) throw std::runtime_error(models_dir + ": no obj_XXXXXX.ply models found");
  return out;
}

}  // namespace rag6d::bop
