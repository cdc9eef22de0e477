#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "apps/run_command.h"
#include "test_data.h"

using rag6d::test::run_rag6d;

// docs/configuration.md shows the defaults; they must be the program's.
TEST_CASE("rag6d config --defaults prints the defaults docs/configuration.md shows") {
  const auto r = run_rag6d("config --defaults");
  REQUIRE(r.status == 0);
  std::ifstream in(rag6d::test::source_dir() + "/docs/configuration.md");
  std::stringstream doc;
  doc << in.rdbuf();
  const std::string text = doc.str();
  const size_t begin = text.find("```json\n", text.find("## Defaults"));
  REQUIRE(begin != std::string::npos);
  const size_t end = text.find("```", begin + 8);
  CHECK(text.substr(begin + 8, end - begin - 8) == r.output);
}

TEST_CASE("rag6d config --check fills in the defaults and names a bad key") {
  const auto tiny = run_rag6d("config --check " + rag6d::test::source_dir() + "/configs/tiny.json");
  REQUIRE(tiny.status == 0);
  CHECK(tiny.output.find("\"rotation_ensemble\": false") != std::string::npos);

  const std::string bad = (rag6d::test::temp_dir("config") / "bad.json").string();
  std::ofstream(bad) << R"({"train": {"lrr": 1}})";
  const auto r = run_rag6d("config --check " + bad);
  CHECK(r.status != 0);
  CHECK(r.output.find("bad.json.train: unknown key 'lrr'") != std::string::npos);
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);

  CHECK(run_rag6d("config").status != 0);
}
