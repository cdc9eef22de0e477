#include "train/trainer.h"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/atomic_file.h"
#include "core/autograd.h"
#include "core/ops.h"
#include "core/progress_bar.h"
#include "models/losses.h"
#include "nn/non_finite.h"
#include "nn/optim.h"
#include "train/checkpoint.h"
#include "train/data_parallel.h"
#include "train/loss_curve.h"
#include "train/run_model.h"
#include "train/training_data.h"

namespace rag6d {

namespace fs = std::filesystem;

std::string run_checkpoint_path(const LoadedConfig& c) {
  return c.resolve(c.config.train.out) + "/checkpoint.safetensors";
}
std::string run_log_path(const LoadedConfig& c) { return c.resolve(c.config.train.out) + "/log.jsonl"; }

namespace {

struct Losses {
  Tensor total, infonce, mask;
};

constexpr uint64_t kKeyNoiseStream = 21;  // derive_seed stream of the InfoNCE key noise

Losses compute_losses(Rag6dModel& model, const TrainingBatch& batch, const TrainConfig& t) {
  const NetworkOutput out = model.forward(batch.images, batch.obj_ids);
  std::vector<Generator> noise;  // per item, from its stream position: the same in any data-parallel shard
  std::vector<Generator*> item_noise;
  for (int64_t b = 0; b < batch.size(); ++b)
    noise.emplace_back(derive_seed(t.seed, {kKeyNoiseStream, static_cast<uint64_t>(batch.first_position + b)}));
  for (Generator& g : noise) item_noise.push_back(&g);
  Losses l;
  l.infonce = infonce_loss(out.queries, *model.keys, batch.obj_ids, batch.samples, t.key_noise, item_noise);
  l.mask = mask_loss(out.mask_logits, batch.masks, t.mask_loss == "bce" ? MaskLoss::BinaryCrossEntropy : MaskLoss::L1);
  l.total = add(l.infonce, mul(l.mask, t.mask_weight));
  return l;
}

// What a stop for a NaN or inf leaves: the checkpoint of the last good step, if one was written.
std::string kept_checkpoint(const std::string& checkpoint) {
  return fs::exists(checkpoint) ? "; the last good checkpoint is " + checkpoint + " (step " +
                                      std::to_string(read_checkpoint_info(checkpoint).step) + ")"
                                : "; no checkpoint was written yet";
}

// The log lines of earlier runs up to `step`, so a resumed run does not repeat the steps a
// killed run logged after its last checkpoint.
std::vector<std::string> log_lines_up_to(const std::string& path, int64_t step) {
  std::vector<std::string> kept;
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line)) {
    try {
      if (nlohmann::json::parse(line).at("step").get<int64_t>() < step) kept.push_back(line);
    } catch (const std::exception&) {
      // a torn last line of a killed run: dropped
    }
  }
  return kept;
}

// The log's record of what the run trains on, including the instances the filters left out.
nlohmann::json data_log_line(const TrainingData& data, const DataLoader& loader, int64_t step) {
  const SkipCounts& s = data.index.skipped;
  return {{"step", step},
          {"data",
           {{"split", data.split},
            {"images", data.index.images},
            {"instances", loader.instances()},
            {"skipped",
             {{"other_objects", s.not_selected},
              {"objects_without_model", s.unknown_object},
              {"empty_or_out_of_frame_mask", s.empty_mask},
              {"below_min_visib_fract", s.low_visibility},
              {"below_min_px_count_visib", s.too_few_pixels}}}}}};
}

double validation_loss(Rag6dModel& model, DataLoader& loader, const TrainConfig& t) {
  NoGradGuard no_grad;
  model.eval();
  double total = 0;
  int64_t items = 0;
  while (auto batch = loader.next()) {
    total += compute_losses(model, *batch, t).total.item() * batch->size();
    items += batch->size();
  }
  model.train();
  return items ? total / items : std::nan("");
}

}  // namespace

