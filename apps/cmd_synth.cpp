// rag6d synth: synthetic BOP scenes from a models folder (synth/synth_dataset.h).
#include <cstdio>

#include "apps/commands.h"
#include "bop/bop_camera.h"
#include "synth/synth_dataset.h"

namespace rag6d::cli {

namespace {

int positive(const Args& args, const std::string& name, int max) {
  const int v = args.get_int(name);
  if (v < 1 || v > max)
    throw UsageError("--" + name + " must be in 1.." + std::to_string(max) + ", got " + std::to_string(v));
  return v;
}

// --camera FILE gives K and the image size; otherwise LM-O's K, scaled when --width/--height differ.
Intrinsics camera_of(const Args& args) {
  Intrinsics k = args.has("camera") ? bop::read_camera(args.get("camera")).intrinsics : lmo_camera();
  const int width = args.has("width") ? positive(args, "width", 8192) : k.width;
  const int height = args.has("height") ? positive(args, "height", 8192) : k.height;
  if (args.has("camera")) {
    if (width != k.width || height != k.height)
      throw UsageError("--width/--height contradict the image size of --camera (" + std::to_string(k.width) + "x" +
                       std::to_string(k.height) + ")");
    return k;
  }
  // pixel centres at integers: a pixel edge (c + 0.5) scales with the image
  const double sx = static_cast<double>(width) / k.width, sy = static_cast<double>(height) / k.height;
  return {k.fx * sx, k.fy * sy, (k.cx + 0.5) * sx - 0.5, (k.cy + 0.5) * sy - 0.5, width, height};
}

int run_synth(const Args& args) {
  SynthOptions o;
  o.models_dir = args.get("models");
  o.out_dir = args.get("out");
  o.split = args.get("split");
  if (o.split != "train" && o.split != "test") throw UsageError("--split must be train or test, got '" + o.split + "'");
  o.scenes = positive(args, "scenes", 999999);
  o.images_per_scene = positive(args, "images", 999999);
  const int seed = args.get_int("seed");
  if (seed < 0) throw UsageError("--seed must be non-negative");
  o.seed = static_cast<uint64_t>(seed);
  o.camera = camera_of(args);
  o.image.objects_per_image = positive(args, "objects-per-image", 64);
  o.image.max_distractors = args.get_int("distractors");
  if (o.image.max_distractors < 0 || o.image.max_distractors > 64) throw UsageError("--distractors must be in 0..64");
  const SynthReport r = generate_synthetic_dataset(o);
  std::printf("%s/%s: %d scenes rendered (%ld images, %.2f images/s), %d kept from an earlier run\n", o.out_dir.c_str(),
              o.split.c_str(), r.scenes_rendered, r.images_rendered, r.images_per_second, r.scenes_kept);
  return 0;
}

}  // namespace

const Command cmd_synth{
    "synth",
    "Render synthetic training or test scenes in BOP layout from a models folder.\n"
    "Several objects per image at random poses (resting on a textured ground plane or floating), random\n"
    "lights, procedural backgrounds and distractor shapes, with occlusions; writes rgb (jpg), depth, mask,\n"
    "mask_visib and the scene_*.json files, plus test_targets_bop19.json for --split test. Deterministic\n"
    "for a seed; rerun the same command to resume an interrupted run.",
    {{"models", "DIR", "BOP models folder (obj_XXXXXX.ply, models_info.json)", "", true},
     {"out", "DIR", "output dataset folder", "", true},
     {"split", "NAME", "train or test", "train"},
     {"scenes", "N", "scenes to render", "10"},
     {"images", "N", "images per scene", "50"},
     {"objects-per-image", "K", "annotated object instances per image", "5"},
     {"distractors", "N", "at most this many distractor shapes per image", "4"},
     {"seed", "S", "random seed", "1"},
     {"camera", "FILE", "BOP camera.json with the intrinsics and image size (default: LM-O's camera)", ""},
     {"width", "W", "image width (default 640; LM-O's K is scaled to it)", ""},
     {"height", "H", "image height (default 480)", ""}},
    run_synth};

}  // namespace rag6d::cli
