#include <catch2/catch.hpp>

#include <fstream>

#include "bop/bop_split_check.h"
#include "core/log.h"
#include "synth/synth_datasets.h"

using namespace rag6d;
namespace fs = std::filesystem;

TEST_CASE("check_split finds missing files, torn images and disagreeing annotations") {
  rag6d::set_verbosity(rag6d::Verbosity::quiet);
  const fs::path root = test::temp_dir("split_check");
  const bop::BopDataset data(test::write_tiny_train_split(root, 2, 2));
  bop::SplitCheck check = bop::check_split(data, "train");
  CHECK(check.problems.empty());
  CHECK(check.scenes == 2);
  CHECK(check.images == 4);
  CHECK(check.instances == 16);

  fs::remove(data.rgb_path("train", 0, 1));
  std::ofstream(data.mask_path("train", 1, 0, 2, true)) << "torn";
  std::ofstream(data.scene_file("train", 1, "scene_gt_info.json")) << R"({"0": [], "1": []})";
  check = bop::check_split(data, "train");
  REQUIRE(check.problems.size() == 4);
  CHECK_THAT(check.problems[0], Catch::EndsWith("train/000000/rgb/000001.png: missing"));
  CHECK_THAT(check.problems[1], Catch::Contains("scene_gt_info.json: image 0 has 0 entries for 4 GT instances"));
  CHECK_THAT(check.problems[2], Catch::EndsWith("mask_visib/000000_000002.png: does not decode as an image"));
  CHECK_THAT(check.problems[3], Catch::Contains("scene_gt_info.json: image 1 has 0 entries for 4 GT instances"));
  fs::remove_all(root);
}
