// Training-data throughput (run by hand): batches per second of the data loader for the crop size,
// batch size and sample counts of each run config, with 1 and 2 worker threads.
//   build/bench/bench_data DATASET CONFIG... [--batches N] [--grid IMAGE]
// --grid writes the first augmented batch of the last config: the crops over their visible masks.
// DATASET: a BOP folder with models/ and a train split, e.g.
//   rag6d synth --models ../shared/data/lmo/models --out /tmp/lmo_synth --scenes 1 --images 30
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>
#include <vector>

#include "apps/program_environment.h"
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

// Crops side by side (8 per row), RGB with the visible mask's outline and the sampled pixels.
void write_grid(const std::string& path, const TrainingBatch& batch) {
  const int size = static_cast<int>(batch.masks.size(2)), per_row = 8, n = static_cast<int>(batch.size());
  const int scale = std::max(1, 128 / size), cell = size * scale;
  cv::Mat grid(((n + per_row - 1) / per_row) * cell, std::min(n, per_row) * cell, CV_8UC3, cv::Scalar::all(0));
  const std::vector<float> images = batch.images.to_floats(), masks = batch.masks.to_floats();
  const float mean[3] = {0.485f, 0.456f, 0.406f}, stddev[3] = {0.229f, 0.224f, 0.225f};
  for (int i = 0; i < n; ++i) {
    cv::Mat crop(size, size, CV_8UC3), mask(size, size, CV_8U);
    for (int y = 0; y < size; ++y)
      for (int x = 0; x < size; ++x) {
        const size_t at = static_cast<size_t>(y) * size + x;
        for (int c = 0; c < 3; ++c)  // undo the ImageNet normalisation, RGB to BGR
          crop.at<cv::Vec3b>(y, x)[2 - c] = cv::saturate_cast<uint8_t>(
              255 * (images[(static_cast<size_t>(i) * 3 + c) * size * size + at] * stddev[c] + mean[c]));
        mask.at<uint8_t>(y, x) = masks[static_cast<size_t>(i) * size * size + at] > 0 ? 255 : 0;
      }
    cv::resize(crop, crop, cv::Size(cell, cell), 0, 0, cv::INTER_NEAREST);
    cv::resize(mask, mask, cv::Size(cell, cell), 0, 0, cv::INTER_NEAREST);
    std::vector<std::vector<cv::Point>> contours;
    cv::findContours(mask, contours, cv::RETR_EXTERNAL, cv::CHAIN_APPROX_NONE);
    cv::drawContours(crop, contours, -1, cv::Scalar(0, 255, 0), 1);
    for (size_t k = 0; k < batch.samples[i].pixels.size(); k += 16) {
      const int64_t p = batch.samples[i].pixels[k];
      cv::circle(
          crop,
          cv::Point(static_cast<int>(p % size) * scale + scale / 2, static_cast<int>(p / size) * scale + scale / 2), 1,
          cv::Scalar(0, 0, 255), cv::FILLED);
    }
    crop.copyTo(grid(cv::Rect((i % per_row) * cell, (i / per_row) * cell, cell, cell)));
  }
  if (!cv::imwrite(path, grid)) throw std::runtime_error(path + ": cannot write the image");
  std::printf("wrote %s\n", path.c_str());
}

int run(int argc, char** argv) {
  std::vector<std::string> configs;
  int batches = 10;
  std::string grid;
  for (int i = 2; i < argc; ++i) {
    if (std::string(argv[i]) == "--batches" && i + 1 < argc)
      batches = std::atoi(argv[++i]);
    else if (std::string(argv[i]) == "--grid" && i + 1 < argc)
      grid = argv[++i];
    else
      configs.push_back(argv[i]);
  }
  if (argc < 3 || configs.empty() || batches < 1) {
    std::fprintf(stderr, "usage: bench_data DATASET CONFIG... [--batches N] [--grid IMAGE]\n");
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
    if (!grid.empty() && path == configs.back()) {
      LoaderOptions o = loader_options(config, true);
      o.batch = 16;
      o.sample.augment = true;
      o.input_normalization = "imagenet";  // the grid undoes it
      write_grid(grid, *DataLoader(data, "train", models, index.instances, o).next());
    }
  }
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  apply_program_settings(read_program_environment());  // RAG6D_THREADS, RAG6D_QUIET
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_data: %s\n", e.what());
    return 1;
  }
}
