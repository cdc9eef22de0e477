#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "train/loss_curve.h"

using namespace rag6d;
namespace fs = std::filesystem;

TEST_CASE("nice_ticks are 1, 2 or 5 times a power of ten apart and cover the range") {
  CHECK(nice_ticks(0, 1000, 5) == std::vector<double>{0, 200, 400, 600, 800, 1000});
  const std::vector<double> t = nice_ticks(5.31, 6.27, 5);
  REQUIRE(t.size() >= 3);
  CHECK(t.front() <= 5.31);
  CHECK(t.back() >= 6.27);
  CHECK(t[1] - t[0] == Approx(0.2));
}

TEST_CASE("moving_average is the trailing mean, shorter at the start") {
  const auto m = moving_average({{0, 1}, {1, 3}, {2, 5}, {3, 7}}, 2);
  REQUIRE(m.size() == 4);
  CHECK(m[0].second == 1);
  CHECK(m[1].second == 2);
  CHECK(m[3].second == 6);
  CHECK(m[3].first == 3);
}

TEST_CASE("loss_panels: InfoNCE, mask and total with validation apart, and a torn last line is skipped") {
  const fs::path log = fs::temp_directory_path() / "rag6d_test_loss_panels.jsonl";
  std::ofstream(log) << R"({"data":{"images":4},"step":0})" "\n"
                     << R"({"step":0,"loss":6.2,"infonce":5.5,"mask":0.7})" "\n"
                     << R"({"step":10,"loss":5.9,"infonce":5.3,"mask":0.6})" "\n"
                     << R"({"step":10,"validation_loss":6.0})" "\n"
                     << R"({"step":20,"loss":5.)";
  TrainConfig t;
  t.mask_loss = "bce";
  t.n_neg = 256;
  const std::vector<PlotPanel> panels = loss_panels(log.string(), t);
  fs::remove(log);
  REQUIRE(panels.size() == 3);
  CHECK(panels[0].title == "InfoNCE (nats)");
  CHECK(panels[0].series[0].points.size() == 2);
  CHECK(*panels[0].reference == Approx(std::log(257.0)));
  CHECK(panels[1].title == "mask loss: BCE (nats)");
  CHECK(panels[1].series[0].points.back().second == 0.6);
  REQUIRE(panels[2].series.size() == 2);
  CHECK(panels[2].series[1].points == std::vector<std::pair<double, double>>{{10, 6.0}});
  const cv::Mat img = draw_panels(panels);
  CHECK(img.cols == 3 * img.rows * 420 / 360);
  CHECK(cv::countNonZero(img.reshape(1) != 255) > 1000);  // something was drawn

  // With the retrieval loss weighted, its own panel before the total's.
  std::ofstream(log) << R"({"step":0,"loss":9.0,"infonce":5.5,"mask":0.7,"retrieval":5.4})"
                     << "\n";
  t.retrieval_weight = 0.5;
  const std::vector<PlotPanel> with_retrieval = loss_panels(log.string(), t);
  fs::remove(log);
  REQUIRE(with_retrieval.size() == 4);
  CHECK(with_retrieval[2].series[0].points == std::vector<std::pair<double, double>>{{0, 5.4}});
  CHECK(with_retrieval[3].title == "total: InfoNCE + 1 x mask + 0.5 x retrieval");
}
