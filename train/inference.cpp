#include "train/inference.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <set>

#include <opencv2/imgproc.hpp>

#include "bop/bop_dataset.h"
#include "bop/bop_detections.h"
#include "bop/bop_images.h"
#include "bop/bop_models_info.h"
#include "bop/bop_results.h"
#include "bop/bop_scene.h"
#include "bop/bop_targets.h"
#include "core/atomic_file.h"
#include "core/autograd.h"
#include "core/progress_bar.h"
#include "nn/batchnorm_folding.h"
#include "pose/depth_refinement.h"
#include "pose/estimate_pose.h"
#include "render/mesh_geometry.h"
#include "render/pose_overlay.h"
#include "train/checkpoint.h"
#include "train/crop.h"
#include "train/inference_crop.h"
#include "train/input_normalization.h"
#include "train/knowledge_bases.h"
#include "train/object_models.h"
#include "train/pose_queries.h"
#include "train/run_model.h"

namespace rag6d {

namespace {

using Clock = std::chrono::steady_clock;

// Writes an overlay of the estimates (green) and, when known, the GT poses (blue) of one image into
// `dir`; returns the file name.
std::string write_overlay(const std::string& dir, int scene_id, int im_id, const cv::Mat& bgr, const Intrinsics& K,
                          Renderer& renderer, const std::map<int, MeshHandle>& meshes,
                          const std::vector<bop::PoseEstimate>& estimates, const std::vector<bop::GtPose>& gt) {
  cv::Mat image = bgr.clone();
  std::vector<RenderInstance> truth, found;
  for (const auto& g : gt)
    if (meshes.count(g.obj_id)) truth.push_back({meshes.at(g.obj_id), g.pose, g.obj_id});
  for (const auto& e : estimates) found.push_back({meshes.at(e.obj_id), e.pose, e.obj_id});
  draw_estimates_over_truth(image, renderer, K, truth, found);
  char name[64];
  std::snprintf(name, sizeof(name), "%06d_%06d.png", scene_id, im_id);
  bop::write_rgb((std::filesystem::path(dir) / name).string(), image);
  return name;
}

struct Box {
  CropBox box;
  double score = 1;
};

// What one target box needs besides the image.
struct InstanceContext {
  Rag6dModel& model;
  const std::map<int, ObjectKeys>& keys;
  const PoseEstimationConfig& pose;
  const RunConfig& config;
  Renderer* renderer;  // for the depth step; null without it
  const std::map<int, MeshHandle>& meshes;
};

struct InstancePose {
  PoseEstimate estimate;
  Pose in_image;             // estimate.pose in the image camera (after the depth step when it ran)
  std::string depth_reason;  // why the depth step did not run, when it was asked for
};

// The sigmoid of the mask logits at the crop's size: the depth step's pixel weights.
cv::Mat mask_probability(const cv::Mat& logits, int size) {
  cv::Mat p;
  cv::exp(-logits, p);
  p = 1.0 / (1.0 + p);
  if (p.rows != size) cv::resize(p, p, cv::Size(size, size), 0, 0, cv::INTER_LINEAR);
  return p;
}

// The network and the pose module on one box: its crop, or with the rotation ensemble four crops
// rotated by 0, 90, 180 and 270 degrees about the optical axis, keeping the best-scoring pose;
// then, with a depth image, the depth step along the viewing ray and ICP.
InstancePose estimate_in_box(const InstanceContext& ctx, const cv::Mat& bgr, const cv::Mat& depth, const Intrinsics& K,
                             const CropBox& box, int obj_id) {
  const InferConfig& infer = ctx.config.infer;
  const int rotations = infer.rotation_ensemble ? 4 : 1;
  InstancePose best;
  InferenceCrop best_crop;
  cv::Mat best_mask_logits;
  for (int r = 0; r < rotations; ++r) {
    InferenceCrop crop = inference_crop(bgr, K, box, ctx.config.dataset.crop_scale, ctx.config.model.crop,
                                        ctx.config.model.input_normalization, r * M_PI / 2);
    NetworkOutput out;
    {
      NoGradGuard no_grad;
      out = ctx.model.forward(crop.image, {obj_id});
    }
    const QueryImage query = query_image(out);
    PoseEstimate e = estimate_pose(query, ctx.keys.at(obj_id), crop.camera.intrinsics, ctx.pose);
    if (r == 0 || (e.found && (!best.estimate.found || e.score > best.estimate.score))) {
      best.estimate = std::move(e);
      best_crop = std::move(crop);
      best_mask_logits = query.mask_logits;
    }
  }
  if (!best.estimate.found) return best;
  Pose pose = best.estimate.pose;
  if (infer.depth) {
    const MeshHandle mesh = ctx.meshes.at(obj_id);
    const Intrinsics& camera = best_crop.camera.intrinsics;
    RenderOptions options;
    options.rgb = options.labels = false;
    const DepthRenderer render = [&](const Pose& p) { return ctx.renderer->render(camera, mesh, p, options).depth; };
    DepthRefinementConfig refinement;
    refinement.icp = infer.icp;
    const DepthRefinementResult d =
        refine_with_depth(pose, warp_to_crop(depth, best_crop.camera, cv::INTER_NEAREST),
                          mask_probability(best_mask_logits, camera.width), camera, render, refinement);
    if (d.refined)
      pose = d.after;
    else
      best.depth_reason = d.reason;
  }
  best.in_image = best_crop.camera.to_image(pose);
  return best;
}

}  // namespace

PoseEstimationConfig pose_config(const InferConfig& c) {
  PoseEstimationConfig p;
  p.hypotheses.count = c.hypotheses;
  p.hypotheses.max_kept = c.scored;
  p.hypotheses.alpha = c.alpha;
  p.down_sample = c.downsample;
  p.refine = c.refine;
  return p;
}

InferenceReport run_inference(const LoadedConfig& c, const InferenceOptions& o) {
  const auto start = Clock::now();
  // The given files are read, and the output checked, before the network is built: bad input fails at once.
  check_input_normalization(read_checkpoint_info(o.checkpoint).config_json, c.config.model, o.checkpoint);
  check_output_file(o.out);
  // The overlays appear next to the CSV only when the run completes: a failed run leaves neither.
  const std::string overlay_dir =
      (std::filesystem::path(o.out).parent_path() / (std::filesystem::path(o.out).stem().string() + "_overlays"))
          .string();
  std::optional<FolderWriter> overlays;
  if (o.overlays > 0) overlays.emplace(overlay_dir);
  const bop::BopDataset dataset(c.resolve(c.config.dataset.root));
  const std::vector<bop::TestTarget> targets =
      bop::read_targets(o.targets.empty() ? dataset.targets_path() : o.targets);
  std::map<std::pair<int, int>, std::vector<bop::Detection>> detections;
  if (!o.detections.empty())
    for (const auto& d : bop::read_detections(o.detections)) detections[{d.scene_id, d.image_id}].push_back(d);

  RunModel run = build_run_model(c);
  Rag6dModel& model = *run.model;
  load_checkpoint(o.checkpoint, model, nullptr);
  model.eval();
  nn::fold_batchnorm(model);

  const std::vector<int> ids = run_object_ids(c);
  const std::map<int, ObjectModel> objects = load_object_models(run_models_dir(c), ids);
  const bop::ModelsInfo info = bop::read_models_info(run_models_dir(c) + "/models_info.json");
  std::map<int, ObjectKeys> keys;
  for (int id : ids)
    keys[id] = object_keys(model, id, objects.at(id), info.at(id).diameter, c.config.infer.surface_points);

  std::map<std::pair<int, int>, std::vector<bop::TestTarget>> by_image;
  for (const auto& t : targets)
    if (std::find(ids.begin(), ids.end(), t.obj_id) != ids.end()) by_image[{t.scene_id, t.im_id}].push_back(t);

  InferenceReport report;
  report.gt_boxes = o.detections.empty();
  std::printf("inference on %s/%s with %s boxes\n", dataset.root().c_str(), o.split.c_str(),
              report.gt_boxes ? "ground-truth (bbox_visib)" : "detection");
  const PoseEstimationConfig pose = pose_config(c.config.infer);
  std::unique_ptr<Renderer> renderer;  // for overlays and the depth step
  std::map<int, MeshHandle> meshes;
  if (overlays || c.config.infer.depth) {
    renderer = std::make_unique<Renderer>();
    for (const auto& [id, object] : objects) meshes[id] = renderer->upload(object.mesh);
  }
  const InstanceContext context{model, keys, pose, c.config, renderer.get(), meshes};
  std::vector<bop::PoseEstimate> rows;
  std::map<int, std::pair<bop::SceneCamera, std::pair<bop::SceneGt, bop::SceneGtInfo>>> scenes;
  const long images = o.max_images > 0 ? std::min<long>(o.max_images, by_image.size()) : by_image.size();
  ProgressBar bar("infer", images, "images");
  for (const auto& [image, image_targets] : by_image) {
    if (report.images >= images) break;
    const auto [scene_id, im_id] = image;
    if (!scenes.count(scene_id))
      scenes[scene_id] = {
          bop::read_scene_camera(dataset.scene_file(o.split, scene_id, "scene_camera.json")),
          {report.gt_boxes ? bop::read_scene_gt(dataset.scene_file(o.split, scene_id, "scene_gt.json"))
                           : bop::SceneGt{},
           report.gt_boxes ? bop::read_scene_gt_info(dataset.scene_file(o.split, scene_id, "scene_gt_info.json"))
                           : bop::SceneGtInfo{}}};
    const auto& [cameras, gt] = scenes[scene_id];
    const auto image_start = Clock::now();
    const cv::Mat bgr = bop::read_rgb(dataset.rgb_path(o.split, scene_id, im_id));
    const cv::Mat depth = c.config.infer.depth ? bop::read_depth_mm(dataset.depth_path(o.split, scene_id, im_id),
                                                                    cameras.at(im_id).depth_scale)
                                               : cv::Mat();
    const Intrinsics K = Intrinsics::from_K(cameras.at(im_id).K, bgr.cols, bgr.rows);
    const size_t first_row = rows.size();
    for (const bop::TestTarget& t : image_targets) {
      std::vector<Box> boxes;
      if (report.gt_boxes) {
        const auto& poses = gt.first.at(im_id);
        const auto& infos = gt.second.at(im_id);
        for (size_t g = 0; g < poses.size(); ++g)
          if (poses[g].obj_id == t.obj_id && infos[g].bbox_visib[2] > 0)
            boxes.push_back({box_from_bop_bbox(infos[g].bbox_visib), 1});
      } else {
        for (const auto& d : detections[image])
          if (d.category_id == t.obj_id) boxes.push_back({box_from_detection(d.bbox), d.score});
        std::sort(boxes.begin(), boxes.end(), [](const Box& a, const Box& b) { return a.score > b.score; });
      }
      if (static_cast<int>(boxes.size()) > t.inst_count) boxes.resize(t.inst_count);
      for (const Box& b : boxes) {
        const InstancePose p = estimate_in_box(context, bgr, depth, K, b.box, t.obj_id);
        ++report.instances;
        if (!p.estimate.found) {
          ++report.not_found[p.estimate.reason];
          continue;
        }
        ++report.found;
        if (!p.depth_reason.empty()) ++report.depth_skipped[p.depth_reason];
        rows.push_back({scene_id, im_id, t.obj_id, p.estimate.score, p.in_image, -1});
      }
    }
    const double seconds = std::chrono::duration<double>(Clock::now() - image_start).count();
    for (size_t r = first_row; r < rows.size(); ++r) rows[r].time = seconds;
    if (report.images < o.overlays)
      report.overlay_files.push_back(
          (std::filesystem::path(overlay_dir) /
           write_overlay(overlays->temp_path(), scene_id, im_id, bgr, K, *renderer, meshes,
                         std::vector<bop::PoseEstimate>(rows.begin() + first_row, rows.end()),
                         report.gt_boxes ? gt.first.at(im_id) : std::vector<bop::GtPose>{}))
              .string());
    ++report.images;
    bar.advance();
  }
  // The CSV last: when it exists, its overlays are complete.
  if (overlays) overlays->commit();
  bop::write_results(o.out, rows);
  report.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  return report;
}

}  // namespace rag6d
