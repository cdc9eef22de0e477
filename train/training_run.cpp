#include "train/training_run.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

#include "core/atomic_file.h"
#include "core/autograd.h"
#include "core/log.h"
#include "core/ops.h"
#include "models/losses.h"
#include "nn/non_finite.h"
#include "train/checkpoint.h"
#include "train/input_normalization.h"
#include "train/loss_curve.h"
#include "train/network_knowledge_base.h"

namespace rag6d {

namespace fs = std::filesystem;

std::string run_checkpoint_path(const LoadedConfig& c) {
  return c.resolve(c.config.train.out) + "/checkpoint.safetensors";
}
std::string run_log_path(const LoadedConfig& c) { return c.resolve(c.config.train.out) + "/log.jsonl"; }

namespace {

constexpr uint64_t kKeyNoiseStream = 21;  // derive_seed stream of the InfoNCE key noise

// The run config with its paths made absolute: RUN/config.json then means the same from anywhere
// (`rag6d report RUN` reads it).
nlohmann::json self_contained_config(const LoadedConfig& c) {
  nlohmann::json j = c.config;
  for (const char* key : {"/dataset/root", "/kb/out", "/train/out"}) {
    const nlohmann::json::json_pointer at(key);
    j[at] = fs::absolute(c.resolve(j[at].get<std::string>())).lexically_normal().string();
  }
  for (auto& [name, encoder] : j["model"].items())
    if (encoder.is_object() && encoder.contains("weights") && encoder["weights"].is_string() &&
        !encoder["weights"].get<std::string>().empty())
      encoder["weights"] = fs::absolute(c.resolve(encoder["weights"].get<std::string>())).lexically_normal().string();
  return j;
}

std::vector<Tensor> trainable_parameters(nn::Module& model) {
  std::vector<Tensor> trainable;
  for (const Tensor& p : model.parameters())
    if (p.requires_grad()) trainable.push_back(p);
  return trainable;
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

// The run folder, created by rank 0, which refuses to overwrite a run unless it resumes it.
std::string prepare_run_folder(const LoadedConfig& c, const TrainOptions& options, bool root) {
  const std::string out_dir = c.resolve(c.config.train.out), checkpoint = run_checkpoint_path(c);
  if (root) create_output_folder(out_dir, "the run folder");
  if (root && !options.resume && fs::exists(checkpoint))
    throw std::runtime_error(checkpoint + " exists: pass --resume to continue that run, or choose another train.out");
  return out_dir;
}

}  // namespace

Losses compute_losses(Rag6dModel& model, const TrainingBatch& batch, const TrainConfig& t) {
  Losses l;
  l.output = model.forward(batch.images, batch.obj_ids);
  const NetworkOutput& out = l.output;
  std::vector<Generator> noise;  // per item, from its stream position: the same in any data-parallel shard
  std::vector<Generator*> item_noise;
  for (int64_t b = 0; b < batch.size(); ++b)
    noise.emplace_back(derive_seed(t.seed, {kKeyNoiseStream, static_cast<uint64_t>(batch.first_position + b)}));
  for (Generator& g : noise) item_noise.push_back(&g);
  l.infonce = infonce_loss(out.queries, *model.keys, batch.obj_ids, batch.samples, t.key_noise, item_noise);
  const MaskLoss kind = t.mask_loss == "bce" ? MaskLoss::BinaryCrossEntropy : MaskLoss::L1;
  l.mask = mask_loss(out.mask_logits, batch.masks, kind);
  Tensor masks = l.mask;
  if (out.whole_mask_logits.defined()) {
    l.whole_mask = mask_loss(out.whole_mask_logits, batch.whole_masks, kind);
    masks = add(masks, l.whole_mask);
  }
  l.total = add(l.infonce, mul(masks, t.mask_weight));
  if (t.retrieval_weight > 0) {
    l.retrieval = retrieval_loss(*model.respc, *model.keys, out.image_features, out.point_features, batch.obj_ids,
                                 batch.samples, model.config.crop);
    l.total = add(l.total, mul(l.retrieval, t.retrieval_weight));
  }
  return l;
}

TrainingRun::TrainingRun(const LoadedConfig& c, const TrainOptions& options)
    : config_(c),
      options_(options),
      parallel(ProcessGroup::world(), c.config.train.batch),
      root_(parallel.is_root()),
      out_dir_(prepare_run_folder(c, options, root_)),
      checkpoint_(run_checkpoint_path(c)),
      log_path_(run_log_path(c)),
      run_model_(build_run_model(c)),
      model(*run_model_.model),
      trainable(trainable_parameters(model)),
      adam({{trainable, c.config.train.lr}}),
      data_(open_training_data(c)) {
  const TrainConfig& t = settings();
  model.train();
  if (t.sync_batchnorm) parallel.synchronise_batchnorm(model);
  if (options.resume && root_) {
    if (!fs::exists(checkpoint_)) throw std::runtime_error(checkpoint_ + ": no checkpoint to resume from");
    const CheckpointInfo info = load_checkpoint(checkpoint_, model, &adam);
    check_input_normalization(info.config_json, c.config.model, checkpoint_);
    first_step_ = info.step;
    resumed_loss_ = info.loss;
  }
  parallel.broadcast_state(model, adam, first_step_);
  if (model.uses_network_knowledge()) {
    knowledge_views_ = render_network_knowledge_views(c, run_model_.knowledge);
    if (first_step_ == 0) refresh_network_knowledge(model, knowledge_views_, c.config.model.input_normalization, true);
  }
  if (root_) {
    const std::vector<std::string> earlier = log_lines_up_to(log_path_, first_step_);
    write_text_atomically(log_path_, [&] {
      std::string s;
      for (const auto& line : earlier) s += line + "\n";
      return s;
    }());
    write_text_atomically(out_dir_ + "/config.json", self_contained_config(c).dump(2) + "\n");
  }
  parallel.require_same(
      nlohmann::json(c.config).dump() + describe(data_.index) + std::to_string(data_.instances.train.size()),
      "the run config or the training instances (each machine needs the same config and data)");
  loader_ = training_loader(data_, c.config, first_step_, parallel.rank(), parallel.size());
  if (root_ && !quiet())
    std::fprintf(stderr, "training on %s (%lld instances): %s\n", data_.split.c_str(),
                 static_cast<long long>(loader_->instances()), describe(data_.index).c_str());
  if (root_) {
    log_.open(log_path_, std::ios::app);
    log_ << data_log_line(data_, *loader_, first_step_).dump() << "\n" << std::flush;
  }
  start_ = std::chrono::steady_clock::now();
}

double TrainingRun::seconds() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool TrainingRun::out_of_time() const {
  return options_.max_minutes > 0 && parallel.any(seconds() > 60 * options_.max_minutes);
}

TrainingBatch TrainingRun::next_batch() {
  std::optional<TrainingBatch> batch = loader_->next();
  if (!batch) throw std::runtime_error("the training data loader ended unexpectedly");
  return std::move(*batch);
}

void TrainingRun::refresh_knowledge(int64_t step) {
  if (!model.uses_network_knowledge() || step == 0 || step % config_.config.kb.refresh_every != 0) return;
  refresh_network_knowledge(model, knowledge_views_, config_.config.model.input_normalization, false);
  // Without synchronised BatchNorm each process has its own running statistics: the root's KB holds.
  std::vector<Tensor> features;
  for (size_t i = 0; i < model.network_knowledge->size(); ++i) features.push_back((*model.network_knowledge)[i].features);
  parallel.broadcast_values(features, "broadcasting the knowledge-base features");
}

void TrainingRun::log_step(int64_t step, const StepLosses& l) {
  if (!root_ || (step % settings().log_every != 0 && step + 1 != settings().steps)) return;
  nlohmann::json line{{"step", step},       {"loss", l.total},
                      {"infonce", l.infonce}, {"mask", l.mask},
                      {"lr", adam.groups()[0].lr}, {"seconds", seconds()}};
  if (std::isfinite(l.whole_mask)) line["whole_mask"] = l.whole_mask;
  if (std::isfinite(l.retrieval)) line["retrieval"] = l.retrieval;
  log_ << line.dump() << "\n" << std::flush;
}

std::string TrainingRun::kept_checkpoint() const {
  return fs::exists(checkpoint_) ? "; the last good checkpoint is " + checkpoint_ + " (step " +
                                       std::to_string(read_checkpoint_info(checkpoint_).step) + ")"
                                 : "; no checkpoint was written yet";
}

void TrainingRun::save_checkpoint(int64_t step, double loss) {
  parallel.require_same_parameters(trainable);
  if (!root_) return;
  // Finite gradients can still step a parameter to inf (a huge lr): never save such a model.
  const std::string bad = nn::first_non_finite_parameter(model);
  if (!bad.empty())
    throw std::runtime_error("step " + std::to_string(step - 1) + ": the parameter " + bad + " is not finite" +
                             kept_checkpoint());
  CheckpointInfo info{0, nlohmann::json(config_.config).dump(), "per-step seeds from train.seed", 0};
  info.step = step;
  info.loss = loss;
  rag6d::save_checkpoint(checkpoint_, model, &adam, info);
  if (settings().validation_images > 0)
    if (auto v = validation_loader(data_, config_.config)) {
      const double vl = validation_loss(model, *v, settings());
      log_ << nlohmann::json{{"step", step}, {"validation_loss", vl}}.dump() << "\n" << std::flush;
    }
  write_loss_curve(out_dir_ + "/loss_curve.png", loss_panels(log_path_, settings()));
}

}  // namespace rag6d
