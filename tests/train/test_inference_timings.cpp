#include <catch2/catch.hpp>

#include <nlohmann/json.hpp>

#include "train/inference_timings.h"

using namespace rag6d;

TEST_CASE("timing quantiles interpolate between order statistics as numpy does", "[timings]") {
  CHECK(quantile({}, 0.5) == 0);
  CHECK(quantile({7}, 0.9) == 7);
  CHECK(quantile({4, 1, 3, 2}, 0.5) == Approx(2.5));
  CHECK(quantile({10, 20, 30, 40, 50, 60, 70, 80, 90, 100, 110}, 0.9) == Approx(100));
  CHECK(quantile({1, 2}, 0.9) == Approx(1.9));
}

TEST_CASE("the timing summary lists the stages in order, the depth step only when on, per object last",
          "[timings]") {
  std::vector<ObjectTimings> objects(3);
  for (int i = 0; i < 3; ++i) {
    objects[i].forward_ms = 10 * (i + 1);
    objects[i].pose.p3p_ms = 5;
    objects[i].total_ms = 100 + i;
  }
  const std::vector<StageTiming> rgb = summarize_timings(objects, false);
  std::vector<std::string> names;
  for (const StageTiming& s : rgb) names.push_back(s.stage);
  CHECK(names == std::vector<std::string>{"image load", "crop", "network forward", "correspondence distribution",
                                          "hypothesis sampling", "P3P", "scoring", "refinement", "per object"});
  CHECK(rgb[2].median_ms == Approx(20));
  CHECK(rgb[2].p90_ms == Approx(28));
  CHECK(rgb[5].median_ms == 5);
  CHECK(rgb.back().median_ms == Approx(101));
  const std::vector<StageTiming> rgbd = summarize_timings(objects, true);
  REQUIRE(rgbd.size() == rgb.size() + 1);
  CHECK(rgbd[rgbd.size() - 2].stage == "depth step / ICP");

  const nlohmann::json j = nlohmann::json::parse(timings_json(rgb, {"/runs/run.json", "/runs/run/checkpoint.safetensors", 3, 2}));
  CHECK(j["config"] == "/runs/run.json");
  CHECK(j["checkpoint"] == "/runs/run/checkpoint.safetensors");
  CHECK(j["threads"] == 2);
  CHECK(j["objects"] == 3);
  CHECK(j["stages"].size() == rgb.size());
  CHECK(j["stages"][2]["stage"] == "network forward");
  CHECK(j["stages"][2]["p90_ms"].get<double>() == Approx(28));
}
