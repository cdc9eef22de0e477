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
#include "core/parallel.h"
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

double ms_since(Clock::time_point start) {
  return std::chrono::duration<double, std::milli>(Clock::now() - start).count();
}

// The sigmoid of the mask logits at the crop's size: the depth step's pixel weights.
cv::Mat mask_probability(const cv::Mat& logits, int size) {
  cv::Mat p;
  cv::exp(-logits, p);
  p = 1.0 / (1.0 + p);
  if (p.rows != size) cv::resize(p, p, cv::Size(size, size), 0, 0, cv::INTER_LINEAR);
  return p;
}

using ImageKey = std::pair<int, int>;  // scene_id, im_id

// What the loop over images needs, opened once.
struct OpenRun {
  OpenRun(const RunConfig& c, const InferenceOptions& o, const std::string& dataset_root)
      : config(c), options(o), dataset(dataset_root) {}
  const RunConfig& config;
  const InferenceOptions& options;
  bop::BopDataset dataset;
  std::map<ImageKey, std::vector<bop::TestTarget>> targets;  // of the run's objects, by image
  std::map<ImageKey, std::vector<bop::Detection>> detections;
  bool gt_boxes = true;
  RunModel network;
  std::map<int, ObjectModel> objects;
  std::map<int, ObjectKeys> keys;
  PoseEstimationConfig pose;
  std::unique_ptr<Renderer> renderer;  // for overlays and the depth step; null without either
  std::map<int, MeshHandle> meshes;
  std::string overlay_dir;
  std::optional<FolderWriter> overlays;
  std::map<int, bop::SceneCamera> cameras;  // by scene, read as they come
  std::map<int, std::pair<bop::SceneGt, bop::SceneGtInfo>> gt;
};

// The given files are read, and the output checked, before the network is built: bad input fails
// at once. The overlays appear next to the CSV only when the run completes: a failed run leaves neither.
std::unique_ptr<OpenRun> open_run(const LoadedConfig& c, const InferenceOptions& o) {
  check_input_normalization(read_checkpoint_info(o.checkpoint).config_json, c.config.model, o.checkpoint);
  check_output_file(o.out);
  auto run = std::make_unique<OpenRun>(c.config, o, c.resolve(c.config.dataset.root));
  const std::filesystem::path out(o.out);
  run->overlay_dir = (out.parent_path() / (out.stem().string() + "_overlays")).string();
  if (o.overlays > 0) run->overlays.emplace(run->overlay_dir);
  const std::vector<int> ids = run_object_ids(c);
  for (const auto& t : bop::read_targets(o.targets.empty() ? run->dataset.targets_path() : o.targets))
    if (std::find(ids.begin(), ids.end(), t.obj_id) != ids.end()) run->targets[{t.scene_id, t.im_id}].push_back(t);
  run->gt_boxes = o.detections.empty();
  if (!run->gt_boxes)
    for (const auto& d : bop::read_detections(o.detections)) run->detections[{d.scene_id, d.image_id}].push_back(d);

  run->network = build_run_model(c);
  Rag6dModel& model = *run->network.model;
  load_checkpoint(o.checkpoint, model, nullptr);
  model.eval();
  nn::fold_batchnorm(model);
  run->objects = load_object_models(run_models_dir(c), ids);
  const bop::ModelsInfo info = bop::read_models_info(run_models_dir(c) + "/models_info.json");
  for (int id : ids)
    run->keys[id] = object_keys(model, id, run->objects.at(id), info.at(id).diameter, c.config.infer.surface_points);
  run->pose = pose_config(c.config.infer);
  if (run->overlays || c.config.infer.depth) {
    run->renderer = std::make_unique<Renderer>();
    for (const auto& [id, object] : run->objects) run->meshes[id] = run->renderer->upload(object.mesh);
  }
  return run;
}

struct TargetBox {
  int obj_id = 0;
  CropBox box;
  double score = 1;
};

// One test image with what inference needs of it.
struct TestImage {
  int scene_id = 0, im_id = 0;
  cv::Mat bgr, depth;  // depth only with infer.depth
  Intrinsics K;
  std::vector<bop::GtPose> gt;  // with GT boxes only
  std::vector<TargetBox> boxes;
  double load_ms = 0;
};

