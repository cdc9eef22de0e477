// rag6d pretrain: self-supervised pretraining of a run config's ViT on renders of its CAD models
// (train/vit_pretraining.h), for machines without DINOv2 weights.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "apps/commands.h"
#include "apps/vit_objects.h"
#include "core/atomic_file.h"
#include "core/progress_bar.h"
#include "models/encoders.h"
#include "train/checkpoint.h"
#include "train/vit_pretraining.h"

namespace rag6d::cli {

namespace fs = std::filesystem;

namespace {

// "<config folder>/<config name>.vit.safetensors"
std::string default_weights_path(const LoadedConfig& c) {
  return (fs::path(c.base_dir) / (fs::path(c.path).stem().string() + ".vit.safetensors")).string();
}

// "w.safetensors" -> "w.checkpoint.safetensors"
std::string checkpoint_path(const std::string& weights) {
  fs::path p(weights);
  return (p.parent_path() / (p.stem().string() + ".checkpoint" + p.extension().string())).string();
}

int run_pretrain(const Args& args) {
  const LoadedConfig config = load_run_config(args.get("config"));
  require_vit(config, "pretrain");
  VitPretrainingOptions options;
  options.steps = args.get_int("steps");
  options.seed = static_cast<uint64_t>(args.get_int("seed"));
  options.lr = args.get_double("lr");
  options.input_normalization = config.config.model.input_normalization;
  const double minutes = args.get_double("minutes");
  if (options.steps <= 0) throw UsageError("--steps must be positive");
  if (minutes < 0) throw UsageError("--minutes must not be negative");
  if (!(options.lr > 0)) throw UsageError("--lr must be positive");
  VitPretrainingFiles files;
  files.weights = args.has("out") ? args.get("out") : default_weights_path(config);
  files.checkpoint = checkpoint_path(files.weights);
  const bool resume = args.flag("resume");
  // Every input is checked before anything is written.
  if (resume && !fs::exists(files.checkpoint))
    throw std::runtime_error(files.checkpoint + ": no checkpoint to resume (drop --resume to start afresh)");
  if (!resume && fs::exists(files.checkpoint))
    throw std::runtime_error(files.checkpoint + ": a pretraining checkpoint exists; pass --resume to continue it, or "
                             "delete it to start afresh");
  check_output_file(files.weights);
  check_output_file(files.checkpoint);
  ViewBackgrounds backgrounds = args.has("textures") ? ViewBackgrounds(args.get("textures")) : ViewBackgrounds();
  const ViewObjects objects = load_view_objects(config, args.get("models"));

  VitConfig start = config.config.model.vit;
  start.weights.clear();  // from the seeded random initialisation (or the checkpoint)
  auto vit = make_vit(start, config.base_dir);
  Renderer renderer;
  ObjectViewOptions view_options;
  view_options.size = config.config.model.crop;
  ObjectViewRenderer views(objects.meshes, renderer, std::move(backgrounds), view_options);
  std::printf(
      "pretraining the %d-d, %d-block ViT on %zu objects of %s (%s backgrounds), %dx%d views, "
      "input normalisation %s\n",
      start.embed_dim, start.depth, objects.meshes.size(), objects.models_dir.c_str(),
      args.has("textures") ? "photograph" : "procedural", view_options.size, view_options.size,
      options.input_normalization.c_str());
  std::fflush(stdout);

  const auto t0 = std::chrono::steady_clock::now();
  VitPretrainingReport report;
  {
    const long done = resume ? static_cast<long>(read_checkpoint_info(files.checkpoint).step) : 0;
    ProgressBar bar("pretrain", static_cast<long>(options.steps), "steps", done);
    report = pretrain_vit(*vit, views, options, files, resume, minutes * 60, [&](int64_t, double loss) {
      char status[64];
      std::snprintf(status, sizeof status, "loss %.4f", loss);
      bar.set_status(status);
      bar.advance();
    });
  }
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const int64_t trained = report.last_step - report.first_step;
  std::printf("pretrained steps %lld..%lld in %.1f s (%.3f s/step), mean loss of the last interval %.4f%s\n",
              static_cast<long long>(report.first_step), static_cast<long long>(report.last_step), seconds,
              trained ? seconds / trained : 0.0, report.loss, report.finished ? "" : " (stopped by --minutes)");
  std::printf("weights %s (checkpoint %s): set model.vit.weights to the weights file, then rebuild the "
              "knowledge bases (rag6d kb --config CFG)\n",
              files.weights.c_str(), files.checkpoint.c_str());
  return 0;
}

}  // namespace

const Command cmd_pretrain{
    "pretrain",
    "Pretrain a run config's ViT without downloaded weights (docs/weights.md).\n"
    "Dense multi-view contrastive learning on renders of the config's CAD models: pixels showing the\n"
    "same surface point in two views (other pose, light, background, augmentation) are positives.\n"
    "Writes the ViT's weights (its DINOv2 parameter names) for model.vit.weights, and a checkpoint\n"
    "beside them (NAME.checkpoint.safetensors) every 100 steps; deterministic per --seed.",
    {{"config", "CFG", "run config (JSON) whose model.vit is pretrained", "", true},
     {"models", "DIR", "CAD models folder with models_info.json (default: the config's dataset models)", ""},
     {"textures", "DIR", "photographs (.jpg, .jpeg, .png) for backgrounds (default: procedural textures)", ""},
     {"out", "FILE", "weights file (default: CFG's folder/CFG-name.vit.safetensors)", ""},
     {"steps", "N", "total optimizer steps", "3000"},
     {"minutes", "M", "stop after M minutes with a checkpoint (0: run --steps)", "0"},
     {"lr", "LR", "Adam learning rate (linear warm-up over 50 steps)", "0.0005"},
     {"seed", "S", "seed of the views and pixels", "1"},
     {"resume", "", "continue from the checkpoint beside --out", ""}},
    run_pretrain};

}  // namespace rag6d::cli
