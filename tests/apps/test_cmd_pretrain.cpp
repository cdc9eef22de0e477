#include <catch2/catch.hpp>

#include <fstream>

#include "apps/run_command.h"
#include "core/strict_json.h"
#include "test_data.h"

using namespace rag6d;
using test::run_rag6d;
namespace fs = std::filesystem;

TEST_CASE("rag6d pretrain writes ViT weights and a checkpoint, resumes, and kb-check loads the weights") {
  setenv("RAG6D_QUIET", "1", 1);
  const fs::path root = test::temp_dir("cmd_pretrain");
  REQUIRE(run_rag6d("objects --out " + (root / "data").string() + " --resolution 6").status == 0);
  nlohmann::json c = read_json_file(test::source_dir() + "/configs/tiny.json");
  c["dataset"] = {{"root", "data"}};
  const std::string config = (root / "run.json").string();
  std::ofstream(config) << c.dump();
  const std::string weights = (root / "run.vit.safetensors").string();
  const std::string checkpoint = (root / "run.vit.checkpoint.safetensors").string();

  auto r = run_rag6d("pretrain --config " + config + " --steps 2");
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("pretrained steps 0..2"));
  CHECK(fs::exists(weights));
  CHECK(fs::exists(checkpoint));

  r = run_rag6d("pretrain --config " + config + " --steps 3");  // a checkpoint is there: --resume or delete it
  CHECK(r.status != 0);
  CHECK_THAT(r.output, Catch::Contains(checkpoint) && Catch::Contains("--resume"));
  r = run_rag6d("pretrain --config " + config + " --steps 3 --resume");
  CHECK(r.status == 0);
  CHECK_THAT(r.output, Catch::Contains("pretrained steps 2..3"));

  const std::string scores = (root / "scores.json").string();
  r = run_rag6d("kb-check --config " + config + " --weights " + weights + " --views 1 --out " + scores);
  INFO(r.output);
  REQUIRE(r.status == 0);
  const nlohmann::json s = read_json_file(scores);
  CHECK(s.at("weights") == weights);
  CHECK(s.at("rendered").at("views").get<int>() == 6);  // one per built-in object
  CHECK(s.at("rendered").at("object_accuracy").get<double>() >= 0);
  fs::remove_all(root);
}
