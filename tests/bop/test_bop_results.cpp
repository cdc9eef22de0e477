#include <catch2/catch.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>

#include "bop/bop_results.h"
#include "test_data.h"

using namespace rag6d;
using namespace rag6d::bop;

namespace {

const char* const kHeader = "scene_id,im_id,obj_id,score,R,t,time\n";
const char* const kRow = "2,3,1,0.9,1 0 0 0 1 0 0 0 1,10 20 1000,0.5\n";

std::string write_csv(const std::filesystem::path& dir, const std::string& text) {
  const std::string path = (dir / "m_lmo-test.csv").string();
  std::ofstream(path) << text;
  return path;
}

}  // namespace

TEST_CASE("results CSV round trip is exact") {
  const auto dir = test::temp_dir("results");
  PoseEstimate a;
  a.scene_id = 2;
  a.im_id = 3;
  a.obj_id = 5;
  a.score = 0.9998466968536377;
  a.pose.R << 0.6993810534477234, -0.6788662075996399, -0.22362226247787476, -0.32196521759033203, -0.01989848166704178,
      -0.9465423226356506, 0.6381258368492126, 0.733992338180542, -0.23248788714408875;
  a.pose.t = Eigen::Vector3d(340.72003173828125, 89.8849105834961, 1295.476318359375);
  a.time = 37.42189549255371;
  PoseEstimate b = a;
  b.obj_id = 6;
  const std::string path = (dir / results_filename("mine", "lmo", "test")).string();
  write_results(path, {a, b});
  const auto back = read_results(path);
  REQUIRE(back.size() == 2);
  CHECK(back[0].score == a.score);
  CHECK(back[0].pose.R == a.pose.R);
  CHECK(back[0].pose.t == a.pose.t);
  CHECK(back[1].obj_id == 6);
  CHECK(back[1].time == a.time);
  b.im_id = 4;
  b.time = 2;
  CHECK(average_time_per_image({a, a, b}) == Approx((a.time + 2) / 2));
  PoseEstimate c = b;
  c.time = 4;
  CHECK_THROWS_WITH(write_results(path, {a, b, c}), Catch::Contains("have different times"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("results CSV: each bad input names the line") {
  const auto dir = test::temp_dir("results_bad");
  std::string path = write_csv(dir, std::string("scene_id,im_id,obj_id,score,R,t\n") + kRow);
  CHECK_THROWS_WITH(read_results(path), path +
                                            ":1: expected the header 'scene_id,im_id,obj_id,score,R,t,time', got "
                                            "'scene_id,im_id,obj_id,score,R,t'");
  path = write_csv(dir, std::string(kHeader) + kRow + "2,3,1,0.9,1 0 0 0 1 0 0 0,10 20 1000,0.5\n");
  CHECK_THROWS_WITH(read_results(path), path + ":3: field R: expected 9 space-separated numbers, got 8");
  path = write_csv(dir, std::string(kHeader) + kRow + "2,3,1,high,1 0 0 0 1 0 0 0 1,10 20 1000,0.5\n");
  CHECK_THROWS_WITH(read_results(path), path + ":3: field score: expected a number, got 'high'");
  path = write_csv(dir, std::string(kHeader) + "2,3,1,0.9,1 0 0 0 1 0 0 0 1,10 20 1000\n");
  CHECK_THROWS_WITH(read_results(path), Catch::StartsWith(path + ":2: expected 7 comma-separated fields"));
  path = write_csv(dir, std::string(kHeader) + kRow + "2,3,5,0.9,1 0 0 0 1 0 0 0 1,10 20 1000,0.7\n");
  CHECK_THROWS_WITH(read_results(path), path +
                                            ":3: time 0.7 differs from the time 0.5 on line 2 for the same image "
                                            "(scene 2, image 3); the time is per image");
  // Within the toolkit's 1 ms tolerance the times agree.
  path = write_csv(dir, std::string(kHeader) + kRow + "2,3,5,0.9,1 0 0 0 1 0 0 0 1,10 20 1000,0.5005\n");
  CHECK(read_results(path).size() == 2);

  ResultsCheck check;
  check.obj_ids = {1, 5};
  check.has_image = [](int scene, int im) { return scene == 2 && im == 3; };
  path = write_csv(dir, std::string(kHeader) + kRow + "2,3,7,0.9,1 0 0 0 1 0 0 0 1,10 20 1000,0.5\n");
  CHECK_THROWS_WITH(read_results(path, check), path + ":3: obj_id 7 is not an object of the dataset");
  path = write_csv(dir, std::string(kHeader) + kRow + "\n2,4,1,0.9,1 0 0 0 1 0 0 0 1,10 20 1000,0.5\n");
  CHECK_THROWS_WITH(read_results(path, check), path + ":4: scene 2 image 4 is not in the dataset split");
  path = write_csv(dir, "");
  CHECK_THROWS_WITH(read_results(path), Catch::Contains(":1: the file is empty"));
  std::filesystem::remove_all(dir);
}

TEST_CASE("results made in memory are checked as a file's rows, errors naming the estimate") {
  ResultsCheck check;
  check.obj_ids = {1, 5};
  check.has_image = [](int scene, int im) { return scene == 2 && im == 3; };
  PoseEstimate a;
  a.scene_id = 2;
  a.im_id = 3;
  a.obj_id = 1;
  a.time = 0.5;
  PoseEstimate b = a;
  b.obj_id = 5;
  CHECK_NOTHROW(check_estimates({a, b}, check, "arrays"));
  b.obj_id = 7;
  CHECK_THROWS_WITH(check_estimates({a, b}, check, "arrays"),
                    "arrays: estimate 1: obj_id 7 is not an object of the dataset");
  b = a;
  b.im_id = 4;
  CHECK_THROWS_WITH(check_estimates({a, b}, check, "arrays"),
                    "arrays: estimate 1: scene 2 image 4 is not in the dataset split");
  b = a;
  b.time = 0.7;
  CHECK_THROWS_WITH(check_estimates({a, b}, check, "arrays"),
                    "arrays: estimate 1: time 0.7 differs from the time 0.5 on estimate 0 for the same image (scene 2, "
                    "image 3); the time is per image");
  b = a;
  b.pose.t.x() = std::nan("");
  CHECK_THROWS_WITH(check_estimates({a, b}, check, "arrays"), "arrays: estimate 1: score, R and t must be finite");
}

TEST_CASE("results file names: METHOD_DATASET-SPLIT") {
  CHECK(results_filename("rag6d", "lmo", "test") == "rag6d_lmo-test.csv");
  CHECK_THROWS(results_filename("rag_6d", "lmo", "test"));
  CHECK_THROWS(results_filename("rag6d", "lmo", ""));
  const ResultsName n =
      parse_results_filename("/x/cnos-fastsammegapose_lmo-test_16ab01bd-f020-4194-9750-d42fc7f875d2.csv");
  CHECK(n.method == "cnos-fastsammegapose");
  CHECK(n.dataset == "lmo");
  CHECK(n.split == "test");
  CHECK(n.split_type.empty());
  CHECK(parse_results_filename("a_tless-test-primesense.csv").split_type == "primesense");
  CHECK_THROWS_WITH(parse_results_filename("results.csv"), Catch::Contains("METHOD_DATASET-SPLIT"));
  CHECK_THROWS_WITH(parse_results_filename("a_lmo.csv"), Catch::Contains("'lmo' is not DATASET-SPLIT"));
}
