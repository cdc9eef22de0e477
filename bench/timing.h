#pragma once
// Timing for rag6d-bench: warm-up runs, then the median wall time of repeated runs, and the median
// process CPU time (all threads) beside it, which shows the work done whatever the machine load.
#include <algorithm>
#include <chrono>
#include <ctime>
#include <functional>
#include <vector>

namespace rag6d::bench {

struct Timing {
  double wall_ms = 0, cpu_ms = 0;  // medians
};

inline double process_cpu_ms() {
  timespec t;
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return t.tv_sec * 1e3 + t.tv_nsec * 1e-6;
}

inline double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

// `warmup` untimed runs (first-touch page faults, buffer cache, thread start), then `repeat` timed.
inline Timing time_runs(int warmup, int repeat, const std::function<void()>& run) {
  for (int i = 0; i < warmup; ++i) run();
  std::vector<double> wall, cpu;
  for (int i = 0; i < std::max(repeat, 1); ++i) {
    const double c0 = process_cpu_ms();
    const auto t0 = std::chrono::steady_clock::now();
    run();
    wall.push_back(std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
    cpu.push_back(process_cpu_ms() - c0);
  }
  return {median(wall), median(cpu)};
}

}  // namespace rag6d::bench
