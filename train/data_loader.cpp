#include "train/data_loader.h"

#include <algorithm>
#include <numeric>
#include <random>
#include <stdexcept>

#include "core/random.h"

namespace rag6d {

namespace {

// derive_seed streams, so that orders, items and replacements never share random numbers.
constexpr uint64_t kOrderStream = 11, kItemStream = 12, kReplacementStream = 13;
// An instance whose crop shows nothing of the object (an empty or wrong mask file) is replaced by a
// random other one; this many failures in a row mean the data is broken, not unlucky.
constexpr int kMaxAttempts = 16;

}  // namespace

BatchShard batch_shard(int batch, int rank, int ranks) {
  const int64_t b = batch;
  return {static_cast<int>(b * rank / ranks), static_cast<int>(b * (rank + 1) / ranks)};
}

DataLoader::DataLoader(bop::BopDataset dataset, std::string split, const std::map<int, ObjectModel>& models,
                       std::vector<TrainingInstance> instances, LoaderOptions options)
    : dataset_(std::move(dataset)),
      split_(std::move(split)),
      models_(models),
      instances_(std::move(instances)),
      options_(std::move(options)) {
  if (instances_.empty()) throw std::invalid_argument("DataLoader: no training instances in " + split_);
  if (options_.batch < 1 || options_.workers < 1 || options_.prefetch < options_.workers || options_.first_batch < 0)
    throw std::invalid_argument("DataLoader: needs batch >= 1, workers >= 1, prefetch >= workers and first_batch >= 0");
  if (options_.ranks < 1 || options_.rank < 0 || options_.rank >= options_.ranks || options_.batch < options_.ranks)
    throw std::invalid_argument("DataLoader: needs 0 <= rank < ranks <= batch");
  next_to_build_ = next_to_consume_ = options_.first_batch;
  for (int i = 0; i < options_.workers; ++i) workers_.emplace_back([this] { work(); });
}

DataLoader::~DataLoader() {
  {
    std::lock_guard<std::mutex> lock(mutex_);
    stopping_ = true;
  }
  space_.notify_all();
  for (std::thread& t : workers_) t.join();
}

int64_t DataLoader::batches_per_epoch() const { return (instances() + options_.batch - 1) / options_.batch; }

LoaderStats DataLoader::stats() const {
  std::lock_guard<std::mutex> lock(mutex_);
  return stats_;
}

std::optional<TrainingBatch> DataLoader::next() {
  std::unique_lock<std::mutex> lock(mutex_);
  for (;;) {
    if (!options_.repeat && next_to_consume_ >= batches_per_epoch()) return std::nullopt;
    ready_.wait(lock, [&] { return slots_.count(next_to_consume_) > 0; });
    Slot slot = std::move(slots_.at(next_to_consume_));
    slots_.erase(next_to_consume_++);
    stats_.replaced += slot.replaced;
    stats_.dropped += slot.dropped;
    space_.notify_all();
    if (slot.error) std::rethrow_exception(slot.error);
    if (slot.batch) {
      ++stats_.batches;
      return std::move(slot.batch);
    }
    // one pass: every item of this batch was dropped; go on with the next
  }
}

void DataLoader::work() {
  std::optional<TrainingSampleBuilder> builder;  // created here: its GL context belongs to this thread
  std::map<int64_t, std::vector<int>> orders;    // instance order of the epochs this worker is in
  for (;;) {
    int64_t b = 0;
    {
      std::unique_lock<std::mutex> lock(mutex_);
      space_.wait(lock, [&] { return stopping_ || next_to_build_ < next_to_consume_ + options_.prefetch; });
      if (stopping_ || (!options_.repeat && next_to_build_ >= batches_per_epoch())) return;
      b = next_to_build_++;
    }
    Slot slot;
    try {
      if (!builder) builder.emplace(dataset_, split_, models_, options_.sample);
      build_batch(b, *builder, orders, slot);
    } catch (...) {
      slot.error = std::current_exception();
    }
    {
      std::lock_guard<std::mutex> lock(mutex_);
      slots_[b] = std::move(slot);
    }
    ready_.notify_all();
  }
}

const std::vector<int>& DataLoader::epoch_order(int64_t epoch, std::map<int64_t, std::vector<int>>& orders) const {
  auto it = orders.find(epoch);
  if (it != orders.end()) return it->second;
  orders.erase(orders.begin(), orders.lower_bound(epoch - 1));  // batches never go back more than one epoch
  std::vector<int>& order = orders[epoch];
  order.resize(instances_.size());
  std::iota(order.begin(), order.end(), 0);
  if (options_.repeat) {
    std::mt19937_64 rng(derive_seed(options_.seed, {kOrderStream, static_cast<uint64_t>(epoch)}));
    std::shuffle(order.begin(), order.end(), rng);
  }
  return order;
}

void DataLoader::build_batch(int64_t b, TrainingSampleBuilder& builder, std::map<int64_t, std::vector<int>>& orders,
                             Slot& slot) const {
  const int64_t n = instances();
  const BatchShard shard = batch_shard(options_.batch, options_.rank, options_.ranks);
  const int64_t begin = b * options_.batch + shard.begin;
  const int64_t end = options_.repeat ? b * options_.batch + shard.end : std::min(b * options_.batch + shard.end, n);
  std::vector<TrainingSample> samples;
  for (int64_t position = begin; position < end; ++position) {
    const uint64_t epoch = static_cast<uint64_t>(position / n), item = static_cast<uint64_t>(position % n);
    int index = epoch_order(static_cast<int64_t>(epoch), orders)[item];
    for (int attempt = 0;; ++attempt) {
      const uint64_t seed = derive_seed(options_.seed, {kItemStream, epoch, item, static_cast<uint64_t>(attempt)});
      if (std::optional<TrainingSample> s = builder.build(instances_[index], seed)) {
        samples.push_back(std::move(*s));
        break;
      }
      if (!options_.repeat) {
        ++slot.dropped;
        break;
      }
      ++slot.replaced;
      if (attempt + 1 == kMaxAttempts) {
        const TrainingInstance& i = instances_[index];
        throw std::runtime_error(dataset_.scene_dir(split_, i.scene_id) + ": " + std::to_string(kMaxAttempts) +
                                 " crops in a row showed nothing of their object (last: image " +
                                 std::to_string(i.im_id) + ", gt " + std::to_string(i.gt_id) +
                                 "); are the mask_visib files and poses consistent?");
      }
      index = static_cast<int>(
          derive_seed(options_.seed, {kReplacementStream, epoch, item, static_cast<uint64_t>(attempt)}) % n);
    }
  }
  if (samples.empty()) return;
  slot.batch = collate(std::move(samples), options_.input_normalization);
  slot.batch->index = b;
  slot.batch->first_position = begin;
}

}  // namespace rag6d
