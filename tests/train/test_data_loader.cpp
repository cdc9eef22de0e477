#include <catch2/catch.hpp>

#include <filesystem>
#include <memory>
#include <set>

#include "bop/bop_images.h"
#include "bop/json_file.h"
#include "core/ops.h"
#include "test_data.h"
#include "train/data_loader.h"
#include "train/test_datasets.h"
#include "train/training_data.h"

using namespace rag6d;
namespace fs = std::filesystem;

namespace {

LoaderOptions options(int workers, bool repeat = true) {
  LoaderOptions o;
  o.batch = 3;
  o.workers = workers;
  o.prefetch = 4;
  o.seed = 21;
  o.repeat = repeat;
  o.sample.crop_size = 32;
  o.sample.n_pos = 64;
  o.sample.n_neg = 32;
  o.sample.augment = repeat;
  return o;
}

std::string key(const TrainingInstance& i) {
  return std::to_string(i.scene_id) + "/" + std::to_string(i.im_id) + "/" + std::to_string(i.gt_id);
}

}  // namespace

TEST_CASE("batches have the network's layout") {
  test::TinyTrainingSet& f = test::tiny_training_set();
  DataLoader loader(f.data, "train", f.models, f.instances, options(1));
  const TrainingBatch batch = *loader.next();
  CHECK(batch.index == 0);
  CHECK(batch.images.shape() == Shape{3, 3, 32, 32});
  CHECK(batch.masks.shape() == Shape{3, 1, 32, 32});
  REQUIRE(batch.size() == 3);
  REQUIRE(batch.samples.size() == 3);
  REQUIRE(batch.crops.size() == 3);
  for (int64_t i = 0; i < 3; ++i) {
    CHECK(batch.obj_ids[i] == batch.instances[i].obj_id);
    CHECK(batch.samples[i].positive_coords.shape() == Shape{64, 3});
    CHECK(batch.crops[i].intrinsics.width == 32);
    // every sampled pixel is inside the item's mask
    for (int64_t p : batch.samples[i].pixels) CHECK(batch.masks.at({i, 0, p / 32, p % 32}) == 1);
  }
  const std::vector<float> masks = batch.masks.to_floats();
  CHECK(std::set<float>(masks.begin(), masks.end()) == std::set<float>{0, 1});
  // per_crop normalisation (the default): every channel of every crop has mean 0 and std 1
  for (int64_t i = 0; i < 3; ++i)
    for (int64_t c = 0; c < 3; ++c) {
      const std::vector<float> plane = batch.images.select(0, i).select(0, c).contiguous().to_floats();
      double sum = 0, sum_sq = 0;
      for (float v : plane) sum += v, sum_sq += double(v) * v;
      CHECK(sum / plane.size() == Approx(0).margin(1e-4));
      CHECK(sum_sq / plane.size() == Approx(1).epsilon(1e-3));
    }
}

TEST_CASE("the batches for a seed are the same with 1 and 2 workers") {
  test::TinyTrainingSet& f = test::tiny_training_set();
  DataLoader one(f.data, "train", f.models, f.instances, options(1));
  DataLoader two(f.data, "train", f.models, f.instances, options(2));
  LoaderOptions other_seed = options(2);
  other_seed.seed = 22;
  DataLoader other(f.data, "train", f.models, f.instances, other_seed);
  bool any_difference = false;
  for (int b = 0; b < 4; ++b) {
    const TrainingBatch x = *one.next(), y = *two.next(), z = *other.next();
    INFO("batch " << b);
    CHECK(x.index == y.index);
    CHECK(x.images.to_floats() == y.images.to_floats());
    CHECK(x.masks.to_floats() == y.masks.to_floats());
    for (size_t i = 0; i < x.samples.size(); ++i) {
      CHECK(key(x.instances[i]) == key(y.instances[i]));
      CHECK(x.samples[i].pixels == y.samples[i].pixels);
      CHECK(x.samples[i].positive_coords.to_floats() == y.samples[i].positive_coords.to_floats());
      CHECK(x.samples[i].negative_coords.to_floats() == y.samples[i].negative_coords.to_floats());
    }
    any_difference |= x.images.to_floats() != z.images.to_floats();
  }
  CHECK(any_difference);
}

TEST_CASE("every epoch visits each instance once, in a new order") {
  test::TinyTrainingSet& f = test::tiny_training_set();
  const size_t n = f.instances.size();
  REQUIRE(n >= 5);
  LoaderOptions o = options(2);
  o.batch = static_cast<int>(n);  // one batch per epoch
  DataLoader loader(f.data, "train", f.models, f.instances, o);
  const TrainingBatch epoch0 = *loader.next(), epoch1 = *loader.next();
  std::vector<std::string> first, second;
  for (const TrainingInstance& i : epoch0.instances) first.push_back(key(i));
  for (const TrainingInstance& i : epoch1.instances) second.push_back(key(i));
  CHECK(std::set<std::string>(first.begin(), first.end()).size() == n);
  CHECK(std::set<std::string>(second.begin(), second.end()).size() == n);
  CHECK(first != second);
}

