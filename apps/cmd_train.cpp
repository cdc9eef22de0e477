// rag6d train: trains a run config's network (train/trainer.h).
#include <cstdio>

#include "apps/commands.h"
#include "train/trainer.h"

namespace rag6d::cli {

namespace {

int run_train(const Args& args) {
  const LoadedConfig config = load_run_config(args.get("config"));
  TrainOptions options;
  options.resume = args.flag("resume");
  options.max_minutes = args.get_double("minutes");
  if (options.max_minutes < 0) throw UsageError("--minutes must not be negative");
  const TrainResult r = train_run(config, options);
  std::printf("trained steps %lld..%lld in %.1f s, last loss %.4f; checkpoint %s\n",
              static_cast<long long>(r.first_step), static_cast<long long>(r.last_step), r.seconds, r.last_loss,
              r.checkpoint.c_str());
  return 0;
}

}  // namespace

const Command cmd_train{"train",
                        "Train a run config's network on its dataset's train split.\n"
                        "Writes train.out/checkpoint.safetensors (atomically, every train.checkpoint_every steps),\n"
                        "log.jsonl and loss_curve.png. --resume continues a stopped or killed run exactly.",
                        {{"config", "CFG", "run config (JSON)", "", true},
                         {"resume", "", "continue from the run folder's checkpoint", ""},
                         {"minutes", "M", "stop after M minutes with a checkpoint (0: run train.steps)", "0"}},
                        run_train};

}  // namespace rag6d::cli
