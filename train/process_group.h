#pragma once
// The processes of one data-parallel run (`mpirun -np K rag6d train`); the only code that talks to
// MPI. Built without MPI (RAG6D_MPI=OFF) or started without an MPI launcher, the group is this
// process alone and every collective returns at once, so callers need no special case.
//
// No process waits forever: a collective that has not completed after the timeout (a peer died,
// hung, or took another code path) makes a watchdog thread abort every process with a message
// naming the rank and the operation.
#include <cstdint>
#include <memory>
#include <string>

namespace rag6d {

class ProcessGroup {
 public:
  // This run's processes. The first call initialises MPI when an MPI launcher started the process
  // (OpenMPI's mpirun, or any PMI/PMIx launcher), as the program said before; MPI is finalised at exit.
  static ProcessGroup& world();
  // The program tells, before the first world(), whether a launcher started it (it reads the
  // launcher's environment variables: apps/program_environment.h).
  static void set_started_by_launcher(bool started);

  int rank() const { return rank_; }
  int size() const { return size_; }
  bool is_root() const { return rank_ == 0; }
  int local_size() const { return local_size_; }  // processes of the group on this machine

  // A collective still waiting after this long aborts the run (default kDefaultTimeoutMinutes).
  static constexpr double kDefaultTimeoutMinutes = 10;
  void set_timeout_minutes(double minutes);

  // Element-wise sums over the processes, in place. `what` names the operation in a timeout message
  // ("summing the gradients").
  void sum(float* values, int64_t n, const char* what);
  void sum(double* values, int64_t n, const char* what);
  // Whether every process passed the same value.
  bool all_equal(uint64_t value, const char* what);
  // The root's `bytes` to every process.
  void broadcast(std::string& bytes, const char* what);
  // Prints "rag6d: rank R of K: message" and ends every process of the run with status 1.
  [[noreturn]] void abort(const std::string& message);

  ~ProcessGroup();
  ProcessGroup(const ProcessGroup&) = delete;
  ProcessGroup& operator=(const ProcessGroup&) = delete;

 private:
  ProcessGroup();
  class Watchdog;
  int rank_ = 0, size_ = 1, local_size_ = 1;
  bool initialised_mpi_ = false;
  std::unique_ptr<Watchdog> watchdog_;
};

}  // namespace rag6d
