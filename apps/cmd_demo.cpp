// rag6d demo: the whole pipeline on the built-in objects, by running the other commands in turn:
// objects -> synth (train and test) -> kb -> train -> infer (GT boxes) -> eval -> report.
// By default the training starts from the demo checkpoint in configs/demo/ (made by `rag6d train`
// with configs/demo/run.json, configs/demo/README.md) and fine-tunes it for --minutes; with
// --from-scratch it starts from the random initialisation (docs/design-decisions.md).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <set>

#include "apps/commands.h"
#include "core/atomic_file.h"
#include "core/strict_json.h"
#include "train/checkpoint.h"

namespace rag6d::cli {

namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

// The demo checkpoint's data is 24 scenes of 50 images; the demo renders them again (or the first
// scenes of them) so that fine-tuning continues on the data the checkpoint learned from: on fewer
// images it overfits within minutes (200 images: validation InfoNCE 5.07 -> 5.28 in 391 steps).
constexpr int kImagesPerScene = 50;
// 40 test images (about 200 instances): 16 are too few to measure AR by (the same network scored
// 0.30 on the 16 of seed 7 and 0.415 on 40 of seed 8).
constexpr int kTestScenes = 4, kTestImagesPerScene = 10;

const fs::path kDemoFolder = fs::path(RAG6D_SOURCE_DIR) / "configs" / "demo";

// The checkpoint learned from data rendered with the `rag6d synth` options recorded beside it. After
// a change to synth the demo's renders are no longer that data, and fine-tuning starts on unfamiliar
// images (a change of the exposure and noise defaults cost the demo 0.03 AR). Returns the options
// that differ, "" when none (the images per scene may: the demo renders the first ones again).
std::string synth_options_changed_since_checkpoint(const fs::path& split_dir) {
  const nlohmann::json made = read_json_file((kDemoFolder / "synth_options.json").string());
  const nlohmann::json now = read_json_file((split_dir / "synth_options.json").string());
  std::set<std::string> keys;
  for (const nlohmann::json* options : {&made, &now})
    for (const auto& item : options->items()) keys.insert(item.key());
  std::string changed;
  for (const std::string& key : keys)
    if (key != "images_per_scene" && made.value(key, nlohmann::json()) != now.value(key, nlohmann::json()))
      changed += (changed.empty() ? "" : ", ") + key;
  return changed;
}

// Runs `command` with the given option values (the rest take their defaults); returns its seconds.
double run_step(const Command& command, const std::vector<std::pair<std::string, std::string>>& values) {
  std::vector<std::string> argv;
  for (const auto& [name, value] : values) {
    argv.push_back("--" + name);
    if (!value.empty()) argv.push_back(value);
  }
  std::printf("\n== rag6d %s\n", command.name.c_str());
  std::fflush(stdout);
  const auto start = Clock::now();
  const int status = command.run(parse(command, argv));
  if (status != 0) throw std::runtime_error("rag6d " + command.name + " failed with status " + std::to_string(status));
  return std::chrono::duration<double>(Clock::now() - start).count();
}

int run_demo(const Args& args) {
  const fs::path out = fs::absolute(args.get("out"));
  const std::string data = (out / "data").string(), config = (out / "run.json").string();
  const int images = args.get_int("images");
  if (images < 2) throw UsageError("--images must be at least 2");
  const double minutes = args.get_double("minutes");
  if (!(minutes > 0)) throw UsageError("--minutes must be positive");
  const bool from_scratch = args.flag("from-scratch");
  const fs::path shipped = kDemoFolder / "checkpoint.safetensors";
  if (!from_scratch && !fs::exists(shipped))
    throw std::runtime_error(shipped.string() + " is missing: run with --from-scratch, or remake it (" +
                             (kDemoFolder / "README.md").string() + ")");
  create_output_folder(out.string(), "the demo folder");
  const auto start = Clock::now();
  nlohmann::ordered_json timings;

  timings["objects"] = run_step(cmd_objects, {{"out", data}, {"resolution", "24"}});
  const int scenes = (images + kImagesPerScene - 1) / kImagesPerScene;
  const std::string per_scene = std::to_string(std::min(images, kImagesPerScene));
  timings["synth (train)"] = run_step(cmd_synth, {{"models", data + "/models"},
                                                  {"out", data},
                                                  {"scenes", std::to_string(scenes)},
                                                  {"images", per_scene},
                                                  {"width", "320"},
                                                  {"height", "240"}});
  timings["synth (test)"] = run_step(cmd_synth, {{"models", data + "/models"},
                                                 {"out", data},
                                                 {"split", "test"},
                                                 {"scenes", std::to_string(kTestScenes)},
                                                 {"images", std::to_string(kTestImagesPerScene)},
                                                 {"width", "320"},
                                                 {"height", "240"},
                                                 {"seed", "7"}});
  const std::string stale = from_scratch ? "" : synth_options_changed_since_checkpoint(fs::path(data) / "train");
  // The demo config, paths relative to the demo folder (docs/design-decisions.md says why these values).
  nlohmann::json demo_config = read_json_file((kDemoFolder / "run.json").string());
  // A short demo (--images) keeps most of its images for training: at most a quarter are held out.
  nlohmann::json& held_out = demo_config["train"]["validation_images"];
  held_out = std::min(held_out.get<int>(), scenes * std::min(images, kImagesPerScene) / 4);
  write_text_atomically(config, demo_config.dump(2) + "\n");
  timings["kb"] = run_step(cmd_kb, {{"config", config}});

  const fs::path run = out / "run", checkpoint = run / "checkpoint.safetensors";
  const bool resume = fs::exists(checkpoint);
  int64_t first_step = 0;
  if (resume) {
    first_step = read_checkpoint_info(checkpoint.string()).step;
  } else if (!from_scratch) {
    // The shipped run: its checkpoint and its log (so that the loss curves show the whole training).
    fs::create_directories(run);
    fs::copy_file(shipped, checkpoint, fs::copy_options::overwrite_existing);
    fs::copy_file(kDemoFolder / "log.jsonl", run / "log.jsonl", fs::copy_options::overwrite_existing);
    first_step = read_checkpoint_info(checkpoint.string()).step;
  }
  std::vector<std::pair<std::string, std::string>> train = {{"config", config}, {"minutes", args.get("minutes")}};
  if (fs::exists(checkpoint)) train.push_back({"resume", ""});
  timings["train"] = run_step(cmd_train, train);
  const int64_t last_step = read_checkpoint_info(checkpoint.string()).step;

  const std::string csv = (out / "rag6ddemo_builtin-test.csv").string(), scores = (out / "scores.json").string();
  timings["infer"] =
      run_step(cmd_infer, {{"config", config}, {"checkpoint", checkpoint.string()}, {"out", csv}, {"overlays", "4"}});
  timings["eval"] = run_step(cmd_eval, {{"dataset", data}, {"split", "test"}, {"results", csv}, {"out", scores}});
  const std::string timings_path = (out / "timings.json").string(), report = (out / "report.html").string();
  write_text_atomically(timings_path, timings.dump(2) + "\n");
  run_step(cmd_report,
           {{"config", config}, {"results", csv}, {"scores", scores}, {"timings", timings_path}, {"out", report}});

  const nlohmann::json s = read_json_file(scores);
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::printf("\n== demo finished in %.0f s\n", seconds);
  std::printf("What it did: rendered %d training and %d test images (320x240) of the 6 built-in objects;\n",
              scenes * std::min(images, kImagesPerScene), kTestScenes * kTestImagesPerScene);
  if (resume)
    std::printf("resumed the training in %s (steps %lld..%lld) for %s minutes;\n", run.string().c_str(),
                static_cast<long long>(first_step), static_cast<long long>(last_step), args.get("minutes").c_str());
  else if (from_scratch)
    std::printf("trained configs/demo/run.json from its random initialisation for %s minutes (%lld steps);\n",
                args.get("minutes").c_str(), static_cast<long long>(last_step));
  else
    std::printf(
        "started from the demo checkpoint (%lld steps of rag6d train, configs/demo/README.md) and\n"
        "fine-tuned it for %s minutes (steps %lld..%lld);\n",
        static_cast<long long>(first_step), args.get("minutes").c_str(), static_cast<long long>(first_step),
        static_cast<long long>(last_step));
  if (!stale.empty())
    std::printf(
        "note: the demo checkpoint was made from renders with other synth options (%s) than today's\n"
        "  `rag6d synth`, so it starts on unfamiliar images; remake it with scripts/make-demo-checkpoint.sh;\n",
        stale.c_str());
  std::printf(
      "estimated the poses of the %d test instances from their ground-truth boxes (RGB, then depth\n"
      "refinement and ICP) and scored them as the BOP toolkit does:\n",
      s.value("instances", 0));
  for (const char* key :
       {"bop19_average_recall", "bop19_average_recall_vsd", "bop19_average_recall_mssd", "bop19_average_recall_mspd"})
    if (s.contains(key)) std::printf("  %-28s %.4f\n", key, s[key].get<double>());
  std::printf(
      "  report:     %s   <- open this in a browser\n  loss curve: %s\n  results:    %s\n"
      "  scores:     %s\n  overlays:   %s\n",
      report.c_str(), (run / "loss_curve.png").string().c_str(), csv.c_str(), scores.c_str(),
      (out / "rag6ddemo_builtin-test_overlays").string().c_str());
  return 0;
}

}  // namespace

const Command cmd_demo{"demo",
                       "Run the whole pipeline on the built-in objects and print the BOP scores.\n"
                       "objects -> synth (train, test) -> kb -> train -> infer -> eval -> report, in OUT.\n"
                       "The training fine-tunes the demo checkpoint of configs/demo/ for --minutes; with\n"
                       "--from-scratch it starts from random weights (which needs far longer to find the\n"
                       "objects). Rerunning resumes the training in OUT.",
                       {{"out", "DIR", "demo folder", "demo"},
                        {"minutes", "M", "training time", "3"},
                        {"images", "N", "synthetic training images (50 per scene; the checkpoint's own 1200 by default)", "1200"},
                        {"from-scratch", "", "train from the random initialisation, not the demo checkpoint", ""}},
                       run_demo};

}  // namespace rag6d::cli
