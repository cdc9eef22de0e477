#include <catch2/catch.hpp>

#include <fstream>

#include "core/strict_json.h"
#include "test_data.h"
#include "train/run_config.h"

using namespace rag6d;

TEST_CASE("the shipped configs load and validate") {
  for (const char* name : {"paper.json", "cpu.json", "tiny.json"}) {
    INFO(name);
    const LoadedConfig c = load_run_config(std::string(RAG6D_SOURCE_DIR) + "/configs/" + name);
    CHECK(c.config.model.crop % 8 == 0);
  }
  const LoadedConfig paper = load_run_config(std::string(RAG6D_SOURCE_DIR) + "/configs/paper.json");
  CHECK(paper.config.model.crop == 224);
  CHECK(kb_row_width(paper.config.kb, paper.config.model.vit.embed_dim) == 798);  // SPEC §2: 27 + 3 + 768
  CHECK(paper.config.model.trunk.depth == 101);
  CHECK(paper.config.model.trunk.groups == 32);
}

TEST_CASE("config errors name the file and the key") {
  const auto dir = test::temp_dir("config");
  const std::string path = (dir / "run.json").string();
  auto write = [&](const std::string& text) { std::ofstream(path) << text; };
  write(R"({"model": {"crop": 100}})");
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains(path + ": model.crop: must be a multiple of 8"));
  write(R"({"train": {"lrr": 1}})");
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains(path + ".train: unknown key 'lrr'"));
  write(R"({"model": {"crop": 72}})");  // 72 / 14 is not whole
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains("multiple of the patch"));
  write(R"({"model": {"variant": "surfemb", "keys": {"geometry": {"out": 7}}}})");
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains("model.keys.geometry.out"));
  write(R"({"train": {"grad_clip": -1}})");
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains(path + ": train.grad_clip: must not be negative"));
  write(R"({"train": {"steps": 100, "decay_steps": 101}})");
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains(path + ": train.decay_steps: must be between 0 (no decay) and train.steps (100)"));
  write(R"({"train": {"retrieval_weight": -0.5}})");
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains(path + ": train.retrieval_weight: must not be negative"));
  write(R"({"model": {"variant": "surfemb", "keys": {"geometry": {"out": 256}}}, "train": {"retrieval_weight": 1}})");
  CHECK_THROWS_WITH(load_run_config(path),
                    Catch::Contains(path + ": train.retrieval_weight: needs model.variant \"rag6d\""));
  write(R"({"eval": {"errors": ["add"]}})");
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains("unknown error 'add'"));
  write(R"({"train": {"mask_loss": "l2"}})");
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains("train.mask_loss: must be \"l1\" or \"bce\""));
  write(R"({"train": {"augmentation": {"jpeg_probability": 1.5}}})");
  CHECK_THROWS_WITH(load_run_config(path),
                    Catch::Contains(path + ": train.augmentation.jpeg_probability: must be in [0, 1]"));
  write(R"({"model": {"input_normalization": "global"}})");
  CHECK_THROWS_WITH(load_run_config(path),
                    Catch::Contains("model.input_normalization: expected \"per_crop\" or \"imagenet\""));
  write(R"({"kb": {"features": "dino"}})");
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains(path + ": kb.features: expected \"vit\" or \"network\""));
  write(R"({"kb": {"features": "network", "refresh_every": 0}})");
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains(path + ": kb.refresh_every: must be positive"));
  write(R"({"model": {"crop": 224}, "kb": {"features": "network", "render_size": 112}})");
  CHECK_THROWS_WITH(load_run_config(path), Catch::Contains(path + ": kb.render_size: must equal model.crop (224)"));
  std::filesystem::remove_all(dir);
}