// The boxes of a target: the GT boxes of its object, or its best-scoring detections; at most inst_count.
std::vector<TargetBox> target_boxes(const OpenRun& run, const TestImage& image, const bop::TestTarget& t) {
  std::vector<TargetBox> boxes;
  if (run.gt_boxes) {
    const auto& infos = run.gt.at(image.scene_id).second.at(image.im_id);
    for (size_t g = 0; g < image.gt.size(); ++g)
      if (image.gt[g].obj_id == t.obj_id && infos[g].bbox_visib[2] > 0)
        boxes.push_back({t.obj_id, box_from_bop_bbox(infos[g].bbox_visib), 1});
  } else if (run.detections.count({image.scene_id, image.im_id})) {
    for (const auto& d : run.detections.at({image.scene_id, image.im_id}))
      if (d.category_id == t.obj_id) boxes.push_back({t.obj_id, box_from_detection(d.bbox), d.score});
    std::sort(boxes.begin(), boxes.end(),
                     [](const TargetBox& a, const TargetBox& b) { return a.score > b.score; });
  }
  if (static_cast<int>(boxes.size()) > t.inst_count) boxes.resize(t.inst_count);
  return boxes;
}

// Reads the image (and its scene's files the first time), and the boxes of its targets.
TestImage load_image(OpenRun& run, ImageKey key) {
  const auto start = Clock::now();
  const auto [scene_id, im_id] = key;
  const bop::BopDataset& d = run.dataset;
  const std::string& split = run.options.split;
  if (!run.cameras.count(scene_id)) {
    run.cameras[scene_id] = bop::read_scene_camera(d.scene_file(split, scene_id, "scene_camera.json"));
    if (run.gt_boxes)
      run.gt[scene_id] = {bop::read_scene_gt(d.scene_file(split, scene_id, "scene_gt.json")),
                          bop::read_scene_gt_info(d.scene_file(split, scene_id, "scene_gt_info.json"))};
  }
  const auto& camera = run.cameras.at(scene_id).at(im_id);
  TestImage image;
  image.scene_id = scene_id;
  image.im_id = im_id;
  image.bgr = bop::read_rgb(d.rgb_path(split, scene_id, im_id));
  if (run.config.infer.depth) image.depth = bop::read_depth_mm(d.depth_path(split, scene_id, im_id), camera.depth_scale);
  image.K = Intrinsics::from_K(camera.K, image.bgr.cols, image.bgr.rows);
  if (run.gt_boxes) image.gt = run.gt.at(scene_id).first.at(im_id);
  for (const bop::TestTarget& t : run.targets.at(key))
    for (const TargetBox& b : target_boxes(run, image, t)) image.boxes.push_back(b);
  image.load_ms = ms_since(start);
  return image;
}

struct InstancePose {
  PoseEstimate estimate;
  Pose in_image;             // estimate.pose in the image camera (after the depth step when it ran)
  std::string depth_reason;  // why the depth step did not run, when it was asked for
  ObjectTimings timings;
};

// With a depth image: the depth step along the viewing ray and ICP on the crop's pose; the pose
// unchanged, with the reason, when it does not apply.
Pose refine_in_depth(const OpenRun& run, const TestImage& image, const InferenceCrop& crop,
                     const cv::Mat& mask_logits, int obj_id, const Pose& pose, std::string& reason) {
  const MeshHandle mesh = run.meshes.at(obj_id);
  const Intrinsics& camera = crop.camera.intrinsics;
  RenderOptions options;
  options.rgb = options.labels = false;
  const DepthRenderer render = [&](const Pose& p) { return run.renderer->render(camera, mesh, p, options).depth; };
  DepthRefinementConfig refinement;
  refinement.icp = run.config.infer.icp;
  const DepthRefinementResult d =
      refine_with_depth(pose, warp_to_crop(image.depth, crop.camera, cv::INTER_NEAREST),
                        mask_probability(mask_logits, camera.width), camera, render, refinement);
  if (!d.refined) reason = d.reason;
  return d.refined ? d.after : pose;
}

