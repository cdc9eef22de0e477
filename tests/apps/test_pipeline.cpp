#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "apps/run_command.h"
#include "core/strict_json.h"
#include "test_data.h"

using rag6d::test::run_rag6d;
namespace fs = std::filesystem;

namespace {

// The rows of a results CSV without the time column.
std::vector<std::string> poses_of(const std::string& csv) {
  std::ifstream in(csv);
  std::vector<std::string> rows;
  std::string line;
  while (std::getline(in, line)) rows.push_back(line.substr(0, line.rfind(',')));
  return rows;
}

// Runs `rag6d --quiet ARGS`, which must succeed; its output.
std::string run(const std::string& args) {
  const auto r = run_rag6d("--quiet " + args);
  INFO(args << "\n" << r.output);
  REQUIRE(r.status == 0);
  return r.output;
}

// The built-in objects and a toy synthetic train and test split of them in ROOT/data, and a run
// config ROOT/run.json over them (configs/tiny.json's network, two small steps) with `kb` merged
// into its kb section; the config as JSON.
nlohmann::json make_toy_run(const fs::path& root, const nlohmann::json& kb = {}) {
  const std::string data = (root / "data").string();
  run("objects --out " + data + " --resolution 10");
  run("synth --models " + data + "/models --out " + data + " --scenes 1 --images 3 --width 320 --height 240");
  run("synth --models " + data + "/models --out " + data +
      " --split test --scenes 1 --images 2 --width 320 --height 240");
  nlohmann::json c = rag6d::read_json_file(rag6d::test::source_dir() + "/configs/tiny.json");
  c["dataset"] = {{"root", "data"}, {"min_px_count_visib", 100}};
  c["kb"]["out"] = "kb";
  c["kb"]["points"] = 64;
  if (!kb.is_null()) c["kb"].update(kb);
  c["train"] = {{"out", "run"}, {"batch", 2}, {"steps", 2}, {"n_pos", 32}, {"n_neg", 32}, {"workers", 1}};
  c["infer"] = {{"hypotheses", 200}, {"scored", 50}, {"surface_points", 500}};
  std::ofstream((root / "run.json").string()) << c.dump(1);
  return c;
}

}  // namespace

// The whole pipeline on the built-in objects at toy size: every command runs and hands valid files
// to the next (the numbers mean nothing after two training steps).
TEST_CASE("objects -> synth -> kb -> train -> infer -> eval runs end to end") {
  const fs::path root = rag6d::test::temp_dir("pipeline");
  const std::string data = (root / "data").string();
  nlohmann::json c = make_toy_run(root);
  const std::string config = (root / "run.json").string();
  run("kb --config " + config);
  run("train --config " + config);
  const std::string csv = (root / "tiny_builtin-test.csv").string();
  const std::string infer = run("infer --config " + config + " --checkpoint " +
                                (root / "run" / "checkpoint.safetensors").string() + " --out " + csv);
  CHECK(infer.find("ground-truth boxes") != std::string::npos);

  // Detections equal to the GT boxes (BOP bbox_visib [x, y, w, h] spans w + 1 pixels; a detection
  // box spans w), plus a worse-scoring shifted duplicate that inst_count 1 must drop, give the same poses.
  nlohmann::json detections = nlohmann::json::array();
  const nlohmann::json info = rag6d::read_json_file(data + "/test/000000/scene_gt_info.json");
  const nlohmann::json gt = rag6d::read_json_file(data + "/test/000000/scene_gt.json");
  for (const auto& [im, instances] : info.items())
    for (size_t i = 0; i < instances.size(); ++i) {
      const std::vector<int> b = instances[i]["bbox_visib"];
      const int obj = gt[im][i]["obj_id"];
      detections.push_back({{"scene_id", 0},
                            {"image_id", std::stoi(im)},
                            {"category_id", obj},
                            {"score", 0.9},
                            {"bbox", {b[0], b[1], b[2] + 1, b[3] + 1}},
                            {"time", 0.1}});
      detections.push_back({{"scene_id", 0},
                            {"image_id", std::stoi(im)},
                            {"category_id", obj},
                            {"score", 0.2},
                            {"bbox", {b[0] + 20, b[1], b[2] + 1, b[3] + 1}},
                            {"time", 0.1}});
    }
  const std::string detections_file = (root / "detections.json").string();
  std::ofstream(detections_file) << detections.dump();
  const std::string detected_csv = (root / "tiny-detected_builtin-test.csv").string();
  const std::string detected =
      run("infer --config " + config + " --checkpoint " + (root / "run" / "checkpoint.safetensors").string() +
          " --detections " + detections_file + " --out " + detected_csv);
  CHECK(detected.find("detection boxes") != std::string::npos);
  CHECK(poses_of(detected_csv) == poses_of(csv));

  // The rotation ensemble and the RGB-D depth step run on the synthetic depth images.
  c["infer"]["rotation_ensemble"] = true;
  c["infer"]["depth"] = true;
  const std::string rgbd_config = (root / "rgbd.json").string();
  std::ofstream(rgbd_config) << c.dump(1);
  const std::string rgbd_csv = (root / "tiny-rgbd_builtin-test.csv").string();
  run("infer --config " + rgbd_config + " --checkpoint " + (root / "run" / "checkpoint.safetensors").string() +
      " --out " + rgbd_csv);
  CHECK(!poses_of(rgbd_csv).empty());
  const std::string scores = (root / "scores.json").string();
  run("eval --dataset " + data + " --split test --results " + csv + " --out " + scores);
  const nlohmann::json s = rag6d::read_json_file(scores);
  CHECK(s.contains("bop19_average_recall_mssd"));
  CHECK(s.contains("bop19_average_recall_mspd"));
  fs::remove_all(root);
}

