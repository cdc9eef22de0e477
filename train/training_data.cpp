#include "train/training_data.h"

#include <filesystem>

#include "bop/bop_camera.h"

namespace rag6d {

namespace {

InstanceFilter filter_of(const RunConfig& config, const std::map<int, ObjectModel>& models,
                         const bop::BopDataset& dataset) {
  InstanceFilter f;
  f.selected_objects.insert(config.dataset.obj_ids.begin(), config.dataset.obj_ids.end());
  for (const auto& entry : models) f.known_objects.insert(entry.first);
  f.min_visib_fract = config.dataset.min_visib_fract;
  f.min_px_count_visib = config.dataset.min_px_count_visib;
  if (std::filesystem::exists(dataset.camera_path())) {
    const Intrinsics k = bop::read_camera(dataset.camera_path()).intrinsics;
    f.image_size = std::array<int, 2>{k.width, k.height};
  }
  return f;
}

}  // namespace

LoaderOptions loader_options(const RunConfig& config, bool training) {
  LoaderOptions o;
  o.batch = config.train.batch;
  o.workers = config.train.workers;
  o.prefetch = std::max(4, 2 * o.workers);
  o.seed = config.train.seed;
  o.repeat = training;
  o.sample.crop_size = config.model.crop;
  o.sample.crop_scale = config.dataset.crop_scale;
  o.sample.n_pos = config.train.n_pos;
  o.sample.n_neg = config.train.n_neg;
  o.sample.augment = training && config.train.augment;
  o.sample.augmentation = config.train.augmentation;
  o.input_normalization = config.model.input_normalization;
  return o;
}

TrainingData open_training_data(const LoadedConfig& loaded) {
  const RunConfig& c = loaded.config;
  TrainingData data{bop::BopDataset(loaded.resolve(c.dataset.root)), c.dataset.train_split, {}, {}, {}};
  data.models = load_object_models(data.dataset.root() + "/" + c.dataset.models, c.dataset.obj_ids);
  data.index = build_instance_index(data.dataset, data.split, filter_of(c, data.models, data.dataset));
  data.instances = split_validation_images(data.index.instances, c.train.validation_images, c.train.seed);
  return data;
}

std::unique_ptr<DataLoader> training_loader(const TrainingData& data, const RunConfig& config, int64_t first_batch,
                                            int rank, int ranks) {
  LoaderOptions options = loader_options(config, true);
  options.first_batch = first_batch;
  options.rank = rank;
  options.ranks = ranks;
  return std::make_unique<DataLoader>(data.dataset, data.split, data.models, data.instances.train, options);
}

std::unique_ptr<DataLoader> validation_loader(const TrainingData& data, const RunConfig& config) {
  if (data.instances.validation.empty()) return nullptr;
  return std::make_unique<DataLoader>(data.dataset, data.split, data.models, data.instances.validation,
                                      loader_options(config, false));
}

}  // namespace rag6d
