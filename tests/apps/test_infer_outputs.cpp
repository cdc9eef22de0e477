// rag6d infer writes its results CSV and its overlay folder only when the run completes: a run that
// fails half-way leaves neither (and no temporary), and the outputs of an earlier run as they were.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "apps/run_command.h"
#include "core/strict_json.h"
#include "test_data.h"
#include "train/checkpoint.h"
#include "train/run_model.h"

using namespace rag6d;
using test::run_rag6d;
namespace fs = std::filesystem;

namespace {

void require_success(const std::string& args) {
  const auto r = run_rag6d("--quiet " + args);
  INFO("rag6d " << args << "\n" << r.output);
  REQUIRE(r.status == 0);
}

}  // namespace

TEST_CASE("infer --overlays: the overlay folder appears with the CSV, a failed run leaves neither") {
  const fs::path root = test::temp_dir("infer_outputs");
  const std::string data = (root / "data").string(), config = (root / "run.json").string(),
                    checkpoint = (root / "untrained.safetensors").string();
  require_success("objects --out " + data + " --resolution 6");
  require_success("synth --models " + data + "/models --out " + data +
                  " --split test --scenes 1 --images 2 --width 64 --height 48 --objects-per-image 2");
  // The SurfEmb variant of the tiny network needs no knowledge base; untrained weights do for the files.
  nlohmann::json c = read_json_file(test::source_dir() + "/configs/tiny.json");
  c["model"]["variant"] = "surfemb";
  c["dataset"] = {{"root", "data"}};
  c["infer"] = {{"hypotheses", 50}, {"scored", 10}, {"surface_points", 200}};
  std::ofstream(config) << c.dump();
  const LoadedConfig loaded = load_run_config(config);
  save_checkpoint(checkpoint, *build_run_model(loaded).model, nullptr, {});
  const std::string infer = "infer --config " + config + " --checkpoint " + checkpoint + " --overlays 2 --out ";

  const auto good = run_rag6d("--quiet " + infer + (root / "good.csv").string());
  INFO(good.output);
  REQUIRE(good.status == 0);
  CHECK(fs::exists(root / "good.csv"));
  // The per-stage timings, printed with the whole per object last and written beside the CSV.
  CHECK_THAT(good.output, Catch::Contains("  network forward ") && Catch::Contains("  P3P "));
  CHECK(good.output.substr(good.output.rfind('\n', good.output.size() - 2) + 1).rfind("per object: median ", 0) == 0);
  const nlohmann::json timings = read_json_file((root / "good_timings.json").string());
  CHECK(timings["objects"] == 4);
  CHECK(timings["stages"].back()["stage"] == "per object");
  CHECK(timings["stages"].back()["p90_ms"] >= timings["stages"].back()["median_ms"]);
  const std::vector<std::string> overlays{"000000_000000.png", "000000_000001.png"};
  CHECK(test::names_in(root / "good_overlays") == overlays);

  // With the second image's rgb file broken the run fails after the first overlay was written.
  const fs::path rgb = root / "data" / "test" / "000000" / "rgb";
  const std::vector<std::string> images = test::names_in(rgb);
  REQUIRE(images.size() == 2);
  std::ofstream(rgb / images[1]) << "not an image";
  const auto failed = run_rag6d("--quiet " + infer + (root / "failed.csv").string());
  INFO(failed.output);
  CHECK(failed.status != 0);
  CHECK_THAT(failed.output, Catch::Contains((rgb / images[1]).string()));
  CHECK(test::names_in(root) ==
        std::vector<std::string>{"data", "good.csv", "good_overlays", "good_timings.json", "run.json",
                                 "untrained.safetensors"});
  CHECK(test::names_in(root / "good_overlays") == overlays);
  fs::remove_all(root);
}
