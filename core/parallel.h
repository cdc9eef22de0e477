#pragma once
// Thread count for OpenMP kernels: RAG6D_THREADS, else OMP_NUM_THREADS, else all cores.
// Kernels parallelise at one level only (over batch, channels or tiles) and never inside Eigen's
// own GEMM threads: Eigen runs single-threaded when called inside an OpenMP parallel region.
namespace rag6d {

int num_threads();
void set_num_threads(int n);

}  // namespace rag6d
