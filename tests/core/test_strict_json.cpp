#include <catch2/catch.hpp>

#include <fstream>

#include "core/strict_json.h"
#include "test_data.h"

using namespace rag6d;

namespace {
struct Inner {
  int depth = 18;
  std::string weights;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(Inner, depth, weights)

struct Outer {
  double lr = 3e-5;
  bool augment = true;
  std::vector<int> ids = {1, 2};
  Inner trunk;
};
NLOHMANN_DEFINE_TYPE_NON_INTRUSIVE_WITH_DEFAULT(Outer, lr, augment, ids, trunk)
}  // namespace

TEST_CASE("strict config parsing: defaults, nested sections, nulls") {
  const Outer o = parse_strict<Outer>(nlohmann::json::parse(R"({"lr": 1, "trunk": {"weights": null, "depth": 34}})"),
                                      "cfg.json: train");
  CHECK(o.lr == 1.0);  // an integer is a fine float
  CHECK(o.augment);
  CHECK(o.ids == std::vector<int>{1, 2});
  CHECK(o.trunk.depth == 34);
  CHECK(o.trunk.weights.empty());
  CHECK(parse_strict<Outer>(nullptr, "x").trunk.depth == 18);
}

TEST_CASE("strict config parsing: unknown keys and wrong types name the key and file") {
  auto parse = [](const char* text) { return parse_strict<Outer>(nlohmann::json::parse(text), "cfg.json: train"); };
  CHECK_THROWS_WITH(parse(R"({"learning_rate": 1})"),
                    Catch::StartsWith("cfg.json: train: unknown key 'learning_rate'"));
  CHECK_THROWS_WITH(parse(R"({"trunk": {"dpth": 3}})"), Catch::StartsWith("cfg.json: train.trunk: unknown key 'dpth'"));
  CHECK_THROWS_WITH(parse(R"({"trunk": {"depth": 3.5}})"),
                    "cfg.json: train.trunk.depth: expected an integer, got a number (3.5)");
  CHECK_THROWS_WITH(parse(R"({"augment": "yes"})"), Catch::StartsWith("cfg.json: train.augment: expected a boolean"));
  CHECK_THROWS_WITH(parse(R"([1, 2])"), "cfg.json: train: expected an object, got a list");
}

TEST_CASE("read_json_file reports the line and column of a syntax error") {
  const auto dir = test::temp_dir("json");
  const std::string path = (dir / "bad.json").string();
  std::ofstream(path) << "{\n  \"a\": 1,\n  \"b\": ]\n}\n";
  CHECK_THROWS_WITH(read_json_file(path), Catch::StartsWith(path + ":3:"));
  CHECK_THROWS_WITH(read_json_file((dir / "missing.json").string()), Catch::Contains("no such file"));
  std::filesystem::remove_all(dir);
}
