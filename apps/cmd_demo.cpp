// rag6d demo: the whole pipeline on the built-in objects, by running the other commands in turn:
// objects -> synth (train and test) -> kb -> train (time-boxed) -> infer (GT boxes) -> eval.
#include <chrono>
#include <cstdio>
#include <filesystem>

#include "apps/commands.h"
#include "core/atomic_file.h"
#include "core/strict_json.h"

namespace rag6d::cli {

namespace {

// Runs `command` with the given option values (the rest take their defaults).
void run_step(const Command& command, const std::vector<std::pair<std::string, std::string>>& values) {
  std::vector<std::string> argv;
  for (const auto& [name, value] : values) {
    argv.push_back("--" + name);
    if (!value.empty()) argv.push_back(value);
  }
  std::printf("\n== rag6d %s\n", command.name.c_str());
  std::fflush(stdout);
  const int status = command.run(parse(command, argv));
  if (status != 0) throw std::runtime_error("rag6d " + command.name + " failed with status " + std::to_string(status));
}

int run_demo(const Args& args) {
  namespace fs = std::filesystem;
  const fs::path out = fs::absolute(args.get("out"));
  const std::string data = (out / "data").string(), config = (out / "run.json").string();
  const int images = args.get_int("images");
  if (images < 2) throw UsageError("--images must be at least 2");
  const double minutes = args.get_double("minutes");
  if (!(minutes > 0)) throw UsageError("--minutes must be positive");
  create_output_folder(out.string(), "the demo folder");
  const auto start = std::chrono::steady_clock::now();

  run_step(cmd_objects, {{"out", data}, {"resolution", "24"}});
  const std::string per_scene = std::to_string(std::max(1, images / 4));
  run_step(cmd_synth, {{"models", data + "/models"},
                       {"out", data},
                       {"scenes", "4"},
                       {"images", per_scene},
                       {"width", "320"},
                       {"height", "240"}});
  run_step(cmd_synth, {{"models", data + "/models"},
                       {"out", data},
                       {"split", "test"},
                       {"scenes", "1"},
                       {"images", "4"},
                       {"width", "320"},
                       {"height", "240"},
                       {"seed", "7"}});

  // The tiny network of configs/tiny.json over the demo data, time-boxed training.
  nlohmann::json c = read_json_file(std::string(RAG6D_SOURCE_DIR) + "/configs/tiny.json");
  c["dataset"] = {{"root", "data"}, {"min_px_count_visib", 256}};
  c["kb"]["out"] = "kb";
  // BCE: the paper's L1 mask loss settles on the all-background mask in a few minutes of training,
  // leaving the pose module no pixels (docs/design-decisions.md).
  c["train"] = {{"out", "run"}, {"batch", 8},         {"steps", 100000},        {"n_pos", 256},  {"n_neg", 256},
                {"lr", 1e-3},   {"mask_loss", "bce"}, {"checkpoint_every", 50}, {"log_every", 5}};
  c["infer"] = {{"hypotheses", 2000}, {"scored", 200}, {"surface_points", 5000}, {"downsample", 1}};
  write_text_atomically(config, c.dump(2) + "\n");

  run_step(cmd_kb, {{"config", config}});
  const bool resume = fs::exists(out / "run" / "checkpoint.safetensors");
  std::vector<std::pair<std::string, std::string>> train = {{"config", config}, {"minutes", args.get("minutes")}};
  if (resume) train.push_back({"resume", ""});
  run_step(cmd_train, train);
  const std::string csv = (out / "rag6ddemo_builtin-test.csv").string(), scores = (out / "scores.json").string();
  run_step(cmd_infer, {{"config", config},
                       {"checkpoint", (out / "run" / "checkpoint.safetensors").string()},
                       {"out", csv},
                       {"overlays", "4"}});
  run_step(cmd_eval, {{"dataset", data}, {"split", "test"}, {"results", csv}, {"out", scores}});

  const nlohmann::json s = read_json_file(scores);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("\n== demo finished in %.0f s\n", seconds);
  for (const char* key :
       {"bop19_average_recall", "bop19_average_recall_vsd", "bop19_average_recall_mssd", "bop19_average_recall_mspd"})
    if (s.contains(key)) std::printf("  %-28s %.4f\n", key, s[key].get<double>());
  std::printf("  loss curve: %s\n  results:    %s\n  scores:     %s\n  overlays:   %s\n",
              (out / "run" / "loss_curve.png").string().c_str(), csv.c_str(), scores.c_str(),
              (out / "rag6ddemo_builtin-test_overlays").string().c_str());
  return 0;
}

}  // namespace

const Command cmd_demo{"demo",
                       "Run the whole pipeline on the built-in objects and print the BOP scores.\n"
                       "objects -> synth (train, test) -> kb -> train for --minutes -> infer -> eval, in OUT.\n"
                       "A few CPU minutes of training give a barely trained network: the scores show the\n"
                       "pipeline works end to end, not what the method reaches. Rerunning resumes the training.",
                       {{"out", "DIR", "demo folder", "demo"},
                        {"minutes", "M", "training time", "5"},
                        {"images", "N", "synthetic training images", "40"}},
                       run_demo};

}  // namespace rag6d::cli
