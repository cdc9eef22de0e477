#include <catch2/catch.hpp>

#include <cmath>
#include <fstream>

#include "core/log.h"
#include "core/safetensors.h"
#include "core/strict_json.h"
#include "models/encoders.h"
#include "nn/non_finite.h"
#include "test_data.h"
#include "train/checkpoint.h"
#include "train/knowledge_bases.h"
#include "train/test_datasets.h"
#include "train/trainer.h"

using namespace rag6d;
namespace fs = std::filesystem;

namespace {
// A run config over the tiny synthetic split: configs/tiny.json's network, a few small steps.
LoadedConfig tiny_run(const fs::path& root, const std::string& out, int steps, const nlohmann::json& kb = {}) {
  nlohmann::json c = read_json_file(test::source_dir() + "/configs/tiny.json");
  c["dataset"] = {{"root", "data"}, {"models", "../objects/models"}, {"min_px_count_visib", 100}};
  c["kb"]["out"] = "kb";
  c["kb"]["points"] = 64;
  if (!kb.is_null()) c["kb"].update(kb);
  c["train"] = {
      {"out", out},     {"batch", 2},   {"steps", steps}, {"n_pos", 32},      {"n_neg", 32}, {"checkpoint_every", 2},
      {"log_every", 1}, {"workers", 1}, {"lr", 1e-3},     {"warmup_steps", 1}};
  const std::string path = (root / (out + ".json")).string();
  std::ofstream(path) << c.dump(1);
  return load_run_config(path);
}

// The log lines that have `key`.
std::vector<nlohmann::json> log_entries(const LoadedConfig& c, const std::string& key) {
  std::vector<nlohmann::json> entries;
  std::ifstream in(run_log_path(c));
  std::string line;
  while (std::getline(in, line)) {
    auto j = nlohmann::json::parse(line);
    if (j.contains(key)) entries.push_back(std::move(j));
  }
  return entries;
}

std::vector<double> logged_losses(const LoadedConfig& c) {
  std::vector<double> losses;
  for (const auto& j : log_entries(c, "loss")) losses.push_back(j["loss"].get<double>());
  return losses;
}
}  // namespace

TEST_CASE("training writes checkpoints that resume to the same next-step loss") {
  rag6d::set_verbosity(rag6d::Verbosity::quiet);
  const fs::path root = test::temp_dir("trainer");
  test::write_tiny_train_split(root, 1, 3);
  const LoadedConfig straight = tiny_run(root, "straight", 4);
  build_run_knowledge_bases(straight, *make_vit(straight.config.model.vit, straight.base_dir), false);

  const TrainResult a = train_run(straight, {});
  CHECK(a.last_step == 4);
  CHECK(fs::exists(root / "straight" / "checkpoint.safetensors"));
  CHECK(fs::exists(root / "straight" / "loss_curve.png"));
  const std::vector<double> reference = logged_losses(straight);
  REQUIRE(reference.size() == 4);

  // The same run stopped after 2 steps and resumed.
  train_run(tiny_run(root, "resumed", 2), {});
  CHECK_THROWS_WITH(train_run(tiny_run(root, "resumed", 4), {}), Catch::Contains("pass --resume"));
  TrainOptions resume;
  resume.resume = true;
  LoadedConfig other_input = tiny_run(root, "resumed", 4);
  other_input.config.model.input_normalization = "imagenet";  // the checkpoint's is the default, per_crop
  CHECK_THROWS_WITH(train_run(other_input, resume), Catch::Contains("model.input_normalization \"per_crop\""));
  const TrainResult b = train_run(tiny_run(root, "resumed", 4), resume);
  CHECK(b.first_step == 2);
  const std::vector<double> resumed = logged_losses(tiny_run(root, "resumed", 4));
  REQUIRE(resumed.size() == 4);
  for (int i = 0; i < 4; ++i) CHECK(resumed[i] == Approx(reference[i]).epsilon(1e-5));

  // Each start logs what it trains on, with the instances the filters skipped.
  const std::vector<nlohmann::json> data = log_entries(tiny_run(root, "resumed", 4), "data");
  REQUIRE(data.size() == 2);
  CHECK(data[0]["step"] == 0);
  CHECK(data[1]["step"] == 2);
  CHECK(data[1]["data"]["instances"].get<int>() > 0);
  for (const char* reason : {"other_objects", "objects_without_model", "empty_or_out_of_frame_mask",
                             "below_min_visib_fract", "below_min_px_count_visib"})
    CHECK(data[1]["data"]["skipped"].contains(reason));
  fs::remove_all(root);
}

TEST_CASE("train.retrieval_weight adds the weighted retrieval loss to the total and logs it") {
  rag6d::set_verbosity(rag6d::Verbosity::quiet);
  const fs::path root = test::temp_dir("trainer_retrieval");
  test::write_tiny_train_split(root, 1, 3);
  LoadedConfig c = tiny_run(root, "retrieval", 2);
  c.config.train.retrieval_weight = 0.5;
  build_run_knowledge_bases(c, *make_vit(c.config.model.vit, c.base_dir), false);
  train_run(c, {});
  const std::vector<nlohmann::json> lines = log_entries(c, "loss");
  REQUIRE(lines.size() == 2);
  for (const nlohmann::json& j : lines) {
    const double masks = j["mask"].get<double>() + j.value("whole_mask", 0.0);
    // At the start the attention is near uniform: about ln N_p (kb.points 64).
    CHECK(j["retrieval"].get<double>() == Approx(std::log(64.0)).epsilon(0.05));
    CHECK(j["loss"].get<double>() ==
          Approx(j["infonce"].get<double>() + c.config.train.mask_weight * masks + 0.5 * j["retrieval"].get<double>())
              .epsilon(1e-5));
  }
  fs::remove_all(root);
}

