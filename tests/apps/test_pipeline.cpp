#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "apps/run_command.h"
#include "core/strict_json.h"
#include "test_data.h"

using rag6d::test::run_rag6d;
namespace fs = std::filesystem;

// The whole pipeline on the built-in objects at toy size: every command runs and hands valid files
// to the next (the numbers mean nothing after two training steps).
TEST_CASE("objects -> synth -> kb -> train -> infer -> eval runs end to end") {
  const fs::path root = rag6d::test::temp_dir("pipeline");
  const std::string data = (root / "data").string();
  auto run = [](const std::string& args) {
    const auto r = run_rag6d("--quiet " + args);
    INFO(args << "\n" << r.output);
    REQUIRE(r.status == 0);
    return r.output;
  };
  run("objects --out " + data + " --resolution 10");
  run("synth --models " + data + "/models --out " + data + " --scenes 1 --images 3 --width 320 --height 240");
  run("synth --models " + data + "/models --out " + data + " --split test --scenes 1 --images 2 --width 320 --height 240");

  nlohmann::json c = rag6d::read_json_file(rag6d::test::source_dir() + "/configs/tiny.json");
  c["dataset"] = {{"root", "data"}, {"min_px_count_visib", 100}};
  c["kb"]["out"] = "kb";
  c["kb"]["points"] = 64;
  c["train"] = {{"out", "run"}, {"batch", 2}, {"steps", 2}, {"n_pos", 32}, {"n_neg", 32}, {"workers", 1}};
  c["infer"] = {{"hypotheses", 200}, {"scored", 50}, {"surface_points", 500}};
  const std::string config = (root / "run.json").string();
  std::ofstream(config) << c.dump(1);

  run("kb --config " + config);
  run("train --config " + config);
  const std::string csv = (root / "tiny_builtin-test.csv").string();
  const std::string infer = run("infer --config " + config + " --checkpoint " + (root / "run" / "checkpoint.safetensors").string() +
                                " --out " + csv);
  CHECK(infer.find("ground-truth boxes") != std::string::npos);
  const std::string scores = (root / "scores.json").string();
  run("eval --dataset " + data + " --split test --results " + csv + " --out " + scores);
  const nlohmann::json s = rag6d::read_json_file(scores);
  CHECK(s.contains("bop19_average_recall_mssd"));
  CHECK(s.contains("bop19_average_recall_mspd"));
  fs::remove_all(root);
}

TEST_CASE("rag6d demo completes a short run and prints the AR") {
  const fs::path out = rag6d::test::temp_dir("demo");
  const auto r = run_rag6d("--quiet demo --out " + out.string() + " --minutes 0.05 --images 8");
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(r.output.find("bop19_average_recall_mspd") != std::string::npos);
  CHECK(fs::exists(out / "run" / "loss_curve.png"));
  fs::remove_all(out);
}
