#include "core/parallel.h"

#include <omp.h>

#include <cstdlib>
#include <string>
#include <thread>

namespace rag6d {

namespace {
int from_environment() {
  for (const char* name : {"RAG6D_THREADS", "OMP_NUM_THREADS"}) {
    if (const char* v = std::getenv(name)) {
      const int n = std::atoi(v);
      if (n > 0) return n;
    }
  }
  const unsigned hw = std::thread::hardware_concurrency();
  return hw ? static_cast<int>(hw) : 1;
}

int& thread_setting() {
  static int n = [] {
    const int t = from_environment();
    omp_set_num_threads(t);
    omp_set_max_active_levels(1);  // never nest: kernels parallelise at one level only
    return t;
  }();
  return n;
}
}  // namespace

int num_threads() { return thread_setting(); }

void set_num_threads(int n) {
  thread_setting() = n > 0 ? n : 1;
  omp_set_num_threads(thread_setting());
}

}  // namespace rag6d
