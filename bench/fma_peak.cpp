#include "bench/fma_peak.h"

#include <immintrin.h>

#include <algorithm>
#include <ctime>
#include <vector>

#include "core/parallel.h"

namespace rag6d::bench {

namespace {

#if defined(__AVX512F__)
using Vec = __m512;
constexpr int kFloats = 16;
inline Vec splat(float x) { return _mm512_set1_ps(x); }
inline Vec fma(Vec a, Vec b, Vec c) { return _mm512_fmadd_ps(a, b, c); }
inline float first(Vec v) { return _mm512_cvtss_f32(v); }
#elif defined(__FMA__)
using Vec = __m256;
constexpr int kFloats = 8;
inline Vec splat(float x) { return _mm256_set1_ps(x); }
inline Vec fma(Vec a, Vec b, Vec c) { return _mm256_fmadd_ps(a, b, c); }
inline float first(Vec v) { return _mm256_cvtss_f32(v); }
#else
struct Vec {
  float x;
};
constexpr int kFloats = 1;
inline Vec splat(float x) { return {x}; }
inline Vec fma(Vec a, Vec b, Vec c) { return {a.x * b.x + c.x}; }
inline float first(Vec v) { return v.x; }
#endif

// 24 chains: 2 FMA units x 4-cycle latency needs 8; more also covers 3-4 cycle, 3-unit designs.
constexpr int kChains = 24;

double thread_cpu_seconds() {
  timespec t;
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return t.tv_sec + t.tv_nsec * 1e-9;
}

// Runs `iterations` rounds of kChains FMAs; the result is returned so the loop is not removed.
float fma_chains(int64_t iterations, float seed) {
  Vec acc[kChains];
  for (int c = 0; c < kChains; ++c) acc[c] = splat(seed + c);
  const Vec a = splat(0.999999f), b = splat(1e-7f);
  for (int64_t i = 0; i < iterations; ++i)
#pragma GCC unroll 24
    for (int c = 0; c < kChains; ++c) acc[c] = fma(acc[c], a, b);
  float s = 0;
  for (int c = 0; c < kChains; ++c) s += first(acc[c]);
  return s;
}

}  // namespace

Peak measure_fma_peak(double seconds) {
  const int threads = num_threads();
  const double flops_per_iteration = 2.0 * kChains * kFloats;
  // Calibrate on the calling thread: iterations for about `seconds`.
  int64_t iterations = 1 << 16;
  for (;;) {
    const double t0 = thread_cpu_seconds();
    volatile float sink = fma_chains(iterations, 1.0f);
    (void)sink;
    const double t = thread_cpu_seconds() - t0;
    if (t > 0.05) {
      iterations = static_cast<int64_t>(iterations * seconds / t);
      break;
    }
    iterations *= 4;
  }
  std::vector<double> rates(threads);
  parallel_chunks(threads, threads, [&](int64_t chunk, int64_t, int64_t) {
    const double t0 = thread_cpu_seconds();
    volatile float sink = fma_chains(iterations, 1.0f + chunk);
    (void)sink;
    rates[chunk] = flops_per_iteration * iterations / (thread_cpu_seconds() - t0) * 1e-9;
  });
  Peak p;
  p.threads = threads;
  p.vector_floats = kFloats;
  for (double r : rates) p.total_gflops += r;
  std::sort(rates.begin(), rates.end());
  p.per_thread_gflops = rates[rates.size() / 2];
  return p;
}

}  // namespace rag6d::bench
