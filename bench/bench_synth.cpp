// Throughput of `rag6d synth` at 640x480 (LM-O's camera): images per second, with one worker and with
// every thread, including rendering, GT info and writing the files.
//   bench_synth [MODELS_DIR] [IMAGES_PER_SCENE]     (default: the built-in objects, 20)
#include <unistd.h>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <string>

#include "apps/program_environment.h"
#include "core/parallel.h"
#include "synth/builtin_models_folder.h"
#include "synth/synth_dataset.h"

namespace fs = std::filesystem;
using namespace rag6d;

namespace {

void run(const std::string& models, const fs::path& out, int threads, int images) {
  SynthOptions o;
  o.models_dir = models;
  o.out_dir = out.string();
  o.scenes = threads;  // one scene per worker
  o.images_per_scene = images;
  o.threads = threads;
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  const SynthReport r = generate_synthetic_dataset(o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  // CPU time too: on a shared machine the wall time depends on the other jobs (llvmpipe's threads included)
  const double cpu = static_cast<double>(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  std::printf("%d worker(s): %ld images in %.1f s = %.2f images/s; %.0f ms CPU per image (all threads, with loading)\n",
              threads, r.images_rendered, seconds, r.images_rendered / seconds, 1000 * cpu / r.images_rendered);
}

}  // namespace

int main(int argc, char** argv) {
  ProgramSettings settings = read_program_environment();  // RAG6D_THREADS
  settings.quiet = true;
  apply_program_settings(settings);
  const fs::path root = fs::temp_directory_path() / ("rag6d_bench_synth_" + std::to_string(getpid()));
  std::string models = argc > 1 && *argv[1] ? argv[1] : "";
  if (models.empty()) {
    models = (root / "models").string();
    write_builtin_models(models);
  }
  const int images = argc > 2 ? std::atoi(argv[2]) : 20;
  std::printf("synth at 640x480, models %s, %d images per scene\n", models.c_str(), images);
  run(models, root / "one", 1, images);
  if (num_threads() > 1) run(models, root / "all", num_threads(), images);
  fs::remove_all(root);
  return 0;
}
