// Cost of the training-crop augmentation and of the input normalisation (run by hand):
//   build/bench/bench_augment [--crops N]
// CPU ms per crop (process CPU time: the steadier number on a shared machine) of augment_crop with
// the default train.augmentation and of each switch alone at probability 1, for crops of 64, 112 and
// 224 px (tiny.json / cpu.json / paper.json), on a textured test crop; and of image_tensor's two
// model.input_normalization modes.
#include <opencv2/imgproc.hpp>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "bench/timing.h"
#include "train/augment.h"
#include "train/training_batch.h"

using namespace rag6d;

namespace {

cv::Mat textured_crop(int size) {
  cv::Mat coarse(8, 8, CV_32FC3), crop, grain(size, size, CV_32FC3);
  cv::RNG rng(3);
  rng.fill(coarse, cv::RNG::UNIFORM, 0.1, 0.9);
  cv::resize(coarse, crop, cv::Size(size, size), 0, 0, cv::INTER_CUBIC);
  rng.fill(grain, cv::RNG::NORMAL, 0.0, 0.05);
  return crop + grain;
}

// CPU ms per crop of `crops` augmentations, each with its own seed.
double ms_per_crop(const cv::Mat& crop, const AugmentConfig& config, int crops) {
  return bench::time_runs(1, 3,
                          [&] {
                            for (int i = 0; i < crops; ++i) {
                              cv::Mat image = crop.clone();
                              Generator g(i);
                              augment_crop(image, config, g);
                            }
                          })
             .cpu_ms /
         crops;
}

}  // namespace

int main(int argc, char** argv) {
  int crops = 200;
  if (argc == 3 && std::string(argv[1]) == "--crops") crops = std::atoi(argv[2]);
  if (crops < 1 || (argc != 1 && argc != 3)) {
    std::fprintf(stderr, "usage: bench_augment [--crops N]\n");
    return 2;
  }
  AugmentConfig none;
  for (const auto& [key, probability] : augment_probabilities()) none.*probability = 0;
  std::printf("CPU ms per crop, %d crops\n%-28s %8s %8s %8s\n", crops, "augmentation", "64 px", "112 px", "224 px");
  auto row = [&](const char* name, const AugmentConfig& config) {
    std::printf("%-28s", name);
    for (int size : {64, 112, 224}) std::printf(" %8.3f", ms_per_crop(textured_crop(size), config, crops));
    std::printf("\n");
  };
  row("defaults", AugmentConfig{});
  row("none (copy only)", none);
  for (const auto& [key, probability] : augment_probabilities()) {
    AugmentConfig one = none;
    one.*probability = 1;
    row(key, one);
  }
  for (const char* mode : {"imagenet", "per_crop"}) {
    std::printf("image_tensor %-15s", mode);
    for (int size : {64, 112, 224}) {
      const std::vector<cv::Mat> batch(16, textured_crop(size));
      std::printf(" %8.3f", bench::time_runs(1, 5, [&] { image_tensor(batch, mode); }).cpu_ms / 16);
    }
    std::printf("\n");
  }
  return 0;
}
