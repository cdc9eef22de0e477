// rag6d eval end to end: the official LM-O numbers (CI), the VSD skip message, and bad input.
#include <catch2/catch.hpp>

#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/run_command.h"
#include "test_data.h"

using rag6d::test::run_rag6d;

namespace {

std::string results(const std::string& name) { return rag6d::test::shared_data() + "/bop_results/" + name; }

nlohmann::json read_json(const std::string& path) { return nlohmann::json::parse(std::ifstream(path)); }

}  // namespace

TEST_CASE("rag6d eval reproduces the official LM-O AR_MSSD and AR_MSPD of cnos-fastsammegapose") {
  REQUIRE_SHARED_DATA();
  const auto dir = rag6d::test::temp_dir("cli_eval");
  const std::string out = (dir / "s.json").string();
  const auto r = run_rag6d("eval --dataset " + rag6d::test::lmo_dir() + " --split test --results " +
                           results("cnos-fastsammegapose_lmo-test_16ab01bd-f020-4194-9750-d42fc7f875d2.csv") +
                           " --errors mssd,mspd --out " + out);
  INFO(r.output);
  REQUIRE(r.status == 0);
  const nlohmann::json s = read_json(out);
  CHECK(s.at("bop19_average_recall_mssd").get<double>() == Approx(0.49411764705882344).margin(1e-9));
  CHECK(s.at("bop19_average_recall_mspd").get<double>() == Approx(0.6067128027681661).margin(1e-9));
  CHECK_FALSE(s.contains("bop19_average_recall"));  // only with all three errors
  CHECK_FALSE(s.contains("bop19_average_recall_vsd"));
  CHECK(s.at("object_average_recall_mssd").size() == 8);
  CHECK(r.output.find("     all       1445    0.4941    0.6067") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("rag6d eval scores the ground truth 1 and says why VSD is skipped") {
  REQUIRE_SHARED_DATA();
  const auto dir = rag6d::test::temp_dir("cli_eval_gt");
  const std::string out = (dir / "s.json").string();
  const auto r = run_rag6d("eval --dataset " + rag6d::test::lmo_dir() + " --results " +
                           results("gt-pbrreal-rgb-mmodel_lmo-test_lmo.csv") + " --out " + out);
  INFO(r.output);
  REQUIRE(r.status == 0);
  CHECK(r.output.find("VSD skipped: 199 of 200 target images have no depth image") != std::string::npos);
  const nlohmann::json s = read_json(out);
  CHECK(s.at("bop19_average_recall_mssd").get<double>() == 1.0);
  CHECK(s.at("bop19_average_recall_mspd").get<double>() == 1.0);
  CHECK(s.at("skipped_vsd").get<std::string>().find("no depth image") != std::string::npos);
  std::filesystem::remove_all(dir);
}

TEST_CASE("rag6d eval computes VSD and the overall AR where depth exists") {
  REQUIRE_SHARED_DATA();
  const auto dir = rag6d::test::temp_dir("cli_eval_vsd");
  // The targets of image 3, the one with a depth image.
  std::ofstream(dir / "targets.json") << R"([{"im_id": 3, "inst_count": 1, "obj_id": 1, "scene_id": 2},
                                             {"im_id": 3, "inst_count": 1, "obj_id": 5, "scene_id": 2}])";
  const std::string out = (dir / "s.json").string();
  const auto r = run_rag6d("eval --dataset " + rag6d::test::lmo_dir() + " --results " +
                           results("gt-pbrreal-rgb-mmodel_lmo-test_lmo.csv") + " --targets " +
                           (dir / "targets.json").string() + " --out " + out);
  INFO(r.output);
  REQUIRE(r.status == 0);
  const nlohmann::json s = read_json(out);
  CHECK(s.at("bop19_average_recall_vsd").get<double>() == 1.0);
  CHECK(s.at("bop19_average_recall").get<double>() == 1.0);
  CHECK(s.at("recalls_vsd").size() == 100);
  std::filesystem::remove_all(dir);
}

TEST_CASE("rag6d eval: bad input is one error line naming the file and line") {
  REQUIRE_SHARED_DATA();
  const auto dir = rag6d::test::temp_dir("cli_eval_bad");
  const std::string csv = (dir / "bad_lmo-test.csv").string();
  std::ofstream(csv) << "scene_id,im_id,obj_id,score,R,t,time\n"
                        "2,3,1,0.9,1 0 0 0 1 0 0 0 1,0 0 1000,1\n"
                        "2,3,4,0.9,1 0 0 0 1 0 0 0 1,0 0 1000,1\n";
  auto r = run_rag6d("eval --dataset " + rag6d::test::lmo_dir() + " --results " + csv + " --errors mssd --out " +
                     (dir / "s.json").string());
  CHECK(r.status == 1);
  CHECK(r.output == "rag6d eval: error: " + csv + ":3: obj_id 4 is not an object of the dataset\n");
  CHECK_FALSE(std::filesystem::exists(dir / "s.json"));

  std::ofstream(csv) << "scene_id,im_id,obj_id,score,R,t,time\n2,4,1,0.9,1 0 0 0 1 0 0 0 1,0 0 1000,1\n";
  r = run_rag6d("eval --dataset " + rag6d::test::lmo_dir() + " --results " + csv + " --errors mssd --out " +
                (dir / "s.json").string());
  CHECK(r.output == "rag6d eval: error: " + csv + ":2: scene 2 image 4 is not in the dataset split\n");

  r = run_rag6d("eval --dataset " + rag6d::test::lmo_dir() + " --results " + csv + " --errors add --out x.json");
  CHECK(r.status == 2);
  CHECK(r.output.find("--errors: unknown pose error 'add'") != std::string::npos);
  r = run_rag6d("eval --dataset " + rag6d::test::lmo_dir() + " --out x.json");
  CHECK(r.status == 2);
  CHECK(r.output.find("missing required option --results") != std::string::npos);
  std::filesystem::remove_all(dir);
}
