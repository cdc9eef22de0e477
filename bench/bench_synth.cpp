// Throughput of `rag6d synth` at 640x480 (LM-O's camera): images per second, with one worker and with
// every thread, including rendering, GT info and writing the files.
//   bench_synth [MODELS_DIR] [IMAGES_PER_SCENE]     (default: the built-in objects, 20)
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <unistd.h>

#include "core/parallel.h"
#include "render/ply_writer.h"
#include "train/bop_dataset.h"
#include "train/bop_models_info.h"
#include "train/builtin_objects.h"
#include "train/synth_dataset.h"

namespace fs = std::filesystem;
using namespace rag6d;

namespace {

std::string write_builtin_models(const fs::path& dir) {
  fs::create_directories(dir);
  bop::ModelsInfo info;
  for (const BuiltinObject& obj : builtin_objects()) {
    save_ply((dir / ("obj_" + bop::six_digits(obj.id) + ".ply")).string(), obj.mesh);
    info[obj.id] = bop::compute_model_info(obj.mesh.vertices);
  }
  bop::write_models_info((dir / "models_info.json").string(), info);
  return dir.string();
}

void run(const std::string& models, const fs::path& out, int threads, int images) {
  SynthOptions o;
  o.models_dir = models;
  o.out_dir = out.string();
  o.scenes = threads;  // one scene per worker
  o.images_per_scene = images;
  o.threads = threads;
  const auto start = std::chrono::steady_clock::now();
  const SynthReport r = generate_synthetic_dataset(o);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%d worker(s): %ld images in %.1f s = %.2f images/s (%.0f ms per image per worker)\n", threads,
              r.images_rendered, seconds, r.images_rendered / seconds, 1000 * seconds * threads / r.images_rendered);
}

}  // namespace

int main(int argc, char** argv) {
  setenv("RAG6D_QUIET", "1", 1);
  const fs::path root = fs::temp_directory_path() / ("rag6d_bench_synth_" + std::to_string(getpid()));
  const std::string models = argc > 1 ? argv[1] : write_builtin_models(root / "models");
  const int images = argc > 2 ? std::atoi(argv[2]) : 20;
  std::printf("synth at 640x480, models %s, %d images per scene\n", models.c_str(), images);
  run(models, root / "one", 1, images);
  if (num_threads() > 1) run(models, root / "all", num_threads(), images);
  fs::remove_all(root);
  return 0;
}
