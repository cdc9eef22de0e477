// Times the BOP19 evaluation on a dataset: loading, MSSD + MSPD, and VSD on the target images that
// have a depth image.
//   bench_eval DATASET_DIR RESULTS.csv [THREADS]
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "apps/program_environment.h"
#include "bop/evaluation.h"
#include "core/parallel.h"
#include "pose/vsd.h"

using namespace rag6d::bop;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

int main(int argc, char** argv) {
  rag6d::apply_program_settings(rag6d::read_program_environment());  // RAG6D_THREADS, RAG6D_QUIET
  if (argc < 3) {
    std::fprintf(stderr, "usage: bench_eval DATASET_DIR RESULTS.csv [THREADS]\n");
    return 2;
  }
  const BopDataset dataset(argv[1]);
  EvaluationSettings settings;
  if (argc > 3) rag6d::set_num_threads(std::atoi(argv[3]));

  auto start = std::chrono::steady_clock::now();
  EvaluationData data = load_evaluation_data(dataset, "test", argv[2], "", settings.errors);
  std::printf("load (targets, results, scenes, meshes): %.3f s\n", seconds_since(start));

  settings.errors = {PoseErrorType::mssd, PoseErrorType::mspd};
  start = std::chrono::steady_clock::now();
  EvaluationReport r = evaluate_bop19(data, settings);
  std::printf("MSSD + MSPD, %d estimates evaluated: %.3f s (AR_MSSD %.17g, AR_MSPD %.17g)\n", r.estimates_evaluated,
              seconds_since(start), r.errors[0].average_recall, r.errors[1].average_recall);

  // VSD only on the targets whose image has a depth image.
  std::vector<TestTarget> with_depth;
  for (const TestTarget& t : data.targets)
    if (std::filesystem::exists(dataset.depth_path("test", t.scene_id, t.im_id))) with_depth.push_back(t);
  if (with_depth.empty()) return 0;
  data.targets = with_depth;
  settings.errors = {PoseErrorType::vsd};
  for (int run = 0; run < 2; ++run) {  // the first run includes the GL contexts' start-up
    start = std::chrono::steady_clock::now();
    r = evaluate_bop19(data, settings);
    std::printf("VSD run %d, %d estimates on %d images: %.3f s\n", run + 1, r.estimates_evaluated, r.images,
                seconds_since(start));
  }
  // One depth render and one VSD error from given depths, to see where VSD's time goes.
  const TestTarget& t = with_depth.front();
  const ImageCamera& cam = data.scene_cameras.at(t.scene_id).at(t.im_id);
  const rag6d::Pose& gt = data.scene_gts.at(t.scene_id).at(t.im_id).front().pose;
  const int obj_id = data.scene_gts.at(t.scene_id).at(t.im_id).front().obj_id;
  const cv::Mat depth = data.test_depth(t.scene_id, t.im_id);
  const rag6d::Intrinsics k = rag6d::Intrinsics::from_K(cam.K, depth.cols, depth.rows);
  const int repeats = 10;
  start = std::chrono::steady_clock::now();
  cv::Mat rendered;
  for (int i = 0; i < repeats; ++i) rendered = data.render_depth(obj_id, gt, k);
  std::printf("one %dx%d depth render: %.1f ms\n", depth.cols, depth.rows, 1000 * seconds_since(start) / repeats);
  start = std::chrono::steady_clock::now();
  for (int i = 0; i < repeats; ++i) rag6d::vsd(rendered, rendered, depth, k, 15, settings.vsd_taus, 100);
  std::printf("one VSD error from depth images: %.1f ms\n", 1000 * seconds_since(start) / repeats);
  return 0;
}
