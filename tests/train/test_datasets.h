#pragma once
// Test data from the built-in objects: their BOP models folder, and a tiny synthetic train split.
#include <filesystem>
#include <string>

#include "train/bop_dataset.h"
#include "train/bop_models_info.h"
#include "train/builtin_models_folder.h"
#include "train/instance_index.h"
#include "train/object_models.h"
#include "train/synth_dataset.h"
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

// The tiny train split with its models and the instances with at least 300 visible pixels (the
// crops are small), removed with the object. Tests share one per process: tiny_training_set().
struct TinyTrainingSet {
  std::filesystem::path root;
  bop::BopDataset data;
  std::map<int, ObjectModel> models;
  std::vector<TrainingInstance> instances;

  explicit TinyTrainingSet(const std::string& tag)
      : root(temp_dir(tag)), data(write_tiny_train_split(root, 1, 2)), models(load_object_models(data.models_dir(), {})) {
    InstanceFilter f;
    for (const auto& entry : models) f.known_objects.insert(entry.first);
    f.min_px_count_visib = 300;
    instances = build_instance_index(data, "train", f).instances;
  }
  ~TinyTrainingSet() { std::filesystem::remove_all(root); }
};

inline TinyTrainingSet& tiny_training_set() {
  static TinyTrainingSet set("tiny_training");  // written on first use (about a second)
  return set;
}

}  // namespace rag6d::test
