#pragma once
// `rag6d synth`: a split of synthetic training (or test) scenes in BOP layout, rendered from a models
// folder. Every image depends only on (seed, scene id, image id), so results do not depend on the
// thread count or on interruptions. Scenes are rendered in parallel, each into a hidden temporary
// folder renamed into place when complete: a rerun keeps finished scenes and redoes the rest.
#include <cstdint>
#include <string>

#include "render/camera.h"
#include "synth/synth_image.h"

namespace rag6d {

// LM-O's camera (BOP camera.json), the default of `rag6d synth`.
Intrinsics lmo_camera();

struct SynthOptions {
  std::string models_dir;  // a BOP models folder (obj_XXXXXX.ply, models_info.json)
  std::string out_dir;     // the dataset root: writes OUT/SPLIT/..., OUT/camera.json, OUT/models/
  std::string split = "train";
  int scenes = 10, images_per_scene = 50;
  uint64_t seed = 1;
  Intrinsics camera = lmo_camera();
  int threads = 0;  // worker threads (each with its own renderer); 0 = rag6d's thread setting
  SynthImageOptions image;
  SynthAssetOptions assets;  // room_side_mm is set from the camera distance
};

struct SynthReport {
  int scenes_rendered = 0, scenes_kept = 0;  // kept: complete from an earlier run
  long images_rendered = 0;
  double images_per_second = 0;
};

// Writes, below OUT:
//   SPLIT/{scene:06d}/rgb/*.jpg, depth/*.png, mask/, mask_visib/, scene_camera.json, scene_gt.json,
//   scene_gt_info.json; SPLIT/synth_options.json (what the split was made with: a rerun with other
//   options is refused); camera.json; models/ (a copy of the models with models_info.json, unless
//   OUT/models exists);
//   for split "test" also test_targets_bop19.json (instances with visib_fract >= 0.1).
SynthReport generate_synthetic_dataset(const SynthOptions& options);

// The temporary folder a scene is written to before it is complete (hidden, not a numeric scene id).
std::string partial_scene_dir(const std::string& split_dir, int scene_id);

}  // namespace rag6d
