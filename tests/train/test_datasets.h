#pragma once
// Training test data: the tiny synthetic train split with its models and instances.
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include "bop/bop_dataset.h"
#include "synth/synth_datasets.h"
#include "train/instance_index.h"
#include "train/object_models.h"

namespace rag6d::test {

// The tiny train split with its models and the instances with at least 300 visible pixels (the
// crops are small), removed with the object. Tests share one per process: tiny_training_set().
struct TinyTrainingSet {
  std::filesystem::path root;
  bop::BopDataset data;
  std::map<int, ObjectModel> models;
  std::vector<TrainingInstance> instances;

  explicit TinyTrainingSet(const std::string& tag)
      : root(temp_dir(tag)),
        data(write_tiny_train_split(root, 1, 2)),
        models(load_object_models(data.models_dir(), {})) {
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
