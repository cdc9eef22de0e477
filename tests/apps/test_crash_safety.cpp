// Crash safety of the long-running commands, the short version of scripts/crash_safety.sh: a
// SIGKILL (OOM killer, pulled plug) leaves a checkpoint that loads and resumes, and a dataset in
// which every listed image has its files.
#include <catch2/catch.hpp>

#include <chrono>
#include <fstream>
#include <functional>
#include <thread>

#include "apps/run_command.h"
#include "core/strict_json.h"
#include "test_data.h"
#include "train/checkpoint.h"

using namespace rag6d;
using test::run_rag6d;
namespace fs = std::filesystem;

namespace {

// Polls `ready` every 20 ms for up to three minutes (sanitizer builds are slow).
bool wait_for(const std::function<bool()>& ready) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::minutes(3);
  while (std::chrono::steady_clock::now() < deadline) {
    if (ready()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

// The step of the checkpoint, or -1 while there is none.
int64_t checkpoint_step(const std::string& path) {
  if (!fs::exists(path)) return -1;
  return read_checkpoint_info(path).step;  // throws if a kill ever left it corrupt
}

void write_run_config(const fs::path& root, int steps) {
  nlohmann::json c = read_json_file(test::source_dir() + "/configs/tiny.json");
  c["dataset"] = {{"root", "data"}, {"min_px_count_visib", 100}};
  c["kb"]["out"] = "kb";
  c["kb"]["points"] = 64;
  c["train"] = {{"out", "run"},          {"batch", 2},     {"steps", steps}, {"n_pos", 32}, {"n_neg", 32},
                {"checkpoint_every", 1}, {"log_every", 1}, {"workers", 1},   {"lr", 1e-3},  {"warmup_steps", 1}};
  std::ofstream((root / "run.json").string()) << c.dump(1);
}

}  // namespace

TEST_CASE("rag6d train killed by SIGKILL resumes from its last checkpoint") {
  const fs::path root = test::temp_dir("crash_train");
  const std::string data = (root / "data").string(), config = (root / "run.json").string();
  REQUIRE(run_rag6d("--quiet objects --out " + data + " --resolution 8").status == 0);
  REQUIRE(run_rag6d("--quiet synth --models " + data + "/models --out " + data +
                    " --scenes 1 --images 3 --width 160 --height 120 --objects-per-image 3")
              .status == 0);
  write_run_config(root, 1000);
  REQUIRE(run_rag6d("--quiet kb --config " + config).status == 0);

  const std::string checkpoint = (root / "run" / "checkpoint.safetensors").string();
  const pid_t pid = test::spawn_rag6d("--quiet --threads 1 train --config " + config);
  const bool checkpointed = wait_for([&] { return checkpoint_step(checkpoint) >= 2; });
  test::kill_rag6d(pid);
  REQUIRE(checkpointed);
  const int64_t killed_at = checkpoint_step(checkpoint);
  REQUIRE(killed_at < 1000);

  write_run_config(root, static_cast<int>(killed_at) + 2);  // the resumed run stops two steps later
  const auto r = run_rag6d("--quiet --threads 1 train --config " + config + " --resume");
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.output,
             Catch::Contains("trained steps " + std::to_string(killed_at) + ".." + std::to_string(killed_at + 2)));
  CHECK(checkpoint_step(checkpoint) == killed_at + 2);
  // One log line per step, none repeated: the killed run's lines after its checkpoint were dropped.
  std::ifstream log((root / "run" / "log.jsonl").string());
  std::string line;
  int64_t expected_step = 0;
  while (std::getline(log, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("loss")) CHECK(j["step"].get<int64_t>() == expected_step++);
  }
  CHECK(expected_step == killed_at + 2);
  // A save the kill interrupted left a temporary file; the next save removed it.
  for (const auto& entry : fs::directory_iterator(root / "run"))
    CHECK(entry.path().filename().string().find(".tmp.") == std::string::npos);
  fs::remove_all(root);
}

TEST_CASE("rag6d synth killed by SIGKILL mid-scene leaves a valid dataset, and a rerun completes it") {
  const fs::path root = test::temp_dir("crash_synth");
  const std::string models = (root / "objects").string(), data = (root / "data").string();
  REQUIRE(run_rag6d("--quiet objects --out " + models + " --resolution 8").status == 0);
  const std::string synth = "--quiet --threads 1 synth --models " + models + "/models --out " + data +
                            " --scenes 12 --images 2 --width 160 --height 120 --objects-per-image 3";
  const pid_t pid = test::spawn_rag6d(synth);
  const bool started = wait_for([&] { return fs::is_directory(data + "/train/000000"); });
  test::kill_rag6d(pid);
  REQUIRE(started);
  REQUIRE_FALSE(fs::is_directory(data + "/train/000011"));  // killed before the end

  auto check = run_rag6d("check --dataset " + data);
  INFO(check.output);
  CHECK(check.status == 0);
  const auto rerun = run_rag6d(synth);
  INFO(rerun.output);
  REQUIRE(rerun.status == 0);
  CHECK_THAT(rerun.output, Catch::Contains("kept from an earlier run"));
  check = run_rag6d("check --dataset " + data);
  CHECK(check.status == 0);
  CHECK_THAT(check.output, Catch::Contains("valid, 12 scenes, 24 images"));
  for (const auto& entry : fs::directory_iterator(data + "/train"))
    CHECK(entry.path().filename().string().find("partial") == std::string::npos);
  fs::remove_all(root);
}
