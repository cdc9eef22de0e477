#include "apps/program_environment.h"

#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>

#include "core/log.h"
#include "core/parallel.h"

namespace rag6d {

ProgramSettings read_program_environment() {
  ProgramSettings s;
  const char* quiet = std::getenv("RAG6D_QUIET");
  s.quiet = quiet && *quiet && std::string(quiet) != "0";
  for (const char* name : {"RAG6D_THREADS", "OMP_NUM_THREADS"})
    if (const char* v = std::getenv(name))
      if (std::atoi(v) > 0) {
        s.threads = std::atoi(v);
        break;
      }
  s.stderr_is_terminal = isatty(fileno(stderr)) != 0;
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE", "PMIX_RANK"})
    if (std::getenv(name)) s.started_by_mpi_launcher = true;
  return s;
}

void apply_program_settings(const ProgramSettings& s) {
  set_verbosity(s.quiet ? Verbosity::quiet : s.stderr_is_terminal ? Verbosity::bar : Verbosity::lines);
  if (s.threads > 0) set_num_threads(s.threads);
}

}  // namespace rag6d
