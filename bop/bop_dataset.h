#pragma once
// The folder layout of a BOP dataset (docs/bop_datasets_format.md of the BOP toolkit):
//   models/obj_{obj_id:06d}.ply, models/models_info.json, models_eval/ (the same for evaluation),
//   camera.json, test_targets_bop19.json, and per split {split}/{scene_id:06d}/ with
//   scene_camera.json, scene_gt.json, scene_gt_info.json, rgb/ (png or jpg), depth/,
//   mask/ and mask_visib/ ({im_id:06d}_{gt_id:06d}.png).
#include <string>
#include <vector>

namespace rag6d::bop {

class BopDataset {
 public:
  // Throws when `root` is not a folder.
  explicit BopDataset(std::string root);

  const std::string& root() const { return root_; }
  // models_eval/ when it exists (the toolkit evaluates on those meshes), otherwise models/.
  std::string eval_models_dir() const;
  std::string models_dir() const { return root_ + "/models"; }
  std::string model_path(const std::string& models_dir, int obj_id) const;
  std::string camera_path() const { return root_ + "/camera.json"; }
  std::string targets_path(const std::string& filename = "test_targets_bop19.json") const {
    return root_ + "/" + filename;
  }

  std::string split_dir(const std::string& split) const { return root_ + "/" + split; }
  // The numeric scene folders of a split, ascending; throws when the split folder is missing.
  std::vector<int> scene_ids(const std::string& split) const;
  std::string scene_dir(const std::string& split, int scene_id) const;
  std::string scene_file(const std::string& split, int scene_id, const std::string& name) const {
    return scene_dir(split, scene_id) + "/" + name;
  }
  // rgb/{im_id:06d}.png, or .jpg when only that exists.
  std::string rgb_path(const std::string& split, int scene_id, int im_id) const;
  std::string depth_path(const std::string& split, int scene_id, int im_id) const;
  std::string mask_path(const std::string& split, int scene_id, int im_id, int gt_id, bool visible_part) const;

 private:
  std::string root_;
};

// "%06d"
std::string six_digits(int id);

}  // namespace rag6d::bop
