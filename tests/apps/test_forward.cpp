// rag6d forward: random-init warning, weights relative to the module JSON, output names, errors.
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>

// First: its unqualified rand() must not see rag6d::rand (core/random.h).
#include "apps/run_command.h"
#include "core/autograd.h"
#include "core/random.h"
#include "core/safetensors.h"
#include "nn/resnet.h"
#include "nn/state_dict.h"
#include "test_data.h"

using namespace rag6d;
using rag6d::test::run_rag6d;

namespace {
void write_text(const std::filesystem::path& path, const std::string& text) { std::ofstream(path) << text; }

// Same numbers up to summation order (the program may run with another thread count).
void check_same(const Tensor& a, const Tensor& b) {
  REQUIRE(a.shape() == b.shape());
  const std::vector<float> x = a.to_floats(), y = b.to_floats();
  double err = 0, scale = 0;
  for (size_t i = 0; i < x.size(); ++i) {
    err = std::max(err, static_cast<double>(std::abs(x[i] - y[i])));
    scale = std::max(scale, static_cast<double>(std::abs(y[i])));
  }
  CHECK(err <= 1e-5 * scale);
}
}  // namespace

TEST_CASE("rag6d forward: resnet with converted weights reproduces the in-process features") {
  const auto dir = test::temp_dir("forward");
  Generator gen(5);
  save_safetensors((dir / "in.safetensors").string(), {{"x", randn({1, 3, 32, 48}, gen)}});

  nn::ResNet resnet({18, 1, 64, 4});
  std::filesystem::create_directories(dir / "weights");
  nn::save_state_dict(resnet, (dir / "weights" / "r18.safetensors").string());
  write_text(dir / "module.json", R"({"arch": "resnet", "depth": 18, "weights": "weights/r18.safetensors"})");
  const auto r = run_rag6d("forward --module " + (dir / "module.json").string() + " --input " +
                           (dir / "in.safetensors").string() + " --output " + (dir / "out.safetensors").string());
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(r.output.find("warning") == std::string::npos);
  const auto out = load_safetensors((dir / "out.safetensors").string());
  CHECK(out.size() == 6);  // conv1, layer1..layer4, pool
  resnet.eval();
  NoGradGuard no_grad;
  const nn::ResNetFeatures expected = resnet.forward(load_safetensors((dir / "in.safetensors").string()).at("x"));
  CHECK(out.at("layer2").shape() == Shape{1, 128, 4, 6});
  check_same(out.at("layer2"), expected.layers[1]);
  check_same(out.at("layer4"), expected.layers[3]);
  check_same(out.at("pool"), expected.pool);
  std::filesystem::remove_all(dir);
}

TEST_CASE("rag6d forward: null weights warn about random initialisation, dinov2 output names") {
  const auto dir = test::temp_dir("forward_random");
  Generator gen(6);
  save_safetensors((dir / "in.safetensors").string(), {{"x", randn({2, 3, 28, 42}, gen)}});
  write_text(dir / "vit.json",
             R"({"arch": "dinov2", "embed_dim": 32, "depth": 1, "heads": 2, "patch": 14, "weights": null})");
  const auto r = run_rag6d("forward --module " + (dir / "vit.json").string() + " --input " +
                           (dir / "in.safetensors").string() + " --output " + (dir / "out.safetensors").string());
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(r.output.find("has no pretrained weights (\"weights\": null)") != std::string::npos);
  const auto out = load_safetensors((dir / "out.safetensors").string());
  CHECK(out.at("x_norm_clstoken").shape() == Shape{2, 32});
  CHECK(out.at("x_norm_patchtokens").shape() == Shape{2, 6, 32});
  std::filesystem::remove_all(dir);
}

TEST_CASE("rag6d forward: an unknown key, a missing weights file or a missing input tensor is one clear error") {
  const auto dir = test::temp_dir("forward_errors");
  Generator gen(7);
  save_safetensors((dir / "in.safetensors").string(), {{"y", randn({1, 3, 14, 14}, gen)}});
  const std::string module = (dir / "m.json").string(), args = " --input " + (dir / "in.safetensors").string() +
                                                               " --output " + (dir / "out.safetensors").string();
  write_text(module, R"({"arch": "resnet", "depht": 18})");
  auto r = run_rag6d("forward --module " + module + args);
  CHECK(r.status == 1);
  CHECK(r.output.find(module + ": unknown key 'depht'") != std::string::npos);

  write_text(module, R"({"arch": "resnet", "weights": "absent.safetensors"})");
  r = run_rag6d("forward --module " + module + args);
  CHECK(r.status == 1);
  CHECK(r.output.find("no tensor named \"x\"") != std::string::npos);  // the input is read first

  save_safetensors((dir / "in.safetensors").string(), {{"x", randn({1, 3, 14, 14}, gen)}});
  r = run_rag6d("forward --module " + module + args);
  CHECK(r.status == 1);
  CHECK(r.output.find("absent.safetensors") != std::string::npos);
  CHECK_FALSE(std::filesystem::exists(dir / "out.safetensors"));
  std::filesystem::remove_all(dir);
}
