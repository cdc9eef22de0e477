#include "train/process_group.h"

#include <algorithm>
#include <chrono>
#include <climits>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <thread>

#ifdef RAG6D_WITH_MPI
#include <mpi.h>
#endif

namespace rag6d {

namespace {
bool g_started_by_launcher = false;
}  // namespace

void ProcessGroup::set_started_by_launcher(bool started) { g_started_by_launcher = started; }

#ifdef RAG6D_WITH_MPI

namespace {

// MPI counts are int: longer buffers go in pieces.
template <class F>
void in_pieces(int64_t n, F&& f) {
  for (int64_t begin = 0; begin < n; begin += INT_MAX)
    f(begin, static_cast<int>(std::min<int64_t>(INT_MAX, n - begin)));
}

}  // namespace

// Times the collective in progress; one that outlasts the timeout aborts the run from this thread
// (MPI_Abort from a second thread needs MPI_THREAD_MULTIPLE, which the group asks for).
class ProcessGroup::Watchdog {
 public:
  Watchdog(int rank, int size) : rank_(rank), size_(size), thread_([this] { watch(); }) {}
  ~Watchdog() {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      stopping_ = true;
    }
    wake_.notify_all();
    thread_.join();
  }
  void set_timeout(double seconds) {
    std::lock_guard<std::mutex> lock(mutex_);
    timeout_ = std::chrono::duration<double>(seconds);
  }
  // Runs the collective `f` under watch.
  template <class F>
  void timed(const char* what, F&& f) {
    set_active(what);
    f();
    set_active(nullptr);
  }

 private:
  void set_active(const char* what) {
    std::lock_guard<std::mutex> lock(mutex_);
    active_ = what;
    since_ = std::chrono::steady_clock::now();
  }
  void watch() {
    std::unique_lock<std::mutex> lock(mutex_);
    while (!stopping_) {
      wake_.wait_for(lock, std::chrono::seconds(1));
      if (active_ && std::chrono::steady_clock::now() - since_ > timeout_) {
        std::fprintf(stderr,
                     "rag6d: rank %d of %d: the other processes have not answered for %.1f minutes while %s (one "
                     "died, hung or failed); aborting the run\n",
                     rank_, size_, timeout_.count() / 60, active_);
        std::fflush(stderr);
        MPI_Abort(MPI_COMM_WORLD, 3);
      }
    }
  }

  const int rank_, size_;
  std::mutex mutex_;
  std::condition_variable wake_;
  bool stopping_ = false;
  const char* active_ = nullptr;
  std::chrono::steady_clock::time_point since_;
  std::chrono::duration<double> timeout_{60 * kDefaultTimeoutMinutes};
  std::thread thread_;
};

ProcessGroup::ProcessGroup() {
  if (!g_started_by_launcher) return;
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_MULTIPLE, &provided);
  initialised_mpi_ = true;
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
  MPI_Comm local;
  MPI_Comm_split_type(MPI_COMM_WORLD, MPI_COMM_TYPE_SHARED, 0, MPI_INFO_NULL, &local);
  MPI_Comm_size(local, &local_size_);
  MPI_Comm_free(&local);
  if (size_ > 1 && provided < MPI_THREAD_MULTIPLE)
    abort("this MPI library does not support MPI_THREAD_MULTIPLE, which the collective timeout needs");
  if (size_ > 1) watchdog_ = std::make_unique<Watchdog>(rank_, size_);
}

ProcessGroup::~ProcessGroup() {
  watchdog_.reset();
  if (initialised_mpi_) MPI_Finalize();
}

void ProcessGroup::set_timeout_minutes(double minutes) {
  if (!(minutes > 0)) throw std::invalid_argument("the collective timeout must be positive minutes");
  if (watchdog_) watchdog_->set_timeout(60 * minutes);
}

void ProcessGroup::sum(float* values, int64_t n, const char* what) {
  if (size_ == 1) return;
  watchdog_->timed(what, [&] {
    in_pieces(n, [&](int64_t begin, int count) {
      MPI_Allreduce(MPI_IN_PLACE, values + begin, count, MPI_FLOAT, MPI_SUM, MPI_COMM_WORLD);
    });
  });
}

void ProcessGroup::sum(double* values, int64_t n, const char* what) {
  if (size_ == 1) return;
  watchdog_->timed(what, [&] {
    in_pieces(n, [&](int64_t begin, int count) {
      MPI_Allreduce(MPI_IN_PLACE, values + begin, count, MPI_DOUBLE, MPI_SUM, MPI_COMM_WORLD);
    });
  });
}

bool ProcessGroup::all_equal(uint64_t value, const char* what) {
  if (size_ == 1) return true;
  uint64_t extremes[2] = {value, ~value};  // max(value) and ~min(value) in one reduction
  watchdog_->timed(what, [&] { MPI_Allreduce(MPI_IN_PLACE, extremes, 2, MPI_UINT64_T, MPI_MAX, MPI_COMM_WORLD); });
  return extremes[0] == ~extremes[1];
}

void ProcessGroup::broadcast(std::string& bytes, const char* what) {
  if (size_ == 1) return;
  watchdog_->timed(what, [&] {
    uint64_t n = bytes.size();
    MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
    bytes.resize(n);
    in_pieces(static_cast<int64_t>(n),
              [&](int64_t begin, int count) { MPI_Bcast(bytes.data() + begin, count, MPI_BYTE, 0, MPI_COMM_WORLD); });
  });
}

void ProcessGroup::abort(const std::string& message) {
  std::fprintf(stderr, "rag6d: rank %d of %d: %s\n", rank_, size_, message.c_str());
  std::fflush(stderr);
  if (initialised_mpi_) MPI_Abort(MPI_COMM_WORLD, 1);
  std::_Exit(1);
}

#else  // built without MPI: one process

class ProcessGroup::Watchdog {};

ProcessGroup::ProcessGroup() = default;
ProcessGroup::~ProcessGroup() = default;
void ProcessGroup::set_timeout_minutes(double minutes) {
  if (!(minutes > 0)) throw std::invalid_argument("the collective timeout must be positive minutes");
}
void ProcessGroup::sum(float*, int64_t, const char*) {}
void ProcessGroup::sum(double*, int64_t, const char*) {}
bool ProcessGroup::all_equal(uint64_t, const char*) { return true; }
void ProcessGroup::broadcast(std::string&, const char*) {}
void ProcessGroup::abort(const std::string& message) {
  std::fprintf(stderr, "rag6d: %s\n", message.c_str());
  std::_Exit(1);
}

#endif

ProcessGroup& ProcessGroup::world() {
  static ProcessGroup group;
  return group;
}

}  // namespace rag6d
