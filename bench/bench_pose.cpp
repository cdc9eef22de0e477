// Pose estimation speed: ms per object for SurfEmb-style estimation (10000 hypotheses drawn, 1000
// scored) on a 74 x 74 query image with M = 20000 keys, and OpenCV's PnP-RANSAC on the dense
// arg-max correspondences of the same inputs. Inputs are the synthetic box scene of the tests
// (50% outlier pixels). Usage: bench_pose [embedding_dim=64] [repeats=3]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <ctime>

#include "apps/program_environment.h"
#include "core/parallel.h"
#include "pose/estimate_pose.h"
#include "pose/pnp_ransac.h"
#include "tests/pose/synthetic_scene.h"

using namespace rag6d;

namespace {

double now_ms() {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now().time_since_epoch()).count();
}
// Process CPU time over all threads: on a shared machine it shows the work even when wall time
// includes waiting for a core.
double cpu_ms() { return 1000.0 * double(std::clock()) / CLOCKS_PER_SEC; }

}  // namespace

int main(int argc, char** argv) {
  apply_program_settings(read_program_environment());  // RAG6D_THREADS, RAG6D_QUIET
  const int dim = argc > 1 ? std::atoi(argv[1]) : 64;
  const int repeats = argc > 2 ? std::atoi(argv[2]) : 3;
  test::SceneOptions options;
  options.outlier_fraction = 0.5;
  options.camera = {210, 210, 36.5, 37.0, 74, 74};
  options.key_count = 20000;
  options.embedding_dim = dim;
  const test::SyntheticScene scene = test::make_scene(options);
  const Intrinsics& camera = scene.camera;
  std::printf("threads %d, image %d x %d, M = %d keys, E = %d, 10000 hypotheses, 1000 scored\n", rag6d::num_threads(),
              camera.width, camera.height, scene.object.size(), dim);

  for (int r = 0; r < repeats; ++r) {
    const double start = now_ms(), start_cpu = cpu_ms();
    const PoseEstimate e = estimate_pose(scene.query, scene.object, scene.camera);
    const double total = now_ms() - start, cpu = cpu_ms() - start_cpu;
    std::printf(
        "estimate_pose: %.1f ms wall, %.1f ms CPU (distribution %.1f, sampling %.1f, P3P %.1f, scoring %.1f, "
        "refinement %.1f); error %.2f deg %.2f mm, %d valid hypotheses\n",
        total, cpu, e.timings.distribution_ms, e.timings.sampling_ms, e.timings.p3p_ms, e.timings.scoring_ms,
        e.timings.refinement_ms,
        test::rotation_error_deg(e.pose, scene.truth), test::translation_error_mm(e.pose, scene.truth), e.counts.valid);
  }

  for (int r = 0; r < repeats; ++r) {
    const double start = now_ms(), start_cpu = cpu_ms();
    const CorrespondenceDistribution distribution(scene.query, scene.object.keys);
    const std::vector<Correspondence> matches = distribution.most_likely_keys(distribution.mask_pixels(0.5f));
    std::vector<Eigen::Vector2d> pixels;
    std::vector<Eigen::Vector3d> points;
    for (const Correspondence& c : matches) {
      pixels.emplace_back(c.pixel % camera.width, c.pixel / camera.width);
      points.push_back(scene.object.points.col(c.key).cast<double>());
    }
    const double matched = now_ms();
    const PnpRansacResult pnp = solve_pnp_ransac(pixels, points, camera);
    const double solved = now_ms(), cpu = cpu_ms() - start_cpu;
    std::printf(
        "arg-max correspondences + solvePnPRansac: %.1f ms wall, %.1f ms CPU (matching %.1f, RANSAC %.1f on %zu "
        "matches); "
        "%s, error %.2f deg %.2f mm\n",
        solved - start, cpu, matched - start, solved - matched, matches.size(), pnp.found ? "found" : "not found",
        test::rotation_error_deg(pnp.pose, scene.truth), test::translation_error_mm(pnp.pose, scene.truth));
  }
  return 0;
}
