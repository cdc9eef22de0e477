#pragma once
// Batches of training samples, prepared ahead by worker threads (each with its own renderer) into a
// bounded buffer. Batch b holds the items at positions b * batch ... b * batch + batch - 1 of a stream
// that runs through the instances epoch after epoch, each epoch in a new order drawn from
// (seed, epoch); each item's randomness comes from (seed, epoch, position in the epoch). So the
// batches depend on the seed only, never on the number of workers or on timing. In data-parallel
// training (train/data_parallel.h) each of `ranks` processes builds only its shard of every batch,
// and together they build exactly the items one process would.
#include <condition_variable>
#include <cstdint>
#include <exception>
#include <map>
#include <mutex>
#include <optional>
#include <thread>
#include <vector>

#include "train/training_batch.h"

namespace rag6d {

// The items [begin, end) of each batch of `batch` items that process `rank` of `ranks` builds:
// contiguous, sizes differing by at most one, together the whole batch in order.
struct BatchShard {
  int begin = 0, end = 0;
};
BatchShard batch_shard(int batch, int rank, int ranks);

struct LoaderOptions {
  int batch = 32;
  int workers = 2;   // threads building batches (at least 1)
  int prefetch = 4;  // batches built ahead of the consumer (at least `workers`)
  uint64_t seed = 0;
  // true: an endless stream, reshuffled every epoch (training). false: one pass in index order, the
  // last batch possibly smaller, then next() returns nothing (validation).
  bool repeat = true;
  // The stream position of the first batch (a resumed training run starts at its step).
  int64_t first_batch = 0;
  int rank = 0, ranks = 1;  // build only batch_shard(batch, rank, ranks) of every batch
  SampleOptions sample;
  std::string input_normalization = "per_crop";  // model.input_normalization of the batches' images
};

struct LoaderStats {
  long batches = 0;
  long replaced = 0;  // repeat: items with nothing visible in the crop, replaced by another instance
  long dropped = 0;   // one pass: such items left out of their batch
};

class DataLoader {
 public:
  // `models` must outlive the loader. Throws when there are no instances or an option is invalid.
  DataLoader(bop::BopDataset dataset, std::string split, const std::map<int, ObjectModel>& models,
             std::vector<TrainingInstance> instances, LoaderOptions options);
  ~DataLoader();  // stops and joins the workers
  DataLoader(const DataLoader&) = delete;
  DataLoader& operator=(const DataLoader&) = delete;

  // The next batch in stream order; rethrows an error a worker hit while building it.
  std::optional<TrainingBatch> next();

  int64_t instances() const { return static_cast<int64_t>(instances_.size()); }
  int64_t batches_per_epoch() const;
  LoaderStats stats() const;

 private:
  struct Slot {
    std::optional<TrainingBatch> batch;  // empty when every item was dropped
    std::exception_ptr error;
    long replaced = 0, dropped = 0;
  };
  void work();
  const std::vector<int>& epoch_order(int64_t epoch, std::map<int64_t, std::vector<int>>& orders) const;
  void build_batch(int64_t b, TrainingSampleBuilder& builder, std::map<int64_t, std::vector<int>>& orders,
                   Slot& slot) const;

  const bop::BopDataset dataset_;
  const std::string split_;
  const std::map<int, ObjectModel>& models_;
  const std::vector<TrainingInstance> instances_;
  const LoaderOptions options_;

  mutable std::mutex mutex_;
  std::condition_variable ready_, space_;
  std::map<int64_t, Slot> slots_;  // built, not yet consumed, by batch index
  int64_t next_to_build_ = 0, next_to_consume_ = 0;
  bool stopping_ = false;
  LoaderStats stats_;
  std::vector<std::thread> workers_;
};

}  // namespace rag6d
