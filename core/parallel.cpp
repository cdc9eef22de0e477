#include "core/parallel.h"

#include <atomic>
#include <condition_variable>
#include <exception>
#include <memory>
#include <mutex>
#include <thread>
#include <vector>

#if defined(__x86_64__)
#include <immintrin.h>
#endif

namespace rag6d {

namespace {

int all_cores() {
  const unsigned hw = std::thread::hardware_concurrency();
  return hw ? static_cast<int>(hw) : 1;
}

void cpu_relax() {
#if defined(__x86_64__)
  _mm_pause();
#endif
}

thread_local bool t_in_chunk = false;  // this thread is running a chunk (or is a worker)
thread_local int t_worker = 0;

// One parallel loop. Participant p (the caller 0, worker i) owns the p-th of `participants` equal
// runs of chunks and claims its own first, in order, then what is left of the others'. The same
// loop shape thus gives a thread the same part of the data op after op, which stays in that core's
// cache (2 threads on the AMD EPYC VM: layer norm fwd+bwd 0.46 -> 0.30 ms; with chunks going to
// whichever thread came first, the data moved between the cores every op); and a thread that has
// not started yet still costs nothing: the others take its chunks. `done` counts finished chunks.
struct Job {
  struct alignas(64) Run {  // one participant's chunks, on a cache line of its own
    std::atomic<int64_t> next{0};
    int64_t end = 0;
  };
  detail::ChunkFn fn;
  void* body;
  int64_t n, chunks;
  int participants;
  std::unique_ptr<Run[]> runs;
  std::atomic<int64_t> done{0};
  std::atomic<bool> failed{false};
  std::exception_ptr error;  // the first exception of a chunk, rethrown by the caller

  Job(detail::ChunkFn f, void* b, int64_t n_, int64_t chunks_, int participants_)
      : fn(f), body(b), n(n_), chunks(chunks_), participants(participants_), runs(new Run[participants_]) {
    for (int p = 0; p < participants; ++p) {
      runs[p].next.store(chunks * p / participants, std::memory_order_relaxed);
      runs[p].end = chunks * (p + 1) / participants;
    }
  }

  void work(int self) {
    for (int k = 0; k < participants; ++k) {
      Run& run = runs[(self + k) % participants];
      for (int64_t c; (c = run.next.fetch_add(1, std::memory_order_relaxed)) < run.end;) {
        try {
          fn(body, c, n * c / chunks, n * (c + 1) / chunks);
        } catch (...) {
          if (!failed.exchange(true)) error = std::current_exception();
        }
        done.fetch_add(1, std::memory_order_release);
      }
    }
  }
};

class Pool {
 public:
  explicit Pool(int workers) {
    for (int i = 0; i < workers; ++i) threads_.emplace_back([this, i] { worker(i + 1); });
  }
  ~Pool() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stop_ = true;
    }
    wake_.notify_all();
    for (std::thread& t : threads_) t.join();
  }

  int size() const { return static_cast<int>(threads_.size()); }

  // Runs the job with the workers when the pool is free; returns false when another thread holds it.
  bool run(const std::shared_ptr<Job>& job) {
    std::unique_lock<std::mutex> owner(busy_, std::try_to_lock);
    if (!owner.owns_lock()) return false;
    {
      std::lock_guard<std::mutex> lock(mutex_);
      job_ = job;
      generation_.fetch_add(1, std::memory_order_release);
    }
    wake_.notify_all();
    t_in_chunk = true;
    job->work(0);
    t_in_chunk = false;
    // Wait only for chunks already claimed. A worker that wakes later may still take a reference
    // to the job (hence shared ownership) but finds no chunk left and never calls the body.
    for (int spins = 0; job->done.load(std::memory_order_acquire) < job->chunks; ++spins) {
      if (spins < 4096)
        cpu_relax();
      else
        std::this_thread::yield();
    }
    std::lock_guard<std::mutex> lock(mutex_);
    job_.reset();
    return true;
  }

 private:
  void worker(int index) {
    t_in_chunk = true;  // nested parallel calls from a chunk run serially
    t_worker = index;
    uint64_t seen = 0;
    for (;;) {
      // Spin briefly for the next job (kernels come in quick succession), then sleep.
      for (int spins = 0; spins < 2000 && generation_.load(std::memory_order_acquire) == seen; ++spins) cpu_relax();
      std::shared_ptr<Job> job;
      {
        std::unique_lock<std::mutex> lock(mutex_);
        wake_.wait(lock, [&] { return stop_ || generation_.load(std::memory_order_relaxed) != seen; });
        if (stop_) return;
        seen = generation_.load(std::memory_order_relaxed);
        job = job_;
      }
      if (job) job->work(index);
    }
  }

  std::vector<std::thread> threads_;
  std::mutex busy_;   // held by the thread whose job runs
  std::mutex mutex_;  // guards job_ and stop_
  std::condition_variable wake_;
  std::atomic<uint64_t> generation_{0};
  std::shared_ptr<Job> job_;
  bool stop_ = false;
};

std::mutex g_setting_mutex;
int g_threads = 0;       // 0: not set yet
Pool* g_pool = nullptr;  // never destroyed at exit: kernels may run during static destruction

int& thread_setting() {
  static const bool once = [] {
    g_threads = all_cores();
    return true;
  }();
  (void)once;
  return g_threads;
}

Pool& pool() {
  std::lock_guard<std::mutex> lock(g_setting_mutex);
  if (!g_pool) g_pool = new Pool(thread_setting() - 1);
  return *g_pool;
}

}  // namespace

int num_threads() { return thread_setting(); }

void set_num_threads(int n) {
  std::lock_guard<std::mutex> lock(g_setting_mutex);
  thread_setting() = n > 0 ? n : 1;
  delete g_pool;  // rebuilt with the new size on next use
  g_pool = nullptr;
}

int worker_index() { return t_worker; }

bool in_parallel_chunk() { return t_in_chunk; }

namespace detail {

void run_chunks(int64_t n, int64_t chunks, ChunkFn fn, void* body) {
  Pool& workers = pool();
  auto job = std::make_shared<Job>(fn, body, n, chunks, workers.size() + 1);
  if (!workers.run(job)) {
    for (int64_t c = 0; c < chunks; ++c) fn(body, c, n * c / chunks, n * (c + 1) / chunks);
    return;
  }
  if (job->error) std::rethrow_exception(job->error);
}

}  // namespace detail

}  // namespace rag6d
