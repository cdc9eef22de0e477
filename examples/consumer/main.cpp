// rag6d_consumer OUT_DIR: writes a tiny BOP results file, reads it back, scores one estimate with
// MSSD against the other, and runs a layer of the tensor engine: rag6d::bop and rag6d::nn from
// another project.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "bop/bop_results.h"
#include "core/ops.h"
#include "nn/linear.h"
#include "pose/pose_error.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: rag6d_consumer OUT_DIR\n");
    return 2;
  }
  try {
    using rag6d::bop::PoseEstimate;
    PoseEstimate a, b;
    a.scene_id = b.scene_id = 2;
    a.im_id = b.im_id = 3;
    a.obj_id = b.obj_id = 5;
    a.score = 0.9, b.score = 0.4;
    a.pose.t = {10, -20, 800};
    b.pose.t = {12, -20, 800};
    a.time = b.time = 0.25;
    const std::string path = std::string(argv[1]) + "/consumer_lmo-test.csv";
    rag6d::bop::write_results(path, {a, b});
    const std::vector<PoseEstimate> read = rag6d::bop::read_results(path);
    const rag6d::bop::ResultsName name = rag6d::bop::parse_results_filename(path);
    std::printf("read %zu estimates of method %s on %s-%s\n", read.size(), name.method.c_str(), name.dataset.c_str(),
                name.split.c_str());

    Eigen::Matrix3Xd points(3, 2);
    points << 0, 50, 0, 0, 0, 0;
    const std::vector<rag6d::Pose> no_symmetry{rag6d::Pose{}};  // the identity only
    std::printf("MSSD between them: %.1f mm\n", rag6d::mssd(read[0].pose, read[1].pose, points, no_symmetry));

    rag6d::nn::Linear layer(2, 1);
    layer.weight.fill_(1);
    layer.bias.fill_(0.5);
    std::printf("linear layer: %.1f\n", layer.forward(rag6d::from_vector({1, 2}, {1, 2})).item());
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rag6d_consumer: %s\n", e.what());
    return 1;
  }
}
