#pragma once
// The environment variables a program of this project reads, read once by its main() and handed
// to the libraries as settings (the libraries never read the environment):
//   RAG6D_QUIET (non-empty, not "0")        errors only: no progress, no warnings
//   RAG6D_THREADS, else OMP_NUM_THREADS     compute threads (default: all cores)
//   OMPI_COMM_WORLD_SIZE, PMI_SIZE, PMIX_RANK  set by an MPI launcher (mpirun) in the processes it starts
// Progress is a bar redrawn in place when stderr is a terminal, plain lines otherwise.
namespace rag6d {

struct ProgramSettings {
  bool quiet = false;
  int threads = 0;  // 0: not set, all cores
  bool stderr_is_terminal = false;
  bool started_by_mpi_launcher = false;  // for ProcessGroup::set_started_by_launcher (train/process_group.h)
};

ProgramSettings read_program_environment();
// set_verbosity and set_num_threads (core/log.h, core/parallel.h).
void apply_program_settings(const ProgramSettings& settings);

}  // namespace rag6d
