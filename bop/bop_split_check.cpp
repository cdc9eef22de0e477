#include "bop/bop_split_check.h"

#include <opencv2/imgcodecs.hpp>

#include <filesystem>
#include <set>

#include "bop/bop_scene.h"

namespace rag6d::bop {

namespace {

namespace fs = std::filesystem;

template <typename Map>
std::set<int> image_ids(const Map& by_image) {
  std::set<int> ids;
  for (const auto& entry : by_image) ids.insert(entry.first);
  return ids;
}

// Checks that the file exists and decodes to an image of `size` (any size when `size` is empty);
// returns the decoded size, empty when it does not decode.
cv::Size check_image(const std::string& path, cv::Size size, std::vector<std::string>& problems) {
  if (!fs::is_regular_file(path)) {
    problems.push_back(path + ": missing");
    return {};
  }
  const cv::Mat image = cv::imread(path, cv::IMREAD_UNCHANGED);
  if (image.empty())
    problems.push_back(path + ": does not decode as an image");
  else if (!size.empty() && image.size() != size)
    problems.push_back(path + ": " + std::to_string(image.cols) + "x" + std::to_string(image.rows) +
                       " pixels, the rgb image has " + std::to_string(size.width) + "x" + std::to_string(size.height));
  return image.size();
}

void check_scene(const BopDataset& dataset, const std::string& split, int scene_id, SplitCheck& check) {
  auto file = [&](const char* name) { return dataset.scene_file(split, scene_id, name); };
  SceneCamera cameras;
  SceneGt gts;
  SceneGtInfo infos;
  try {
    cameras = read_scene_camera(file("scene_camera.json"));
    gts = read_scene_gt(file("scene_gt.json"));
    infos = read_scene_gt_info(file("scene_gt_info.json"));
  } catch (const std::exception& e) {
    check.problems.push_back(e.what());
    return;
  }
  if (image_ids(cameras) != image_ids(gts) || image_ids(gts) != image_ids(infos)) {
    check.problems.push_back(dataset.scene_dir(split, scene_id) +
                             ": scene_camera.json, scene_gt.json and scene_gt_info.json list different images");
    return;
  }
  const std::string dir = dataset.scene_dir(split, scene_id);
  const bool depth = fs::is_directory(dir + "/depth");
  const bool masks[2] = {fs::is_directory(dir + "/mask"), fs::is_directory(dir + "/mask_visib")};
  for (const auto& [im_id, poses] : gts) {
    ++check.images;
    check.instances += static_cast<int>(poses.size());
    if (infos.at(im_id).size() != poses.size())
      check.problems.push_back(file("scene_gt_info.json") + ": image " + std::to_string(im_id) + " has " +
                               std::to_string(infos.at(im_id).size()) + " entries for " + std::to_string(poses.size()) +
                               " GT instances");
    const cv::Size size = check_image(dataset.rgb_path(split, scene_id, im_id), {}, check.problems);
    if (depth) check_image(dataset.depth_path(split, scene_id, im_id), size, check.problems);
    for (int visible = 0; visible < 2; ++visible)
      if (masks[visible])
        for (size_t g = 0; g < poses.size(); ++g)
          check_image(dataset.mask_path(split, scene_id, im_id, static_cast<int>(g), visible == 1), size,
                      check.problems);
  }
}

}  // namespace

SplitCheck check_split(const BopDataset& dataset, const std::string& split) {
  SplitCheck check;
  for (int scene_id : dataset.scene_ids(split)) {
    ++check.scenes;
    check_scene(dataset, split, scene_id, check);
  }
  return check;
}

}  // namespace rag6d::bop
