// BOP files that once crashed or misled the readers (found by reading the code and by the fuzz
// targets of tests/fuzz): each must fail with one error naming the file and the key.
#include <catch2/catch.hpp>

#include <fstream>

#include "bop/bop_detections.h"
#include "bop/bop_results.h"
#include "bop/bop_scene.h"
#include "test_data.h"

using namespace rag6d;
using namespace rag6d::bop;
using Catch::Contains;
namespace fs = std::filesystem;

namespace {
std::string write_file(const fs::path& dir, const std::string& name, const std::string& text) {
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary) << text;
  return path;
}
}  // namespace

TEST_CASE("BOP JSON: integers beyond 32 bits are errors, not undefined conversions") {
  const fs::path dir = test::temp_dir("bop_malformed");
  const std::string gt = R"({"0": [{"cam_R_m2c": [1, 0, 0, 0, 1, 0, 0, 0, 1], "cam_t_m2c": [0, 0, 0], "obj_id": ID}]})";
  for (const char* id : {"1e20", "-3e9", "4294967297", "-9223372036854775808", "18446744073709551615", "2.5"}) {
    const std::string path = write_file(dir, "scene_gt.json", std::string(gt).replace(gt.find("ID"), 2, id));
    CHECK_THROWS_WITH(read_scene_gt(path), Contains(path) && Contains("0[0].obj_id: expected an integer"));
  }
  // Whole numbers written as floats stay accepted, as the toolkit writes some ids that way.
  CHECK(read_scene_gt(write_file(dir, "scene_gt.json", std::string(gt).replace(gt.find("ID"), 2, "5.0")))
            .at(0)[0]
            .obj_id == 5);
  fs::remove_all(dir);
}

TEST_CASE("BOP files: a folder or an empty file is named as such") {
  const fs::path dir = test::temp_dir("bop_folder");
  fs::create_directories(dir / "scene_gt.json");
  CHECK_THROWS_WITH(read_scene_gt((dir / "scene_gt.json").string()), Contains("scene_gt.json: is a folder"));
  fs::create_directories(dir / "results.csv");
  CHECK_THROWS_WITH(read_results((dir / "results.csv").string()), Contains("results.csv: is a folder"));
  const std::string empty = write_file(dir, "detections.json", "");
  CHECK_THROWS_WITH(read_detections(empty), empty + ": the file is empty, expected JSON");
  fs::remove_all(dir);
}
