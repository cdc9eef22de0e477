// Renderer throughput at 640x480 on an LM-O model (run by hand):
//   build/bench/bench_render [MODELS_DIR] [ITERATIONS]
// MODELS_DIR defaults to the shared LM-O models. Prints renders per second for several output sets.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <string>

#include "render/renderer.h"

using namespace rag6d;

namespace {

double renders_per_second(Renderer& renderer, const Intrinsics& camera, const std::vector<RenderInstance>& scene,
                          const RenderOptions& options, int iterations) {
  renderer.render(camera, scene, options);  // warm-up: framebuffer allocation, shader JIT
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < iterations; ++i) renderer.render(camera, scene, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return iterations / seconds;
}

}  // namespace

int main(int argc, char** argv) {
  const std::string models = argc > 1 ? argv[1] : std::string(RAG6D_BENCH_SHARED_DATA) + "/lmo/models";
  const int iterations = argc > 2 ? std::atoi(argv[2]) : 100;
  const Intrinsics camera{572.4114, 573.57043, 325.2611, 242.04899, 640, 480};  // LM-O
  Renderer renderer;
  const int ids[] = {1, 5, 6, 8, 9, 10, 11, 12};
  std::vector<RenderInstance> all;
  const auto upload_start = std::chrono::steady_clock::now();
  size_t faces = 0;
  for (int k = 0; k < 8; ++k) {
    char name[32];
    std::snprintf(name, sizeof name, "/obj_%06d.ply", ids[k]);
    const Mesh mesh = load_mesh(models + name);
    faces += mesh.faces.size();
    Pose pose;
    pose.t = {(k % 4 - 1.5) * 120.0, (k / 4 - 0.5) * 150.0, 900.0};
    all.push_back({renderer.upload(mesh), pose, ids[k]});
  }
  const double upload_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - upload_start).count();
  std::printf("loaded and uploaded 8 LM-O models (%zu triangles) in %.2f s\n", faces, upload_s);

  // obj_000005 (watering can, 45666 triangles) alone, filling about a quarter of the image height.
  std::vector<RenderInstance> one = {all[1]};
  one[0].pose.t = {0, 0, 700};
  RenderOptions rgb_depth;
  rgb_depth.labels = false;
  RenderOptions depth_only = rgb_depth;
  depth_only.rgb = false;
  RenderOptions everything;
  everything.coords = everything.normals = true;
  std::printf("640x480, %d iterations each (renders per second):\n", iterations);
  std::printf("  obj 5, rgb + depth        %7.1f\n", renders_per_second(renderer, camera, one, rgb_depth, iterations));
  std::printf("  obj 5, depth only         %7.1f\n", renders_per_second(renderer, camera, one, depth_only, iterations));
  std::printf("  obj 5, all images         %7.1f\n", renders_per_second(renderer, camera, one, everything, iterations));
  std::printf("  8 objects, rgb + depth    %7.1f\n", renders_per_second(renderer, camera, all, rgb_depth, iterations));
  return 0;
}
