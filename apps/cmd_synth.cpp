// rag6d synth: synthetic BOP scenes from a models folder (synth/synth_dataset.h).
#include <cstdio>
#include <string>
#include <tuple>
#include <utility>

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

double in_range(const std::string& name, double v, double min, double max) {
  if (!(v >= min && v <= max))
    throw UsageError("--" + name + " must be in " + std::to_string(min) + ".." + std::to_string(max) + ", got " +
                     std::to_string(v));
  return v;
}

double fraction(const Args& args, const std::string& name) { return in_range(name, args.get_double(name), 0, 1); }

// "MIN,MAX" (or one value for both) with min <= MIN <= MAX <= max.
std::pair<double, double> range_of(const Args& args, const std::string& name, double min, double max) {
  const std::string text = args.get(name);
  const size_t comma = text.find(',');
  try {
    size_t used = 0;
    const double lo = std::stod(text.substr(0, comma), &used);
    const double hi = comma == std::string::npos ? lo : std::stod(text.substr(comma + 1));
    if (lo > hi) throw UsageError("--" + name + ": MIN must not exceed MAX, got '" + text + "'");
    return {in_range(name, lo, min, max), in_range(name, hi, min, max)};
  } catch (const std::logic_error&) {
    throw UsageError("--" + name + " takes MIN,MAX (numbers), got '" + text + "'");
  }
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
  o.assets.textures_dir = args.get("textures");
  o.assets.distractor_models_dir = args.get("distractor-models");
  o.image.walls_probability = fraction(args, "walls");
  LayoutOptions& layout = o.image.layout;
  if (args.has("camera-distance"))
    std::tie(layout.camera_distance_min_mm, layout.camera_distance_max_mm) =
        range_of(args, "camera-distance", 60, 1e6);
  std::tie(layout.elevation_min_deg, layout.elevation_max_deg) = range_of(args, "elevation", 0, 90);
  layout.roll_max_deg = in_range("roll", args.get_double("roll"), 0, 180);
  layout.resting_fraction = fraction(args, "resting");
  layout.cluster_radius = in_range("cluster", args.get_double("cluster"), 0, 1000);
  LightingOptions& light = o.image.lighting;
  std::tie(light.ambient_min, light.ambient_max) = range_of(args, "ambient", 0, 1);
  std::tie(light.temperature_min_k, light.temperature_max_k) = range_of(args, "temperature", 1000, 40000);
  std::tie(light.exposure_min, light.exposure_max) = range_of(args, "exposure", 0.01, 10);
  CameraModelOptions& m = o.image.camera_model;
  m.defocus_max_px = in_range("blur", args.get_double("blur"), 0, 20);
  m.motion_max_px = in_range("motion-blur", args.get_double("motion-blur"), 0, 50);
  m.shot_noise_max = in_range("shot-noise", args.get_double("shot-noise"), 0, 20);
  m.read_noise_max = in_range("read-noise", args.get_double("read-noise"), 0, 50);
  std::tie(m.gamma_min, m.gamma_max) = range_of(args, "gamma", 0.2, 5);
  const auto [quality_min, quality_max] = range_of(args, "jpeg-quality", 10, 100);
  m.jpeg_quality_min = static_cast<int>(quality_min);
  m.jpeg_quality_max = static_cast<int>(quality_max);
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
     {"distractors", "N", "at most this many distractors per image", "8"},
     {"distractor-models", "DIR", "a BOP models folder whose meshes also serve as distractors (e.g. rag6d objects)", ""},
     {"textures", "DIR", "photographs for the floor, walls, backdrop and distractors (scripts/install-textures.sh); "
      "default: procedural textures", ""},
     {"walls", "P", "probability of four walls around the floor", "0.5"},
     {"camera-distance", "MIN,MAX", "camera distance to the looked-at point, mm (default: from the object size)", ""},
     {"elevation", "MIN,MAX", "camera elevation above the floor, degrees", "20,80"},
     {"roll", "DEG", "camera roll about its optical axis, up to +-DEG", "20"},
     {"resting", "F", "fraction of the objects resting on the floor in a stable pose (the rest float)", "0.6"},
     {"cluster", "R", "objects within R median object diameters of the looked-at point (0: anywhere in view)", "0"},
     {"ambient", "MIN,MAX", "ambient light weight", "0.05,0.45"},
     {"temperature", "MIN,MAX", "illuminant colour temperature, Kelvin (6500 = white)", "3000,9000"},
     {"exposure", "MIN,MAX", "image brightness factor (< 1: dim)", "0.5,1.2"},
     {"blur", "PX", "defocus blur (half of the images): Gaussian sigma up to PX pixels (0: none)", "1.2"},
     {"motion-blur", "PX", "motion blur (a fifth of the images): up to PX pixels long (0: none)", "6"},
     {"shot-noise", "K", "shot noise: variance up to K x intensity (8-bit units)", "0.3"},
     {"read-noise", "S", "read noise: sigma up to S (8-bit units)", "3"},
     {"gamma", "MIN,MAX", "tone curve exponent", "0.8,1.25"},
     {"jpeg-quality", "MIN,MAX", "JPEG quality of the stored images", "70,95"},
     {"seed", "S", "random seed", "1"},
     {"camera", "FILE", "BOP camera.json with the intrinsics and image size (default: LM-O's camera)", ""},
     {"width", "W", "image width (default 640; LM-O's K is scaled to it)", ""},
     {"height", "H", "image height (default 480)", ""}},
    run_synth};

}  // namespace rag6d::cli
