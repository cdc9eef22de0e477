// Training-data throughput (run by hand): batches per second of the data loader for the crop size,
// batch size and sample counts of each run config, with 1 and 2 worker threads.
//   build/bench/bench_data DATASET CONFIG... [--batches N]
// DATASET: a BOP folder with models/ and a train split, e.g.
//   rag6d synth --models ../shared/data/lmo/models --out /tmp/lmo_synth --scenes 1 --images 30
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "train/training_data.h"

using namespace rag6d;

namespace {

void measure(const bop::BopDataset& data, const std::map<int, ObjectModel>& models,
             const std::vector<TrainingInstance>& instances, const RunConfig& config, int workers, bool augment,
             int batches) {
  LoaderOptions o = loader_options(config, true);
  o.workers = workers;
  o.prefetch = std::max(4, 2 * workers);
  o.sample.augment = augment;
  DataLoader loader(data, "train", models, instances, o);
  loader.next();  // warm-up: renderer contexts, mesh uploads
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  for (int b = 0; b < batches; ++b) loader.next();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const double cpu = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  std::printf("  crop %3d  batch %2d  workers %d  augment %d  %6.2f batches/s  %7.1f samples/s  %6.2f CPU ms/sample\n",
              o.sample.crop_size, o.batch, workers, augment, batches / seconds, batches * o.batch / seconds,
              1000 * cpu / (batches * o.batch));
}

int run(int argc, char** argv) {
  std::vector<std::string> configs;
  int batches = 10;
  for (int i = 2; i < argc; ++i) {
    if (std::string(argv[i]) == "--batches" && i + 1 < argc) batches = std::atoi(argv[++i]);
    else configs.push_back(argv[i]);
  }
  if (argc < 3 || configs.empty() || batches < 1) {
    std::fprintf(stderr, "usage: bench_data DATASET CONFIG... [--batches N]\n");
    return 2;
  }
  const bop::BopDataset data(argv[1]);
  const std::map<int, ObjectModel> models = load_object_models(data.models_dir(), {});
  InstanceFilter filter;
  for (const auto& entry : models) filter.known_objects.insert(entry.first);
  const InstanceIndex index = build_instance_index(data, "train", filter);
  std::printf("%s: %s\n", argv[1], describe(index).c_str());
  for (const std::string& path : configs) {
    const RunConfig config = load_run_config(path).config;
    std::printf("%s\n", path.c_str());
    for (bool augment : {false, true})
      for (int workers : {1, 2}) measure(data, models, index.instances, config, workers, augment, batches);
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_data: %s\n", e.what());
    return 1;
  }
}
