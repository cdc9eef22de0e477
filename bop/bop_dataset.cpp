#include "bop/bop_dataset.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <stdexcept>

#include "core/input_file.h"

namespace fs = std::filesystem;

namespace rag6d::bop {

std::string six_digits(int id) {
  char buf[16];
  std::snprintf(buf, sizeof(buf), "%06d", id);
  return buf;
}

BopDataset::BopDataset(std::string root) : root_(std::move(root)) {
  while (root_.size() > 1 && root_.back() == '/') root_.pop_back();
  check_input_folder(root_, "the dataset folder");
}

std::string BopDataset::eval_models_dir() const {
  const std::string eval = root_ + "/models_eval";
  return fs::is_directory(eval) ? eval : models_dir();
}

std::string BopDataset::model_path(const std::string& dir, int obj_id) const {
  return dir + "/obj_" + six_digits(obj_id) + ".ply";
}

std::vector<int> BopDataset::scene_ids(const std::string& split) const {
  const std::string dir = split_dir(split);
  check_input_folder(dir, "the split folder");
  std::vector<int> ids;
  for (const auto& entry : fs::directory_iterator(dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && !name.empty() && name.size() <= 9 &&
        name.find_first_not_of("0123456789") == std::string::npos)
      ids.push_back(std::stoi(name));
  }
  std::sort(ids.begin(), ids.end());
  return ids;
}

std::string BopDataset::scene_dir(const std::string& split, int scene_id) const {
  return split_dir(split) + "/" + six_digits(scene_id);
}

std::string BopDataset::rgb_path(const std::string& split, int scene_id, int im_id) const {
  const std::string base = scene_dir(split, scene_id) + "/rgb/" + six_digits(im_id);
  if (!fs::exists(base + ".png") && fs::exists(base + ".jpg")) return base + ".jpg";
  return base + ".png";
}

std::string BopDataset::depth_path(const std::string& split, int scene_id, int im_id) const {
  return scene_dir(split, scene_id) + "/depth/" + six_digits(im_id) + ".png";
}

std::string BopDataset::mask_path(const std::string& split, int scene_id, int im_id, int gt_id,
                                  bool visible_part) const {
  return scene_dir(split, scene_id) + (visible_part ? "/mask_visib/" : "/mask/") + six_digits(im_id) + "_" +
         six_digits(gt_id) + ".png";
}

}  // namespace rag6d::bop
