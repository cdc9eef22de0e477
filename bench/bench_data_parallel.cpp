// The cost of the gradient sum of data-parallel training (DataParallel::sum_gradients in
// train/data_parallel.h) for a network of N million float32 parameters (default 13.2: the tiny
// config, whose two ResNet-18 encoders hold most of it). Run it under mpirun:
//
//   mpirun -np 2 --bind-to none build/bench/bench_data_parallel [N]
//
// Rank 0 prints the median and minimum wall time of one sum over 10 repetitions.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <vector>

#include "apps/program_environment.h"
#include "train/data_parallel.h"

using namespace rag6d;

int main(int argc, char** argv) {
  const ProgramSettings settings = read_program_environment();
  apply_program_settings(settings);
  ProcessGroup::set_started_by_launcher(settings.started_by_mpi_launcher);
  const double millions = argc > 1 ? std::atof(argv[1]) : 13.2;
  ProcessGroup& group = ProcessGroup::world();
  DataParallel parallel(group, group.size());
  // Convolution-sized tensors plus as many small ones (biases, norms), as in a ResNet.
  const int64_t total = static_cast<int64_t>(millions * 1e6), large = 64, small_size = 512;
  std::vector<Tensor> params;
  for (int i = 0; i < large; ++i) {
    params.push_back(zeros({(total - large * small_size) / large}).requires_grad_());
    params.push_back(zeros({small_size}).requires_grad_());
  }
  std::vector<double> seconds;
  for (int repeat = 0; repeat < 10; ++repeat) {
    for (Tensor& p : params) p.set_grad(ones(p.shape()));
    parallel.any(false);  // start together
    const auto start = std::chrono::steady_clock::now();
    parallel.sum_gradients(params);
    seconds.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(seconds.begin(), seconds.end());
  if (group.is_root())
    std::printf("sum_gradients of %.1fM float32 parameters over %d processes: median %.1f ms, min %.1f ms\n",
                total / 1e6, group.size(), 1e3 * seconds[seconds.size() / 2], 1e3 * seconds.front());
  return 0;
}
