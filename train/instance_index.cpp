#include "train/instance_index.h"

#include <algorithm>
#include <map>
#include <random>
#include <sstream>
#include <stdexcept>

#include "bop/bop_scene.h"
#include "core/random.h"

namespace rag6d {

namespace {

constexpr uint64_t kValidationStream = 1;  // derive_seed stream of the held-out image draw

// A visible box that is empty or does not overlap the image cannot give a crop.
bool empty_or_outside(const bop::GtInfo& info, const std::optional<std::array<int, 2>>& image_size) {
  const auto& [x, y, w, h] = info.bbox_visib;
  if (info.px_count_visib <= 0 || x < 0 || y < 0 || w < 0 || h < 0) return true;
  return image_size && (x >= (*image_size)[0] || y >= (*image_size)[1]);
}

// Counts the instance under its first failing reason; true when it is kept.
bool keep(const bop::GtPose& gt, const bop::GtInfo& info, const InstanceFilter& f, SkipCounts& skipped) {
  if (!f.selected_objects.empty() && !f.selected_objects.count(gt.obj_id)) return ++skipped.not_selected, false;
  if (!f.known_objects.count(gt.obj_id)) return ++skipped.unknown_object, false;
  if (empty_or_outside(info, f.image_size)) return ++skipped.empty_mask, false;
  if (info.visib_fract < f.min_visib_fract) return ++skipped.low_visibility, false;
  if (info.px_count_visib < f.min_px_count_visib) return ++skipped.too_few_pixels, false;
  return true;
}

}  // namespace

InstanceIndex build_instance_index(const bop::BopDataset& dataset, const std::string& split,
                                   const InstanceFilter& filter) {
  InstanceIndex index;
  for (int scene_id : dataset.scene_ids(split)) {
    const std::string gt_path = dataset.scene_file(split, scene_id, "scene_gt.json");
    const std::string info_path = dataset.scene_file(split, scene_id, "scene_gt_info.json");
    const std::string camera_path = dataset.scene_file(split, scene_id, "scene_camera.json");
    const bop::SceneGt gt = bop::read_scene_gt(gt_path);
    const bop::SceneGtInfo info = bop::read_scene_gt_info(info_path);
    const bop::SceneCamera camera = bop::read_scene_camera(camera_path);
    for (const auto& [im_id, poses] : gt) {
      const auto info_it = info.find(im_id);
      if (info_it == info.end() || info_it->second.size() != poses.size())
        throw std::runtime_error(info_path + ": image " + std::to_string(im_id) + " needs " +
                                 std::to_string(poses.size()) + " entries, as in " + gt_path);
      const auto camera_it = camera.find(im_id);
      if (camera_it == camera.end())
        throw std::runtime_error(camera_path + ": no entry for image " + std::to_string(im_id));
      bool any = false;
      for (size_t gt_id = 0; gt_id < poses.size(); ++gt_id) {
        const bop::GtInfo& gi = info_it->second[gt_id];
        if (!keep(poses[gt_id], gi, filter, index.skipped)) continue;
        index.instances.push_back({scene_id, im_id, static_cast<int>(gt_id), poses[gt_id].obj_id, poses[gt_id].pose,
                                   camera_it->second.K, gi.bbox_visib});
        any = true;
      }
      index.images += any;
    }
  }
  return index;
}

std::string describe(const InstanceIndex& index) {
  const SkipCounts& s = index.skipped;
  std::ostringstream out;
  out << index.instances.size() << " instances in " << index.images << " images; skipped " << s.total() << ": "
      << s.not_selected << " other objects, " << s.unknown_object << " objects without a model, " << s.empty_mask
      << " empty or out-of-frame masks, " << s.low_visibility << " below min_visib_fract, " << s.too_few_pixels
      << " below min_px_count_visib";
  return out.str();
}

InstanceSplit split_validation_images(const std::vector<TrainingInstance>& instances, int validation_images,
                                      uint64_t seed) {
  std::vector<std::pair<int, int>> images;  // (scene, image), in index order
  for (const TrainingInstance& i : instances)
    if (images.empty() || images.back() != std::make_pair(i.scene_id, i.im_id))
      images.emplace_back(i.scene_id, i.im_id);
  std::sort(images.begin(), images.end());
  images.erase(std::unique(images.begin(), images.end()), images.end());
  if (validation_images < 0 || validation_images >= static_cast<int>(images.size()))
    throw std::invalid_argument("validation_images is " + std::to_string(validation_images) + " but the split has " +
                                std::to_string(images.size()) +
                                " training images: at least one must stay for training");
  std::mt19937_64 rng(derive_seed(seed, {kValidationStream}));
  std::shuffle(images.begin(), images.end(), rng);
  const std::set<std::pair<int, int>> held_out(images.begin(), images.begin() + validation_images);
  InstanceSplit split;
  for (const TrainingInstance& i : instances)
    (held_out.count({i.scene_id, i.im_id}) ? split.validation : split.train).push_back(i);
  return split;
}

}  // namespace rag6d
