#include <catch2/catch.hpp>

#include <filesystem>

#include "apps/run_command.h"
#include "bop/bop_models_info.h"
#include "test_data.h"

using rag6d::test::run_rag6d;

TEST_CASE("rag6d objects writes a BOP models folder that reads back") {
  const auto dir = rag6d::test::temp_dir("objects");
  const auto r = run_rag6d("objects --out " + dir.string() + " --resolution 8");
  INFO(r.output);
  REQUIRE(r.status == 0);
  const auto info = rag6d::bop::read_models_info((dir / "models" / "models_info.json").string());
  CHECK(info.size() >= 5);
  for (const auto& [id, m] : info) {
    CHECK(std::filesystem::exists(dir / "models" / ("obj_00000" + std::to_string(id) + ".ply")));
    CHECK(m.diameter > 50);
    CHECK(m.diameter < 250);
  }
  std::filesystem::remove_all(dir);
}

TEST_CASE("rag6d objects: bad arguments are one error line") {
  auto r = run_rag6d("objects");
  CHECK(r.status == 2);
  CHECK(r.output == "rag6d objects: error: missing required option --out (see rag6d objects --help)\n");
  r = run_rag6d("objects --out /proc/rag6d_not_writable");
  CHECK(r.status == 1);
  CHECK(r.output.find("/proc/rag6d_not_writable/models: cannot create the models folder") != std::string::npos);
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
  r = run_rag6d("objects --out /tmp/x --resolution many");
  CHECK(r.status == 2);
  CHECK(r.output.find("--resolution expects an integer") != std::string::npos);
}
