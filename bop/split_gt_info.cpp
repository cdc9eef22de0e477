#include "bop/split_gt_info.h"

#include <filesystem>
#include <map>

#include "bop/bop_images.h"
#include "bop/bop_scene.h"
#include "bop/gt_info.h"
#include "core/progress_bar.h"
#include "render/mesh_geometry.h"
#include "render/renderer.h"

namespace rag6d {

SplitGtInfoReport compute_split_gt_info(const bop::BopDataset& dataset, const std::string& split, double delta_mm,
                                        bool write_masks) {
  const std::vector<int> scenes = dataset.scene_ids(split);
  std::map<int, bop::SceneGt> gts;
  long total = 0;
  for (int scene : scenes) {
    gts[scene] = bop::read_scene_gt(dataset.scene_file(split, scene, "scene_gt.json"));
    total += static_cast<long>(gts[scene].size());
  }
  Renderer renderer;
  struct Model {
    MeshHandle mesh;
    BoundingSphere sphere;
  };
  std::map<int, Model> models;  // uploaded on first use
  auto model_of = [&](int obj_id) -> const Model& {
    auto it = models.find(obj_id);
    if (it == models.end()) {
      const Mesh mesh = load_mesh(dataset.model_path(dataset.models_dir(), obj_id));
      it = models.emplace(obj_id, Model{renderer.upload(mesh), bounding_sphere(mesh.vertices)}).first;
    }
    return it->second;
  };
  SplitGtInfoReport report;
  ProgressBar progress("gt-info " + split, total, "images");
  for (int scene : scenes) {
    const bop::SceneCamera cameras = bop::read_scene_camera(dataset.scene_file(split, scene, "scene_camera.json"));
    if (write_masks)
      for (const char* sub : {"/mask", "/mask_visib"})
        std::filesystem::create_directories(dataset.scene_dir(split, scene) + sub);
    bop::SceneGtInfo infos;
    for (const auto& [im_id, poses] : gts[scene]) {
      const auto cam = cameras.find(im_id);
      if (cam == cameras.end())
        throw std::runtime_error(dataset.scene_file(split, scene, "scene_camera.json") + ": no entry for image " +
                                 std::to_string(im_id) + " of scene_gt.json");
      const cv::Mat depth = bop::read_depth_mm(dataset.depth_path(split, scene, im_id), cam->second.depth_scale);
      const Intrinsics camera = Intrinsics::from_K(cam->second.K, depth.cols, depth.rows);
      const SceneDepth scene_depth_of_image = scene_depth(depth, camera);
      infos[im_id];
      for (size_t g = 0; g < poses.size(); ++g) {
        const Model& model = model_of(poses[g].obj_id);
        const GtInstance gt = gt_instance(render_silhouette(renderer, model.mesh, model.sphere, poses[g].pose, camera),
                                          scene_depth_of_image, camera, delta_mm);
        infos[im_id].push_back(gt.info);
        if (write_masks) {
          bop::write_mask(dataset.mask_path(split, scene, im_id, static_cast<int>(g), false), gt.mask);
          bop::write_mask(dataset.mask_path(split, scene, im_id, static_cast<int>(g), true), gt.mask_visib);
        }
        ++report.instances;
      }
      ++report.images;
      progress.advance();
    }
    bop::write_scene_gt_info(dataset.scene_file(split, scene, "scene_gt_info.json"), infos);
    ++report.scenes;
  }
  return report;
}

}  // namespace rag6d
