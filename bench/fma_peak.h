#pragma once
// The machine's float32 FMA peak, measured: what the GFLOP/s of the kernels are compared with.
namespace rag6d::bench {

struct Peak {
  int threads = 1;
  int vector_floats = 1;         // SIMD width the loop ran at (16: AVX-512, 8: AVX2)
  double per_thread_gflops = 0;  // the median thread's rate while all ran at once
  double total_gflops = 0;       // the sum over the threads
};

// Every thread of the pool runs independent register-resident FMA chains (as many as hide the
// FMA latency on current cores) for about `seconds`; rates come from each thread's CPU time.
Peak measure_fma_peak(double seconds = 0.5);

}  // namespace rag6d::bench
