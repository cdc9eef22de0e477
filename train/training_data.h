#pragma once
// Everything a run config says about its training data, opened once: the models, the instance index
// of the train split (with the skip counts for the log), the held-out validation images, and loaders
// over both parts.
#include <map>
#include <memory>
#include <string>

#include "train/data_loader.h"
#include "train/instance_index.h"
#include "train/object_models.h"
#include "train/run_config.h"

namespace rag6d {

struct TrainingData {
  bop::BopDataset dataset;
  std::string split;
  std::map<int, ObjectModel> models;
  InstanceIndex index;      // every usable instance of the split
  InstanceSplit instances;  // index.instances without / with the train.validation_images held out
};

// Throws naming the file or key at fault (missing split, models_info without a configured object, ...).
TrainingData open_training_data(const LoadedConfig& config);

// The loader options a config asks for: training (endless, reshuffled, augmented when train.augment)
// or validation (one pass, centred crops).
LoaderOptions loader_options(const RunConfig& config, bool training);

// Training: endless, reshuffled, augmented when train.augment. Validation: one pass, centred crops;
// nullptr when no image is held out (train.validation_images = 0). `data` must outlive the loader.
// `first_batch`: the stream position to start at (the step of a resumed run); rank of ranks: the
// shard of every batch this data-parallel process trains on.
std::unique_ptr<DataLoader> training_loader(const TrainingData& data, const RunConfig& config, int64_t first_batch = 0,
                                            int rank = 0, int ranks = 1);
std::unique_ptr<DataLoader> validation_loader(const TrainingData& data, const RunConfig& config);

}  // namespace rag6d
