#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "core/ops.h"
#include "core/safetensors.h"
#include "nn/linear.h"
#include "nn/optim.h"
#include "test_data.h"
#include "train/checkpoint.h"

using namespace rag6d;

TEST_CASE("checkpoints round-trip model, optimizer and metadata, and reject other files") {
  const auto dir = test::temp_dir("checkpoint");
  const std::string path = (dir / "checkpoint.safetensors").string();
  nn::Linear a(3, 2), b(3, 2);
  nn::Adam adam_a({{a.parameters(), 0.1}});
  sum(a.forward(ones({4, 3}))).backward();
  adam_a.step();
  save_checkpoint(path, a, &adam_a, {7, "{\"x\": 1}", "seed 3", 0.5});

  nn::Adam adam_b({{b.parameters(), 0.1}});
  const CheckpointInfo info = load_checkpoint(path, b, &adam_b);
  CHECK(info.step == 7);
  CHECK(info.config_json == "{\"x\": 1}");
  CHECK(info.loss == Approx(0.5));
  CHECK(b.parameters()[0].to_floats() == a.parameters()[0].to_floats());
  CHECK(adam_b.state_dict().size() == adam_a.state_dict().size());
  CHECK(read_checkpoint_info(path).step == 7);

  nn::Linear wrong(4, 2);
  CHECK_THROWS_WITH(load_checkpoint(path, wrong, nullptr), Catch::Contains(path));
  save_safetensors(path, {{"x", ones({2})}});
  CHECK_THROWS_WITH(load_checkpoint(path, b, nullptr), Catch::Contains("not a rag6d checkpoint"));
  std::ofstream(path) << "garbage";
  CHECK_THROWS_WITH(read_checkpoint_info(path), Catch::Contains(path));
  std::filesystem::remove_all(dir);
}