// One box: its crop, the network forward and the pose module; with the rotation ensemble the
// crop rotated by 0, 90, 180 and 270 degrees about the optical axis, keeping the best-scoring pose;
// then, with a depth image, the depth step.
InstancePose estimate_in_box(const OpenRun& run, const TestImage& image, const TargetBox& target) {
  const RunConfig& c = run.config;
  InstancePose best;
  InferenceCrop best_crop;
  cv::Mat best_mask_logits;
  ObjectTimings& time = best.timings;
  for (int r = 0; r < (c.infer.rotation_ensemble ? 4 : 1); ++r) {
    auto start = Clock::now();
    InferenceCrop crop = inference_crop(image.bgr, image.K, target.box, c.dataset.crop_scale, c.model.crop,
                                        c.model.input_normalization, r * M_PI / 2);
    time.crop_ms += ms_since(start);
    start = Clock::now();
    NetworkOutput out;
    {
      NoGradGuard no_grad;
      out = run.network.model->forward(crop.image, {target.obj_id});
    }
    const QueryImage query = query_image(out);
    time.forward_ms += ms_since(start);
    PoseEstimate e = estimate_pose(query, run.keys.at(target.obj_id), crop.camera.intrinsics, run.pose);
    time.pose.distribution_ms += e.timings.distribution_ms;
    time.pose.sampling_ms += e.timings.sampling_ms;
    time.pose.p3p_ms += e.timings.p3p_ms;
    time.pose.scoring_ms += e.timings.scoring_ms;
    time.pose.refinement_ms += e.timings.refinement_ms;
    if (r == 0 || (e.found && (!best.estimate.found || e.score > best.estimate.score))) {
      best.estimate = std::move(e);
      best_crop = std::move(crop);
      best_mask_logits = query.mask_logits;
    }
  }
  if (!best.estimate.found) return best;
  Pose pose = best.estimate.pose;
  if (c.infer.depth) {
    const auto start = Clock::now();
    pose = refine_in_depth(run, image, best_crop, best_mask_logits, target.obj_id, pose, best.depth_reason);
    time.depth_ms = ms_since(start);
  }
  best.in_image = best_crop.camera.to_image(pose);
  return best;
}

// Counts the instance in the report and adds its row when a pose was found.
void record(const InstancePose& p, const TestImage& image, int obj_id, InferenceReport& report,
            std::vector<bop::PoseEstimate>& rows) {
  ++report.instances;
  report.object_timings.push_back(p.timings);
  if (!p.estimate.found) {
    ++report.not_found[p.estimate.reason];
    return;
  }
  ++report.found;
  if (!p.depth_reason.empty()) ++report.depth_skipped[p.depth_reason];
  rows.push_back({image.scene_id, image.im_id, obj_id, p.estimate.score, p.in_image, -1});
}

// The overlay of the image's estimates into the run's overlay folder (committed at the end).
void write_image_overlay(OpenRun& run, const TestImage& image, const std::vector<bop::PoseEstimate>& estimates,
                         InferenceReport& report) {
  const std::string name = write_overlay(run.overlays->temp_path(), image.scene_id, image.im_id, image.bgr, image.K,
                                         *run.renderer, run.meshes, estimates, image.gt);
  report.overlay_files.push_back((std::filesystem::path(run.overlay_dir) / name).string());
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
  const std::unique_ptr<OpenRun> run = open_run(c, o);
  InferenceReport report;
  report.gt_boxes = run->gt_boxes;
  std::printf("inference on %s/%s with %s boxes\n", run->dataset.root().c_str(), o.split.c_str(),
              report.gt_boxes ? "ground-truth (bbox_visib)" : "detection");
  std::vector<bop::PoseEstimate> rows;
  const long images = o.max_images > 0 ? std::min<long>(o.max_images, run->targets.size()) : run->targets.size();
  ProgressBar bar("infer", images, "images");
  for (const auto& [key, targets] : run->targets) {
    if (report.images >= images) break;
    const auto image_start = Clock::now();
    const TestImage image = load_image(*run, key);
    const size_t first_row = rows.size();
    for (const TargetBox& box : image.boxes) {
      const auto object_start = Clock::now();
      InstancePose p = estimate_in_box(*run, image, box);  // crop, network forward, pose estimation
      p.timings.load_ms = image.load_ms / double(image.boxes.size());
      p.timings.total_ms = ms_since(object_start) + p.timings.load_ms;
      record(p, image, box.obj_id, report, rows);
    }
    const double seconds = ms_since(image_start) / 1000;
    for (size_t r = first_row; r < rows.size(); ++r) rows[r].time = seconds;
    if (report.images < o.overlays)
      write_image_overlay(*run, image, std::vector<bop::PoseEstimate>(rows.begin() + first_row, rows.end()), report);
    ++report.images;
    bar.advance();
  }
  // The CSV after its overlays: when it exists, they are complete.
  if (run->overlays) run->overlays->commit();
  bop::write_results(o.out, rows);
  report.stage_timings = summarize_timings(report.object_timings, c.config.infer.depth);
  report.timings_file = timings_path(o.out);
  const auto absolute = [](const std::string& p) { return std::filesystem::absolute(p).lexically_normal().string(); };
  write_text_atomically(report.timings_file, timings_json(report.stage_timings, {absolute(c.path), absolute(o.checkpoint),
                                                                                  report.instances, num_threads()}));
  report.seconds = ms_since(start) / 1000;
  return report;
}

}  // namespace rag6d
