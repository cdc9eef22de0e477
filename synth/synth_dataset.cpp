#include "synth/synth_dataset.h"

#include <atomic>
#include <exception>
#include <filesystem>
#include <map>
#include <mutex>
#include <thread>

#include "bop/bop_camera.h"
#include "bop/bop_dataset.h"
#include "bop/bop_images.h"
#include "bop/bop_models_info.h"
#include "bop/bop_targets.h"
#include "bop/json_file.h"
#include "core/atomic_file.h"
#include "core/parallel.h"
#include "core/progress_bar.h"

namespace fs = std::filesystem;

namespace rag6d {

namespace {

constexpr double kTargetMinVisibleFraction = 0.1;  // BOP19 test targets: at least 10% visible
constexpr char kPartialSuffix[] = ".partial";

uint64_t image_seed(uint64_t seed, int scene_id, int im_id) {
  return derive_seed(seed, {static_cast<uint64_t>(scene_id), static_cast<uint64_t>(im_id)});
}

nlohmann::json range(double min, double max) { return nlohmann::json::array({min, max}); }

// What determines the images: a split made with different values cannot be resumed.
nlohmann::json options_record(const SynthOptions& o, const SynthAssets& assets) {
  const Intrinsics& k = o.camera;
  const LayoutOptions& l = o.image.layout;
  const LightingOptions& light = o.image.lighting;
  const CameraModelOptions& m = o.image.camera_model;
  return {
      {"seed", o.seed},
      {"images_per_scene", o.images_per_scene},
      {"camera", {{"fx", k.fx}, {"fy", k.fy}, {"cx", k.cx}, {"cy", k.cy}, {"width", k.width}, {"height", k.height}}},
      {"obj_ids", assets.obj_ids},
      {"objects_per_image", o.image.objects_per_image},
      {"max_distractors", o.image.max_distractors},
      {"depth_scale", o.image.depth_scale},
      {"visibility_delta", o.image.visibility_delta},
      {"ground_probability", o.image.ground_probability},
      {"walls_probability", o.image.walls_probability},
      {"textures", o.assets.textures_dir},
      {"surface_textures", assets.surface_textures.size()},
      {"distractor_models", o.assets.distractor_models_dir},
      {"distractor_pool", assets.distractors.size()},
      {"elevation_deg", range(l.elevation_min_deg, l.elevation_max_deg)},
      {"roll_max_deg", l.roll_max_deg},
      {"camera_distance_mm", range(l.camera_distance_min_mm, l.camera_distance_max_mm)},
      {"resting_fraction", l.resting_fraction},
      {"cluster_radius", l.cluster_radius},
      {"ambient", range(light.ambient_min, light.ambient_max)},
      {"temperature_k", range(light.temperature_min_k, light.temperature_max_k)},
      {"exposure", range(light.exposure_min, light.exposure_max)},
      {"camera_model",
       {{"defocus", {m.defocus_probability, m.defocus_max_px}},
        {"motion", {m.motion_probability, m.motion_max_px}},
        {"shot_noise_max", m.shot_noise_max},
        {"read_noise_max", m.read_noise_max},
        {"gamma", range(m.gamma_min, m.gamma_max)},
        {"jpeg_quality", range(m.jpeg_quality_min, m.jpeg_quality_max)}}}};
}

void check_or_record_options(const fs::path& split_dir, const nlohmann::json& record) {
  const fs::path path = split_dir / "synth_options.json";
  if (fs::exists(path)) {
    const nlohmann::json existing = bop::read_json_file(path.string());
    if (existing != record)
      throw std::runtime_error(path.string() + ": this split was made with other options (" + existing.dump() +
                               "); rerun with the same options to resume, or write to another --out");
    return;
  }
  bop::write_text_file_atomic(path.string(), record.dump(2) + "\n");
}

// A copy of the models folder next to the split, so that OUT is a complete BOP dataset.
void copy_models(const fs::path& models_dir, const fs::path& out_dir) {
  const fs::path target = out_dir / "models";
  if (fs::exists(target)) return;
  const fs::path partial = out_dir / (std::string(".models") + kPartialSuffix);
  fs::remove_all(partial);
  create_output_folder(partial.string());
  for (const auto& entry : fs::directory_iterator(models_dir))
    if (entry.is_regular_file()) fs::copy_file(entry.path(), partial / entry.path().filename());
  // a BOP dataset needs models_info.json (training reads the diameters): compute it if the source has none
  if (!fs::exists(partial / "models_info.json"))
    bop::write_models_info((partial / "models_info.json").string(), bop::compute_models_info(partial.string()));
  fs::rename(partial, target);
}

void remove_partial_scenes(const fs::path& split_dir) {
  for (const auto& entry : fs::directory_iterator(split_dir)) {
    const std::string name = entry.path().filename().string();
    if (entry.is_directory() && name.size() > sizeof(kPartialSuffix) &&
        name.compare(name.size() - (sizeof(kPartialSuffix) - 1), std::string::npos, kPartialSuffix) == 0)
      fs::remove_all(entry.path());
  }
}

void write_scene(const SynthOptions& o, SynthImageRenderer& renderer, const fs::path& split_dir, int scene_id,
                 ProgressBar& progress, const std::atomic<bool>& stop) {
  const fs::path dir = partial_scene_dir(split_dir.string(), scene_id);
  fs::remove_all(dir);
  for (const char* sub : {"rgb", "depth", "mask", "mask_visib"}) create_output_folder((dir / sub).string());
  bop::SceneCamera cameras;
  bop::SceneGt gts;
  bop::SceneGtInfo infos;
  for (int im = 0; im < o.images_per_scene && !stop; ++im) {
    Generator rng(image_seed(o.seed, scene_id, im));
    const SynthImage image = renderer.render(o.camera, o.image, rng);
    const std::string name = bop::six_digits(im);
    bop::write_rgb((dir / "rgb" / (name + ".jpg")).string(), image.rgb, image.jpeg_quality);
    bop::write_depth_mm((dir / "depth" / (name + ".png")).string(), image.depth_mm, o.image.depth_scale);
    for (size_t g = 0; g < image.instances.size(); ++g) {
      const std::string mask_name = name + "_" + bop::six_digits(static_cast<int>(g)) + ".png";
      bop::write_mask((dir / "mask" / mask_name).string(), image.instances[g].mask);
      bop::write_mask((dir / "mask_visib" / mask_name).string(), image.instances[g].mask_visib);
      infos[im].push_back(image.instances[g].info);
    }
    cameras[im] = {o.camera.K(), o.image.depth_scale, image.world_to_camera};
    gts[im] = image.gt;
    infos[im];  // an image without instances still has its (empty) entry
    progress.advance();
  }
  if (stop) return;
  bop::write_scene_camera((dir / "scene_camera.json").string(), cameras);
  bop::write_scene_gt((dir / "scene_gt.json").string(), gts);
  bop::write_scene_gt_info((dir / "scene_gt_info.json").string(), infos);
  fs::rename(dir, split_dir / bop::six_digits(scene_id));  // only now does the scene exist
}

void write_test_targets(const SynthOptions& o) {
  const bop::BopDataset dataset(o.out_dir);
  std::vector<bop::TestTarget> targets;
  for (int scene_id : dataset.scene_ids(o.split)) {
    const bop::SceneGt gt = bop::read_scene_gt(dataset.scene_file(o.split, scene_id, "scene_gt.json"));
    const bop::SceneGtInfo info = bop::read_scene_gt_info(dataset.scene_file(o.split, scene_id, "scene_gt_info.json"));
    for (const auto& [im_id, poses] : gt) {
      std::map<int, int> count;  // by obj_id
      for (size_t g = 0; g < poses.size(); ++g)
        if (info.at(im_id)[g].visib_fract >= kTargetMinVisibleFraction) ++count[poses[g].obj_id];
      for (const auto& [obj_id, n] : count) targets.push_back({scene_id, im_id, obj_id, n});
    }
  }
  bop::write_targets(dataset.targets_path(), targets);
}

void check_options(const SynthOptions& o) {
  if (o.scenes < 1 || o.images_per_scene < 1) throw std::invalid_argument("synth: need at least one scene and image");
  if (o.camera.width < 16 || o.camera.height < 16 || o.camera.fx <= 0 || o.camera.fy <= 0)
    throw std::invalid_argument("synth: the camera needs an image of at least 16x16 pixels and positive focal lengths");
  if (o.image.objects_per_image < 1) throw std::invalid_argument("synth: need at least one object per image");
  if (o.split.empty() || o.split.find('/') != std::string::npos)
    throw std::invalid_argument("synth: the split name must be a plain folder name, got '" + o.split + "'");
}

}  // namespace

Intrinsics lmo_camera() { return {572.4114, 573.57043, 325.2611, 242.04899, 640, 480}; }

std::string partial_scene_dir(const std::string& split_dir, int scene_id) {
  return split_dir + "/." + bop::six_digits(scene_id) + kPartialSuffix;
}

SynthReport generate_synthetic_dataset(const SynthOptions& o) {
  check_options(o);
  SynthAssetOptions asset_options = o.assets;
  asset_options.room_side_mm = std::max(asset_options.room_side_mm, 4 * o.image.layout.camera_distance_max_mm);
  const SynthAssets assets = load_synth_assets(o.models_dir, o.seed, asset_options);
  const fs::path out(o.out_dir), split_dir = out / o.split;
  create_output_folder(split_dir.string(), "the split folder");
  check_or_record_options(split_dir, options_record(o, assets));
  bop::write_camera((out / "camera.json").string(), {o.camera, o.image.depth_scale});
  copy_models(o.models_dir, out);  // nothing to do when OUT/models exists (e.g. is the models folder)
  remove_partial_scenes(split_dir);

  std::vector<int> pending;
  SynthReport report;
  for (int s = 0; s < o.scenes; ++s) {
    if (fs::is_directory(split_dir / bop::six_digits(s)))
      ++report.scenes_kept;
    else
      pending.push_back(s);
  }
  ProgressBar progress("synth " + o.split, static_cast<long>(o.scenes) * o.images_per_scene, "images",
                       static_cast<long>(report.scenes_kept) * o.images_per_scene);
  const int threads =
      std::max(1, std::min(o.threads > 0 ? o.threads : num_threads(), static_cast<int>(pending.size())));
  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  auto work = [&] {
    try {
      SynthImageRenderer renderer(assets);
      for (size_t i = next++; i < pending.size() && !stop; i = next++)
        write_scene(o, renderer, split_dir, pending[i], progress, stop);
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      stop = true;
    }
  };
  std::vector<std::thread> workers;
  for (int t = 0; t < threads && !pending.empty(); ++t) workers.emplace_back(work);
  for (std::thread& w : workers) w.join();
  if (failure) std::rethrow_exception(failure);

  report.scenes_rendered = static_cast<int>(pending.size());
  report.images_rendered = static_cast<long>(pending.size()) * o.images_per_scene;
  report.images_per_second = progress.rate();
  if (o.split == "test") write_test_targets(o);
  return report;
}

}  // namespace rag6d
