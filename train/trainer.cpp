#include "train/trainer.h"

#include <cmath>
#include <cstdio>

#include "core/autograd.h"
#include "core/ops.h"
#include "core/progress_bar.h"
#include "nn/non_finite.h"
#include "nn/optim.h"
#include "train/training_run.h"

namespace rag6d {

namespace {

// One training step: forward, losses, backward, gradient all-reduce, finiteness check, clipping and
// the optimizer's update. Returns the whole batch's losses.
StepLosses training_step(TrainingRun& run, const TrainingBatch& batch, int64_t step) {
  const TrainConfig& t = run.settings();
  nn::apply_lr_schedule(run.adam, step, {t.warmup_steps, t.steps, t.decay_steps});
  run.adam.zero_grad();
  const Losses l = compute_losses(run.model, batch, t);
  std::vector<double> values{l.total.item(), l.infonce.item(), l.mask.item()};
  if (l.whole_mask.defined()) values.push_back(l.whole_mask.item());
  if (l.retrieval.defined()) values.push_back(l.retrieval.item());
  const std::vector<double> means = run.parallel.batch_means(values);
  StepLosses losses{means[0], means[1], means[2]};
  if (l.whole_mask.defined()) losses.whole_mask = means[3];
  if (l.retrieval.defined()) losses.retrieval = means.back();
  if (!std::isfinite(losses.total)) {
    const char* which = !std::isfinite(losses.infonce)                              ? "InfoNCE"
                        : !std::isfinite(losses.mask)                               ? "mask"
                        : l.retrieval.defined() && !std::isfinite(losses.retrieval) ? "retrieval"
                                                                                    : "whole-mask";
    throw std::runtime_error("step " + std::to_string(step) + ": the " + which + " loss is not finite (InfoNCE " +
                             std::to_string(losses.infonce) + ", mask " + std::to_string(losses.mask) + ")" +
                             run.kept_checkpoint());
  }
  // Scaled by this shard's share of the batch, the gradients sum to the whole batch's.
  mul(l.total, run.parallel.weight()).backward();
  run.parallel.sum_gradients(run.trainable);
  const std::string bad = nn::first_non_finite_gradient(run.model);
  if (!bad.empty())
    throw std::runtime_error("step " + std::to_string(step) + ": the gradient of " + bad + " is not finite" +
                             run.kept_checkpoint());
  if (t.grad_clip > 0) nn::clip_grad_norm(run.trainable, t.grad_clip);
  run.adam.step();
  return losses;
}

std::string loss_status(double loss) {
  char status[64];
  std::snprintf(status, sizeof(status), "loss %.4f", loss);
  return status;
}

}  // namespace

TrainResult train_run(const LoadedConfig& config, const TrainOptions& options) {
  TrainingRun run(config, options);
  const TrainConfig& t = run.settings();
  TrainResult result{run.first_step(), run.first_step(), run.resumed_loss(), 0, ""};
  int64_t step = run.first_step();
  {
    // Only rank 0 reports progress; a time-boxed run's bar and ETA follow the clock.
    ProgressBar bar("train", t.steps, "steps", static_cast<long>(step),
                    run.parallel.is_root() ? verbosity() : Verbosity::quiet);
    if (options.max_minutes > 0) bar.set_time_limit(60 * options.max_minutes);
    for (; step < t.steps && !run.out_of_time(); ++step) {
      run.refresh_knowledge(step);
      const StepLosses losses = training_step(run, run.next_batch(), step);
      result.last_loss = losses.total;
      run.log_step(step, losses);
      bar.set_status(loss_status(losses.total));
      bar.advance();
      if ((step + 1) % t.checkpoint_every == 0) run.save_checkpoint(step + 1, losses.total);
    }
  }
  if (step > run.first_step() && step % t.checkpoint_every != 0) run.save_checkpoint(step, result.last_loss);
  result.last_step = step;
  result.seconds = run.seconds();
  result.checkpoint = run_checkpoint_path(config);
  return result;
}

}  // namespace rag6d
