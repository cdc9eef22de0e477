#pragma once
// Threads for the kernels: a persistent pool of num_threads() - 1 workers plus the calling thread.
// Thread count: RAG6D_THREADS, else OMP_NUM_THREADS, else all cores.
//
// Work is split into chunks; each thread first claims the chunks of its own equal share (so that
// consecutive loops of one shape keep each thread on the same data), then takes what is left of
// the others'. The caller returns as soon as every chunk is done: it never waits for a worker that
// has not started (on a loaded machine a worker may get no time slice for milliseconds; the caller
// then simply does all chunks itself). An OpenMP team, by contrast, waits at every region's end for all its
// threads, which made small parallel ops many times slower than single-threaded ones under load.
//
// Nested calls (from inside a chunk) run on the calling thread, and so do calls while another
// thread is using the pool: kernels parallelise at one level only.
#include <cstdint>
#include <type_traits>

namespace rag6d {

int num_threads();
void set_num_threads(int n);

// Work (roughly: elements touched, or multiply-adds) below which a loop stays on one thread:
// about 10-20 microseconds, the cost of handing work to another thread.
constexpr int64_t kMinParallelWork = int64_t(1) << 15;

// True inside a chunk of a parallel loop (or on a pool worker), where loops run serially.
bool in_parallel_chunk();

namespace detail {
using ChunkFn = void (*)(void* body, int64_t chunk, int64_t begin, int64_t end);
void run_chunks(int64_t n, int64_t chunks, ChunkFn fn, void* body);
}  // namespace detail

// body(chunk, begin, end) for `chunks` contiguous, near-equal ranges of [0, n), in parallel.
// Chunk boundaries depend on n and chunks only (not on which thread runs them), so per-chunk
// partial results combined in chunk order are deterministic.
template <class Body>
void parallel_chunks(int64_t n, int64_t chunks, Body&& body) {
  if (n <= 0) return;
  chunks = chunks < 1 ? 1 : (chunks > n ? n : chunks);
  if (chunks == 1 || num_threads() == 1 || in_parallel_chunk()) {
    for (int64_t c = 0; c < chunks; ++c) body(c, n * c / chunks, n * (c + 1) / chunks);
    return;
  }
  using B = std::remove_reference_t<Body>;
  detail::run_chunks(
      n, chunks, [](void* b, int64_t c, int64_t begin, int64_t end) { (*static_cast<B*>(b))(c, begin, end); },
      const_cast<void*>(static_cast<const void*>(&body)));
}

// How many chunks n items of about `work_per_item` each are worth: each at least
// kMinParallelWork, at most four per thread (so a late thread leaves work to the others).
inline int64_t chunk_count(int64_t n, int64_t work_per_item) {
  const int64_t by_work = n * (work_per_item < 1 ? 1 : work_per_item) / kMinParallelWork;
  const int64_t most = 4 * int64_t(num_threads());
  return by_work < 1 ? 1 : (by_work < most ? by_work : most);
}

// body(begin, end) over [0, n) in chunk_count(n, work_per_item) chunks.
template <class Body>
void parallel_for(int64_t n, int64_t work_per_item, Body&& body) {
  parallel_chunks(n, chunk_count(n, work_per_item), [&](int64_t, int64_t begin, int64_t end) { body(begin, end); });
}

// Index in [0, num_threads()) of the thread running the current chunk: for per-thread scratch.
int worker_index();

}  // namespace rag6d
