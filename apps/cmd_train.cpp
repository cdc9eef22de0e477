// rag6d train: trains a run config's network (train/trainer.h), as one process or as one of the
// processes of an MPI run (mpirun -np K rag6d train ...; train/data_parallel.h).
#include <sched.h>

#include <algorithm>
#include <cstdio>
#include <thread>

#include "apps/commands.h"
#include "core/log.h"
#include "core/parallel.h"
#include "models/encoders.h"
#include "train/process_group.h"
#include "train/trainer.h"

namespace rag6d::cli {

namespace {

// K processes on one machine share its cores (at most the cores mpirun bound this process to),
// unless --threads (RAG6D_THREADS) or OMP_NUM_THREADS say otherwise.
void share_cores(const ProcessGroup& group) {
  if (group.local_size() == 1 || program_settings().threads > 0) return;
  const int cores = static_cast<int>(std::thread::hardware_concurrency());
  cpu_set_t bound;
  const int bound_cores = sched_getaffinity(0, sizeof bound, &bound) == 0 ? CPU_COUNT(&bound) : cores;
  set_num_threads(std::max(1, std::min(bound_cores, cores / group.local_size())));
}

int run_train(const Args& args) {
  const LoadedConfig config = load_run_config(args.get("config"));
  TrainOptions options;
  options.resume = args.flag("resume");
  options.max_minutes = args.get_double("minutes");
  if (options.max_minutes < 0) throw UsageError("--minutes must not be negative");
  const double timeout = args.get_double("timeout");
  if (!(timeout > 0)) throw UsageError("--timeout must be positive");
  ProcessGroup::set_started_by_launcher(program_settings().started_by_mpi_launcher);
  ProcessGroup& group = ProcessGroup::world();
  group.set_timeout_minutes(timeout);
  share_cores(group);
  if (group.size() > 1 && group.is_root() && !quiet())
    std::fprintf(stderr, "data-parallel training: %d processes (%d on this machine); compute threads per process: %d\n",
                 group.size(), group.local_size(), num_threads());
  // Resumed, the trunk and global encoder hold trained weights: only a random frozen ViT is worth a warning.
  if (group.is_root()) warn_once(random_encoders_warning(config.config.model, options.resume));
  TrainResult r;
  try {
    r = train_run(config, options);
  } catch (const std::exception& e) {
    if (group.size() > 1) group.abort(std::string("rag6d train: error: ") + e.what());  // ends every process
    throw;
  }
  if (group.is_root())
    std::printf("trained steps %lld..%lld in %.1f s, last loss %.4f; checkpoint %s\n",
                static_cast<long long>(r.first_step), static_cast<long long>(r.last_step), r.seconds, r.last_loss,
                r.checkpoint.c_str());
  return 0;
}

}  // namespace

const Command cmd_train{
    "train",
    "Train a run config's network on its dataset's train split.\n"
    "Writes train.out/checkpoint.safetensors (atomically, every train.checkpoint_every steps),\n"
    "log.jsonl and loss_curve.png. --resume continues a stopped or killed run exactly.\n"
    "Data-parallel: mpirun -np K rag6d train --config CFG (docs/distributed.md); train.batch is\n"
    "the global batch, rank 0 writes the run folder, --resume works with any K.",
    {{"config", "CFG", "run config (JSON)", "", true},
     {"resume", "", "continue from the run folder's checkpoint", ""},
     {"minutes", "M", "stop after M minutes with a checkpoint (0: run train.steps)", "0"},
     {"timeout", "M", "MPI runs: abort every process when one waits more than M minutes for the others", "10"}},
    run_train};

}  // namespace rag6d::cli