TrainResult train_run(const LoadedConfig& c, const TrainOptions& options) {
  const TrainConfig& t = c.config.train;
  const std::string out_dir = c.resolve(t.out), checkpoint = run_checkpoint_path(c), log_path = run_log_path(c);
  // Data-parallel runs: rank 0 alone reads and writes the run folder and reports progress.
  DataParallel parallel(ProcessGroup::world(), t.batch);
  const bool root = parallel.is_root();
  if (root) create_output_folder(out_dir, "the run folder");
  if (root && !options.resume && fs::exists(checkpoint))
    throw std::runtime_error(checkpoint + " exists: pass --resume to continue that run, or choose another train.out");

  RunModel run = build_run_model(c);
  Rag6dModel& model = *run.model;
  model.train();
  std::vector<Tensor> trainable;
  for (const Tensor& p : model.parameters())
    if (p.requires_grad()) trainable.push_back(p);
  nn::Adam adam({{trainable, t.lr}});
  if (t.sync_batchnorm) parallel.synchronise_batchnorm(model);

  TrainResult result;
  if (options.resume && root) {
    if (!fs::exists(checkpoint)) throw std::runtime_error(checkpoint + ": no checkpoint to resume from");
    const CheckpointInfo info = load_checkpoint(checkpoint, model, &adam);
    result.first_step = info.step;
    result.last_loss = info.loss;
  }
  parallel.broadcast_state(model, adam, result.first_step);
  if (root) {
    const std::vector<std::string> earlier = log_lines_up_to(log_path, result.first_step);
    write_text_atomically(log_path, [&] {
      std::string s;
      for (const auto& line : earlier) s += line + "\n";
      return s;
    }());
    write_text_atomically(out_dir + "/config.json", nlohmann::json(c.config).dump(2) + "\n");
  }

  const TrainingData data = open_training_data(c);
  parallel.require_same(
      nlohmann::json(c.config).dump() + describe(data.index) + std::to_string(data.instances.train.size()),
      "the run config or the training instances (each machine needs the same config and data)");
  std::unique_ptr<DataLoader> loader =
      training_loader(data, c.config, result.first_step, parallel.rank(), parallel.size());
  if (root && !quiet())
    std::fprintf(stderr, "training on %s (%lld instances): %s\n", data.split.c_str(),
                 static_cast<long long>(loader->instances()), describe(data.index).c_str());

  std::ofstream log;
  if (root) {
    log.open(log_path, std::ios::app);
    log << data_log_line(data, *loader, result.first_step).dump() << "\n" << std::flush;
  }
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  const CheckpointInfo base{0, nlohmann::json(c.config).dump(), "per-step seeds from train.seed", 0};
  auto save = [&](int64_t step, double loss) {
    parallel.require_same_parameters(trainable);
    if (!root) return;
    // Finite gradients can still step a parameter to inf (a huge lr): never save such a model.
    const std::string bad = nn::first_non_finite_parameter(model);
    if (!bad.empty())
      throw std::runtime_error("step " + std::to_string(step - 1) + ": the parameter " + bad + " is not finite" +
                               kept_checkpoint(checkpoint));
    CheckpointInfo info = base;
    info.step = step;
    info.loss = loss;
    save_checkpoint(checkpoint, model, &adam, info);
    if (t.validation_images > 0)
      if (auto v = validation_loader(data, c.config)) {
        const double vl = validation_loss(model, *v, t);
        log << nlohmann::json{{"step", step}, {"validation_loss", vl}}.dump() << "\n" << std::flush;
      }
    write_loss_curve(out_dir + "/loss_curve.png", loss_panels(log_path, t));
  };

  int64_t step = result.first_step;
  {
    ProgressBar bar("train", t.steps, "steps", static_cast<long>(step), root ? verbosity() : Verbosity::quiet);
    if (options.max_minutes > 0) bar.set_time_limit(60 * options.max_minutes);
    for (; step < t.steps; ++step) {
      if (options.max_minutes > 0 && parallel.any(elapsed() > 60 * options.max_minutes)) break;
      const std::optional<TrainingBatch> batch = loader->next();
      if (!batch) throw std::runtime_error("the training data loader ended unexpectedly");
      nn::apply_warmup_constant(adam, step, t.warmup_steps);
      adam.zero_grad();
      const Losses l = compute_losses(model, *batch, t);
      // The whole batch's losses (over every process's shard).
      const std::vector<double> losses = parallel.batch_means({l.total.item(), l.infonce.item(), l.mask.item()});
      const double loss = losses[0];
      if (!std::isfinite(loss))
        throw std::runtime_error("step " + std::to_string(step) + ": the " +
                                 (std::isfinite(losses[1]) ? "mask" : "InfoNCE") + " loss is not finite (InfoNCE " +
                                 std::to_string(losses[1]) + ", mask " + std::to_string(losses[2]) + ")" +
                                 kept_checkpoint(checkpoint));
      // Scaled by this shard's share of the batch, the gradients sum to the whole batch's.
      mul(l.total, parallel.weight()).backward();
      parallel.sum_gradients(trainable);
      const std::string bad = nn::first_non_finite_gradient(model);
      if (!bad.empty())
        throw std::runtime_error("step " + std::to_string(step) + ": the gradient of " + bad + " is not finite" +
                                 kept_checkpoint(checkpoint));
      if (t.grad_clip > 0) nn::clip_grad_norm(trainable, t.grad_clip);
      adam.step();
      result.last_loss = loss;
      if (root && (step % t.log_every == 0 || step + 1 == t.steps)) {
        log << nlohmann::json{{"step", step},
                              {"loss", loss},
                              {"infonce", losses[1]},
                              {"mask", losses[2]},
                              {"lr", adam.groups()[0].lr},
                              {"seconds", elapsed()}}
                   .dump()
            << "\n"
            << std::flush;
      }
      char status[64];
      std::snprintf(status, sizeof(status), "loss %.4f", loss);
      bar.set_status(status);
      bar.advance();
      if ((step + 1) % t.checkpoint_every == 0) save(step + 1, loss);
    }
  }
  if (step > result.first_step && step % t.checkpoint_every != 0) save(step, result.last_loss);
  result.last_step = step;
  result.seconds = elapsed();
  result.checkpoint = checkpoint;
  return result;
}

}  // namespace rag6d
