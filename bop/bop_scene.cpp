#include "bop/bop_scene.h"

#include "bop/json_file.h"

namespace rag6d::bop {

namespace {

Eigen::Vector3d vector3(const std::vector<double>& v) { return {v[0], v[1], v[2]}; }

// Calls read(entry) for every "im_id": entry of a scene file, keyed by image id.
template <typename T, typename Read>
std::map<int, T> read_by_image(const std::string& path, Read read) {
  const nlohmann::json root = read_json_file(path);
  const JsonAt j(root, path);
  j.expect_object();
  std::map<int, T> out;
  for (const auto& item : root.items()) out[JsonAt::key_to_int(item.key(), path)] = read(j.at(item.key()));
  return out;
}

template <typename T, typename ToJson>
void write_by_image(const std::string& path, const std::map<int, T>& scene, ToJson to_json) {
  std::vector<std::pair<int, nlohmann::json>> entries;
  for (const auto& [im_id, value] : scene) entries.emplace_back(im_id, to_json(value));
  write_text_file_atomic(path, format_bop_json_by_id(entries));
}

template <typename T, typename ReadOne>
std::vector<T> read_list(const JsonAt& j, ReadOne read_one) {
  j.expect_array();
  std::vector<T> out;
  for (size_t i = 0; i < j.size(); ++i) out.push_back(read_one(j.at(i)));
  return out;
}

std::array<int, 4> read_bbox(const JsonAt& j) {
  const std::vector<int> v = j.as_ints(4);
  return {v[0], v[1], v[2], v[3]};
}

}  // namespace

Eigen::Matrix3d rotation_from_row_major(const std::vector<double>& v) {
  Eigen::Matrix3d R;
  R << v[0], v[1], v[2], v[3], v[4], v[5], v[6], v[7], v[8];
  return R;
}

std::vector<double> rotation_to_row_major(const Eigen::Matrix3d& R) {
  return {R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)};
}

SceneCamera read_scene_camera(const std::string& path) {
  return read_by_image<ImageCamera>(path, [](const JsonAt& j) {
    ImageCamera cam;
    cam.K = rotation_from_row_major(j.at("cam_K").as_doubles(9));
    if (j.has("depth_scale")) cam.depth_scale = j.at("depth_scale").as_double();
    if (j.has("cam_R_w2c") || j.has("cam_t_w2c"))
      cam.world_to_camera =
          Pose{rotation_from_row_major(j.at("cam_R_w2c").as_doubles(9)), vector3(j.at("cam_t_w2c").as_doubles(3))};
    return cam;
  });
}

SceneGt read_scene_gt(const std::string& path) {
  return read_by_image<std::vector<GtPose>>(path, [](const JsonAt& list) {
    return read_list<GtPose>(list, [](const JsonAt& j) {
      GtPose gt;
      gt.obj_id = j.at("obj_id").as_int();
      gt.pose.R = rotation_from_row_major(j.at("cam_R_m2c").as_doubles(9));
      gt.pose.t = vector3(j.at("cam_t_m2c").as_doubles(3));
      return gt;
    });
  });
}

SceneGtInfo read_scene_gt_info(const std::string& path) {
  return read_by_image<std::vector<GtInfo>>(path, [](const JsonAt& list) {
    return read_list<GtInfo>(list, [](const JsonAt& j) {
      GtInfo info;
      info.bbox_obj = read_bbox(j.at("bbox_obj"));
      info.bbox_visib = read_bbox(j.at("bbox_visib"));
      info.px_count_all = j.at("px_count_all").as_int();
      info.px_count_valid = j.at("px_count_valid").as_int();
      info.px_count_visib = j.at("px_count_visib").as_int();
      info.visib_fract = j.at("visib_fract").as_double();
      return info;
    });
  });
}

void write_scene_camera(const std::string& path, const SceneCamera& scene) {
  write_by_image(path, scene, [](const ImageCamera& cam) {
    nlohmann::json j = {{"cam_K", rotation_to_row_major(cam.K)}, {"depth_scale", cam.depth_scale}};
    if (cam.world_to_camera) {
      j["cam_R_w2c"] = rotation_to_row_major(cam.world_to_camera->R);
      j["cam_t_w2c"] = {cam.world_to_camera->t.x(), cam.world_to_camera->t.y(), cam.world_to_camera->t.z()};
    }
    return j;
  });
}

void write_scene_gt(const std::string& path, const SceneGt& scene) {
  write_by_image(path, scene, [](const std::vector<GtPose>& gts) {
    nlohmann::json list = nlohmann::json::array();
    for (const GtPose& gt : gts)
      list.push_back({{"cam_R_m2c", rotation_to_row_major(gt.pose.R)},
                      {"cam_t_m2c", {gt.pose.t.x(), gt.pose.t.y(), gt.pose.t.z()}},
                      {"obj_id", gt.obj_id}});
    return list;
  });
}

void write_scene_gt_info(const std::string& path, const SceneGtInfo& scene) {
  write_by_image(path, scene, [](const std::vector<GtInfo>& infos) {
    nlohmann::json list = nlohmann::json::array();
    for (const GtInfo& i : infos)
      list.push_back({{"bbox_obj", i.bbox_obj},
                      {"bbox_visib", i.bbox_visib},
                      {"px_count_all", i.px_count_all},
                      {"px_count_valid", i.px_count_valid},
                      {"px_count_visib", i.px_count_visib},
                      {"visib_fract", i.visib_fract}});
    return list;
  });
}

}  // namespace rag6d::bop