TEST_CASE("kb.features \"network\": the KB is recomputed every kb.refresh_every steps, checkpointed, and resumes exactly") {
  rag6d::set_verbosity(rag6d::Verbosity::quiet);
  const fs::path root = test::temp_dir("trainer_network_kb");
  test::write_tiny_train_split(root, 1, 3);
  const nlohmann::json network{{"features", "network"}, {"refresh_every", 2}};
  const LoadedConfig straight = tiny_run(root, "straight", 4, network);
  build_run_knowledge_bases(straight, *make_vit(straight.config.model.vit, straight.base_dir), false);
  auto kb_features = [](const LoadedConfig& c) {
    return load_safetensors(run_checkpoint_path(c)).at("model.knowledge.0.features").to_floats();
  };
  auto key_features = [](const LoadedConfig& c) {  // every object's F_b', in id order
    std::vector<float> all;
    for (const auto& [name, t] : load_safetensors(run_checkpoint_path(c)))
      if (name.rfind("model.keys.objects.", 0) == 0 && name.find("visual_features") != std::string::npos)
        for (float v : t.to_floats()) all.push_back(v);
    return all;
  };
  auto kb_features_all = [](const LoadedConfig& c) {
    std::vector<float> all;
    for (const auto& [name, t] : load_safetensors(run_checkpoint_path(c)))
      if (name.rfind("model.knowledge.", 0) == 0)
        for (float v : t.to_floats()) all.push_back(v);
    return all;
  };
  auto differ = [](const std::vector<float>& a, const std::vector<float>& b) {
    double m = 0;
    for (size_t i = 0; i < a.size(); ++i) m = std::max(m, std::abs(double(a[i]) - b[i]));
    return m;
  };

  train_run(tiny_run(root, "resumed", 2, network), {});
  const LoadedConfig first_half = tiny_run(root, "resumed", 2, network);
  const std::vector<float> at_step0 = kb_features(first_half);
  CHECK(differ(at_step0, std::vector<float>(at_step0.size(), 0.0f)) > 1e-3);  // a new run starts with a real KB
  // F_b' starts as the KB and trains from there: after 2 steps it is near, not equal.
  const std::vector<float> keys = key_features(first_half), kbs = kb_features_all(first_half);
  REQUIRE(keys.size() == kbs.size());
  CHECK(differ(keys, kbs) > 0);
  CHECK(differ(keys, kbs) < 0.05);

  train_run(straight, {});
  const std::vector<float> at_step2 = kb_features(straight);
  CHECK(differ(at_step2, at_step0) > 1e-5);  // recomputed at step 2 from the trained weights

  TrainOptions resume;
  resume.resume = true;
  const LoadedConfig resumed = tiny_run(root, "resumed", 4, network);
  train_run(resumed, resume);
  CHECK(differ(kb_features(resumed), at_step2) < 1e-6);
  const std::vector<double> a = logged_losses(straight), b = logged_losses(resumed);
  REQUIRE(a.size() == 4);
  REQUIRE(b.size() == 4);
  for (int i = 0; i < 4; ++i) CHECK(b[i] == Approx(a[i]).epsilon(1e-5));
  fs::remove_all(root);
}

TEST_CASE("a diverging run stops at the first non-finite value, naming the step, and keeps a good checkpoint") {
  rag6d::set_verbosity(rag6d::Verbosity::quiet);
  const fs::path root = test::temp_dir("trainer_nan");
  test::write_tiny_train_split(root, 1, 3);
  const LoadedConfig sane = tiny_run(root, "diverging", 20);
  nlohmann::json c = read_json_file(sane.path);
  c["train"]["lr"] = 1e30;  // Adam steps every weight by about lr: the network overflows within a few steps
  c["train"]["checkpoint_every"] = 1;
  std::ofstream(sane.path) << c.dump(1);
  const LoadedConfig diverging = load_run_config(sane.path);
  build_run_knowledge_bases(diverging, *make_vit(diverging.config.model.vit, diverging.base_dir), false);

  std::string message;
  try {
    train_run(diverging, {});
  } catch (const std::runtime_error& e) {
    message = e.what();
  }
  INFO(message);
  REQUIRE(message.rfind("step ", 0) == 0);
  CHECK_THAT(message, Catch::Contains("is not finite"));
  const int64_t failed_at = std::stoll(message.substr(5));
  REQUIRE(failed_at < 20);
  const std::string checkpoint = run_checkpoint_path(diverging);
  if (failed_at == 0) {
    CHECK_THAT(message, Catch::EndsWith("no checkpoint was written yet"));
    CHECK_FALSE(fs::exists(checkpoint));
  } else {
    // The checkpoint is the model before the failing step, and every value in it is finite.
    const CheckpointInfo info = read_checkpoint_info(checkpoint);
    CHECK(info.step <= failed_at);
    CHECK_THAT(message, Catch::EndsWith("the last good checkpoint is " + checkpoint + " (step " +
                                        std::to_string(info.step) + ")"));
    for (const auto& [name, t] : load_safetensors(checkpoint)) {
      INFO(name);
      CHECK(nn::all_finite(t));
    }
  }
  fs::remove_all(root);
}
