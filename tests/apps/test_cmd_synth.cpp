#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>

#include "apps/run_command.h"
#include "test_data.h"

using rag6d::test::run_rag6d;

namespace {
bool one_line(const std::string& s) { return std::count(s.begin(), s.end(), '\n') == 1; }
}  // namespace

TEST_CASE("rag6d synth: bad arguments are one error line") {
  auto r = run_rag6d("synth --out /tmp/x");
  CHECK(r.status == 2);
  CHECK(r.output == "rag6d synth: error: missing required option --models (see rag6d synth --help)\n");
  r = run_rag6d("synth --models /tmp/m --out /tmp/x --split val");
  CHECK(r.status == 2);
  CHECK(r.output.find("--split must be train or test, got 'val'") != std::string::npos);
  r = run_rag6d("synth --models /tmp/m --out /tmp/x --scenes 0");
  CHECK(r.status == 2);
  CHECK(r.output.find("--scenes must be in 1..") != std::string::npos);
  r = run_rag6d("synth --models /tmp/m --out /tmp/x --images ten");
  CHECK(r.status == 2);
  CHECK(r.output.find("--images expects an integer, got 'ten'") != std::string::npos);
  r = run_rag6d("synth --models /nonexistent/models --out /tmp/x");
  CHECK(r.status == 1);
  CHECK(r.output == "rag6d synth: error: /nonexistent/models: the models folder does not exist\n");
  CHECK(one_line(r.output));
}

TEST_CASE("rag6d synth renders a small split from rag6d objects") {
  const auto dir = rag6d::test::temp_dir("cmd_synth");
  REQUIRE(run_rag6d("--quiet objects --out " + dir.string() + " --resolution 8").status == 0);
  const auto r = run_rag6d("--quiet synth --models " + (dir / "models").string() + " --out " + dir.string() +
                           " --scenes 1 --images 2 --width 160 --height 120");
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(r.output.find("1 scenes rendered (2 images") != std::string::npos);
  CHECK(std::filesystem::exists(dir / "train/000000/scene_gt_info.json"));
  CHECK(std::filesystem::exists(dir / "train/000000/rgb/000001.jpg"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("rag6d gt-info: bad arguments are one error line") {
  auto r = run_rag6d("gt-info --dataset /tmp");
  CHECK(r.status == 2);
  CHECK(r.output == "rag6d gt-info: error: missing required option --split (see rag6d gt-info --help)\n");
  r = run_rag6d("gt-info --dataset /nonexistent/data --split test");
  CHECK(r.status == 1);
  CHECK(r.output == "rag6d gt-info: error: /nonexistent/data: the dataset folder does not exist\n");
  r = run_rag6d("gt-info --dataset /tmp --split test --delta -3");
  CHECK(r.status == 2);
  CHECK(r.output.find("--delta must be a non-negative number") != std::string::npos);
}