TEST_CASE("one pass in index order ends with a smaller batch, and empty masks are dropped and counted") {
  test::TinyTrainingSet& f = test::tiny_training_set();
  const fs::path copy = f.root / "one_empty_mask";
  fs::copy(f.data.root(), copy, fs::copy_options::recursive);
  const bop::BopDataset broken(copy.string());
  const TrainingInstance& emptied = f.instances[1];
  bop::write_mask(broken.mask_path("train", emptied.scene_id, emptied.im_id, emptied.gt_id, true),
                  cv::Mat::zeros(240, 320, CV_8U));

  DataLoader pass(broken, "train", f.models, f.instances, options(2, false));
  CHECK(pass.batches_per_epoch() == static_cast<int64_t>((f.instances.size() + 2) / 3));
  std::vector<std::string> seen;
  while (std::optional<TrainingBatch> batch = pass.next())
    for (const TrainingInstance& i : batch->instances) seen.push_back(key(i));
  std::vector<std::string> expected;
  for (const TrainingInstance& i : f.instances)
    if (key(i) != key(emptied)) expected.push_back(key(i));
  CHECK(seen == expected);
  CHECK(pass.stats().dropped == 1);
  CHECK(pass.stats().batches == pass.batches_per_epoch());

  SECTION("training replaces such an instance with another, and counts it") {
    LoaderOptions o = options(1);
    o.batch = static_cast<int>(f.instances.size());
    DataLoader endless(broken, "train", f.models, f.instances, o);
    const TrainingBatch batch = *endless.next();
    CHECK(batch.size() == o.batch);
    for (const TrainingInstance& i : batch.instances) CHECK(key(i) != key(emptied));
    CHECK(endless.stats().replaced >= 1);
  }
}

TEST_CASE("a missing image is reported by next(), naming the file") {
  test::TinyTrainingSet& f = test::tiny_training_set();
  std::vector<TrainingInstance> wrong = {f.instances[0]};
  wrong[0].im_id = 77;
  DataLoader loader(f.data, "train", f.models, wrong, options(1));
  CHECK_THROWS_WITH(loader.next(), Catch::Contains("000077"));
}

TEST_CASE("a run config opens its training data: the index, held-out images and both loaders") {
  test::TinyTrainingSet& f = test::tiny_training_set();
  const fs::path config = f.root / "run.json";
  bop::write_text_file_atomic(config.string(), R"({
    "dataset": {"root": "data", "min_px_count_visib": 300},
    "model": {"crop": 56},
    "train": {"batch": 2, "n_pos": 16, "n_neg": 8, "workers": 2, "validation_images": 1, "seed": 5}
  })");
  const LoadedConfig loaded = load_run_config(config.string());
  const TrainingData data = open_training_data(loaded);
  CHECK(data.index.instances.size() == f.instances.size());
  CHECK(data.instances.train.size() + data.instances.validation.size() == f.instances.size());
  REQUIRE(!data.instances.validation.empty());
  const std::unique_ptr<DataLoader> train = training_loader(data, loaded.config);
  const TrainingBatch batch = *train->next();
  CHECK(batch.images.shape() == Shape{2, 3, 56, 56});
  CHECK(batch.samples[0].negative_coords.shape() == Shape{8, 3});
  const std::unique_ptr<DataLoader> validation = validation_loader(data, loaded.config);
  size_t seen = 0;
  while (std::optional<TrainingBatch> b = validation->next()) seen += b->instances.size();
  CHECK(seen == data.instances.validation.size());

  SECTION("without held-out images there is no validation loader") {
    RunConfig no_validation = loaded.config;
    no_validation.train.validation_images = 0;
    CHECK(validation_loader(TrainingData{data.dataset, data.split, data.models, data.index,
                                         split_validation_images(data.index.instances, 0, 5)},
                            no_validation) == nullptr);
  }
}

TEST_CASE("data-parallel shards of a batch together are the batch one process builds") {
  CHECK(batch_shard(7, 0, 3).begin == 0);
  CHECK(batch_shard(7, 0, 3).end == 2);
  CHECK(batch_shard(7, 1, 3).end == 4);
  CHECK(batch_shard(7, 2, 3).end == 7);
  test::TinyTrainingSet& f = test::tiny_training_set();
  DataLoader whole(f.data, "train", f.models, f.instances, options(1));
  std::vector<std::unique_ptr<DataLoader>> shards;
  for (int rank = 0; rank < 2; ++rank) {
    LoaderOptions o = options(1);
    o.rank = rank;
    o.ranks = 2;
    shards.push_back(std::make_unique<DataLoader>(f.data, "train", f.models, f.instances, o));
  }
  for (int b = 0; b < 3; ++b) {
    INFO("batch " << b);
    const TrainingBatch x = *whole.next(), s0 = *shards[0]->next(), s1 = *shards[1]->next();
    REQUIRE(s0.size() == 1);  // a batch of 3: items [0, 1) and [1, 3)
    REQUIRE(s1.size() == 2);
    CHECK(s0.first_position == x.first_position);
    CHECK(s1.first_position == x.first_position + 1);
    CHECK(cat({s0.images, s1.images}, 0).to_floats() == x.images.to_floats());
    CHECK(cat({s0.masks, s1.masks}, 0).to_floats() == x.masks.to_floats());
    CHECK(key(s0.instances[0]) == key(x.instances[0]));
    for (int i = 0; i < 2; ++i) {
      CHECK(key(s1.instances[i]) == key(x.instances[i + 1]));
      CHECK(s1.samples[i].pixels == x.samples[i + 1].pixels);
    }
  }
  LoaderOptions too_many = options(1);
  too_many.ranks = 4;
  CHECK_THROWS_WITH(DataLoader(f.data, "train", f.models, f.instances, too_many),
                    Catch::Contains("rank < ranks <= batch"));
}