TEST_CASE("rag6d demo fine-tunes the demo checkpoint, prints what it did and the AR, and writes the report") {
  const fs::path out = rag6d::test::temp_dir("demo");
  const auto r = run_rag6d("--quiet demo --out " + out.string() + " --minutes 0.05 --images 8");
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(r.output.find("started from the demo checkpoint") != std::string::npos);
  // configs/demo/synth_options.json is what the checkpoint's data was rendered with: a change to the
  // synth defaults since means the checkpoint must be remade (scripts/make-demo-checkpoint.sh)
  CHECK(r.output.find("other synth options") == std::string::npos);
  CHECK(r.output.find("bop19_average_recall_mspd") != std::string::npos);
  CHECK(fs::exists(out / "run" / "loss_curve.png"));
  CHECK(fs::exists(out / "report.html"));
  fs::remove_all(out);
}

// kb.features "network": the KB features live in the checkpoint, so inference and kb-check read them there.
TEST_CASE("with kb.features \"network\" train -> infer runs and kb-check scores the checkpoint's own KB and features") {
  const fs::path root = rag6d::test::temp_dir("pipeline_network_kb");
  const std::string data = (root / "data").string();
  nlohmann::json c = make_toy_run(root, {{"features", "network"}, {"refresh_every", 1}});
  const std::string config = (root / "run.json").string();
  run("kb --config " + config);
  run("train --config " + config);
  const std::string checkpoint = (root / "run" / "checkpoint.safetensors").string();
  run("infer --config " + config + " --checkpoint " + checkpoint + " --out " + (root / "poses.csv").string());

  const std::string scores = (root / "scores.json").string();
  run("kb-check --config " + config + " --checkpoint " + checkpoint + " --views 1 --real " + data +
      "/test/000000 --out " + scores);
  const nlohmann::json s = rag6d::read_json_file(scores);
  CHECK(s.at("weights") == checkpoint);
  CHECK(s.at("rendered").at("views").get<int>() == 6);  // one per built-in object
  CHECK(s.at("real").at("pixels").get<int>() > 0);

  c["kb"]["features"] = "vit";  // a ViT KB does not change in training: nothing to check in a checkpoint
  const std::string vit = (root / "vit.json").string();
  std::ofstream(vit) << c.dump(1);
  const auto r = run_rag6d("--quiet kb-check --config " + vit + " --checkpoint " + checkpoint);
  CHECK(r.status != 0);
  CHECK_THAT(r.output, Catch::Contains("--checkpoint needs a config with kb.features \"network\""));
  fs::remove_all(root);
}
