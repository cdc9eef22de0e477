#pragma once
// Synthetic test data from the built-in objects: their BOP models folder, and a tiny train split.
#include <filesystem>
#include <string>

#include "synth/builtin_models_folder.h"
#include "synth/synth_dataset.h"
#include "test_data.h"

namespace rag6d::test {

// The built-in objects at a coarse resolution, written as ROOT/models; returns that folder.
inline std::string write_builtin_models(const std::filesystem::path& root, int resolution = 10) {
  const std::string models = (root / "models").string();
  rag6d::write_builtin_models(models, resolution);
  return models;
}

// `rag6d synth` output at 320 x 240: ROOT/data/train with `scenes` x `images` images of 4 objects.
inline std::string write_tiny_train_split(const std::filesystem::path& root, int scenes = 2, int images = 3) {
  SynthOptions o;
  o.models_dir = write_builtin_models(root / "objects");
  o.out_dir = (root / "data").string();
  o.split = "train";
  o.scenes = scenes;
  o.images_per_scene = images;
  o.seed = 3;
  o.threads = 2;
  o.camera = {286.2, 287.1, 162.4, 120.8, 320, 240};
  o.image.objects_per_image = 4;
  generate_synthetic_dataset(o);
  return o.out_dir;
}

}  // namespace rag6d::test
