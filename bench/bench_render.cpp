// Renderer throughput on LM-O models, at 640x480 and at a 64x64 training crop (run by hand):
//   build/bench/bench_render [MODELS_DIR] [ITERATIONS]
// MODELS_DIR defaults to the shared LM-O models. Prints renders per second and CPU time per render.
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <string>

#include "apps/program_environment.h"
#include "render/mesh_geometry.h"
#include "render/mesh_simplification.h"
#include "render/renderer.h"

using namespace rag6d;

namespace {

// Prints renders per second (wall clock) and CPU milliseconds per render (all threads: on a
// shared machine the CPU time is the steadier number).
void measure(const char* name, Renderer& renderer, const Intrinsics& camera, const std::vector<RenderInstance>& scene,
             const RenderOptions& options, int iterations) {
  renderer.render(camera, scene, options);  // warm-up: framebuffer allocation, shader JIT
  const auto start = std::chrono::steady_clock::now();
  const std::clock_t cpu_start = std::clock();
  for (int i = 0; i < iterations; ++i) renderer.render(camera, scene, options);
  const double cpu = double(std::clock() - cpu_start) / CLOCKS_PER_SEC;
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("  %-28s %8.1f %10.1f\n", name, iterations / seconds, 1000 * cpu / iterations);
}

int run(int argc, char** argv) {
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
  std::printf("%s\n", renderer.backend().c_str());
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
  std::printf("640x480, %d iterations each:\n  %-28s %8s %10s\n", iterations, "case", "renders/s", "CPU ms");
  measure("obj 5, rgb + depth", renderer, camera, one, rgb_depth, iterations);
  measure("obj 5, depth only", renderer, camera, one, depth_only, iterations);
  measure("obj 5, all images", renderer, camera, one, everything, iterations);
  measure("8 objects, rgb + depth", renderer, camera, all, rgb_depth, iterations);

  // A training sample's ground truth: the object's coordinates and depth in its 64 x 64 crop (the
  // window of the object at 700 mm, 160 px wide, scaled down 2.5x), from the full mesh and from the
  // mesh simplified to a twentieth of a crop pixel as train/training_sample.cpp renders it.
  Intrinsics crop = camera;
  const double scale = 64.0 / 160.0;
  crop.fx *= scale, crop.fy *= scale;
  crop.cx = crop.cy = 32;
  crop.width = crop.height = 64;
  RenderOptions coords_depth;
  coords_depth.rgb = coords_depth.labels = false;
  coords_depth.coords = true;
  std::printf("64x64 crop, %d iterations each:\n", iterations);
  measure("obj 5, coords + depth", renderer, crop, one, coords_depth, iterations);
  const Mesh mesh5 = load_mesh(models + "/obj_000005.ply");
  const double pixel_mm = 1.2 * diameter(mesh5.vertices) / 64;
  const SimplifiedMesh simplified = simplify_mesh(mesh5, pixel_mm / 20);
  std::vector<RenderInstance> one_simplified = one;
  one_simplified[0].mesh = renderer.upload(simplified.mesh);
  std::printf("  (simplified to %.2f mm: %zu of %zu triangles, error %.3f mm)\n", pixel_mm / 20,
              simplified.mesh.faces.size(), mesh5.faces.size(), simplified.error);
  measure("obj 5 simplified", renderer, crop, one_simplified, coords_depth, iterations);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  apply_program_settings(read_program_environment());  // RAG6D_THREADS, RAG6D_QUIET
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "bench_render: %s\n", e.what());
    return 1;
  }
}
