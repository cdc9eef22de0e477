// rag6d report: the page renders in a real browser (headless Chromium) with its images and
// tables; a missing or partial run is one clear error. Also: the warnings of train and infer.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <utility>

#include "apps/run_command.h"
#include "core/strict_json.h"
#include "test_data.h"

using rag6d::test::run_command;
using rag6d::test::run_rag6d;
namespace fs = std::filesystem;

namespace {

// A trained toy run with results and scores (the numbers mean nothing after two steps).
struct ToyRun {
  fs::path root = rag6d::test::temp_dir("report");
  std::string config = (root / "run.json").string();
  std::string csv = (root / "toy_builtin-test.csv").string(), scores = (root / "scores.json").string();
  std::string train_output, infer_output;

  static std::string run(const std::string& args) {
    const auto r = run_rag6d(args);
    INFO(args << "\n" << r.output);
    REQUIRE(r.status == 0);
    return r.output;
  }

  ToyRun() {
    const std::string data = (root / "data").string();
    run("--quiet objects --out " + data + " --resolution 8");
    run("--quiet synth --models " + data + "/models --out " + data + " --scenes 1 --images 2 --width 160 --height 120");
    run("--quiet synth --models " + data + "/models --out " + data +
        " --split test --scenes 1 --images 2 --width 160 --height 120 --seed 7");
    nlohmann::json c = rag6d::read_json_file(rag6d::test::source_dir() + "/configs/tiny.json");
    c["dataset"] = {{"root", "data"}, {"min_px_count_visib", 50}};
    c["kb"]["out"] = "kb";
    c["kb"]["points"] = 64;
    c["train"] = {{"out", "run"}, {"batch", 2}, {"steps", 2}, {"n_pos", 32}, {"n_neg", 32}, {"workers", 1}};
    c["infer"] = {{"hypotheses", 100}, {"scored", 20}, {"surface_points", 300}};
    std::ofstream(config) << c.dump(1);
    run("--quiet kb --config " + config);
    train_output = run("train --config " + config);
    infer_output = run("infer --config " + config + " --checkpoint " + (root / "run/checkpoint.safetensors").string() +
                       " --out " + csv);
    run("--quiet eval --dataset " + data + " --split test --results " + csv + " --out " + scores);
  }
  ~ToyRun() { fs::remove_all(root); }
};

int count(const std::string& text, const std::string& word) {
  int n = 0;
  for (size_t at = text.find(word); at != std::string::npos; at = text.find(word, at + 1)) ++n;
  return n;
}

// Debian's chromium; empty when it is not installed.
std::string chromium() {
  for (const char* name : {"chromium", "chromium-browser"}) {
    const auto r = run_command(std::string("command -v ") + name);
    if (r.status == 0 && !r.output.empty()) return r.output.substr(0, r.output.find('\n'));
  }
  return "";
}

}  // namespace

TEST_CASE("rag6d report writes a page that headless Chromium renders with its images and tables") {
  const ToyRun toy;
  // One warning in training, naming every random encoder; none about the trained ones at inference.
  CHECK(count(toy.train_output, "warning:") == 1);
  CHECK(toy.train_output.find("the ResNet-18 trunk") != std::string::npos);
  CHECK(count(toy.infer_output, "warning:") == 1);
  CHECK(toy.infer_output.find("ResNet") == std::string::npos);
  // Not a terminal: progress in plain lines.
  CHECK(toy.train_output.find('\r') == std::string::npos);
  CHECK(toy.train_output.find("\033[") == std::string::npos);

  const std::string page = (toy.root / "report.html").string();
  const auto r = run_rag6d("report --config " + toy.config + " --results " + toy.csv + " --scores " + toy.scores +
                           " --gallery 2 --out " + page);
  INFO(r.output);
  REQUIRE(r.status == 0);
  std::ifstream in(page);
  const std::string html((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  CHECK(html.find("src=\"file:") == std::string::npos);  // self-contained: no file references
  CHECK(html.find("src=\"http") == std::string::npos);
  for (const char* id : {"scores-table", "training-table", "recall-table", "timings-table", "gallery"})
    CHECK(html.find(std::string("id=\"") + id + "\"") != std::string::npos);

  const std::string browser = chromium();
  if (browser.empty()) {
    WARN("skipped the browser check: chromium is not installed (scripts/install-deps.sh --tests installs it)");
    return;
  }
  const fs::path profile = toy.root / "chromium-profile";
  const std::string flags =
      " --headless --no-sandbox --disable-gpu --disable-quic --no-first-run --disable-background-networking"
      " --disable-component-update --disable-sync --user-data-dir=" +
      profile.string();
  const auto dom = run_command(browser + flags + " --dump-dom file://" + page + " 2>/dev/null");
  INFO(dom.output.substr(0, 2000));
  REQUIRE(dom.status == 0);
  // The page's own script counts the images that decoded (a broken data: URI has no natural width).
  std::smatch m;
  REQUIRE(std::regex_search(dom.output, m, std::regex("data-images=\"(\\d+)\" data-images-decoded=\"(\\d+)\"")));
  CHECK(std::stoi(m[1]) >= 2);  // loss curves, recall plots, and the instances (when a pose was found)
  CHECK(m[1] == m[2]);
  CHECK(count(dom.output, "<table") >= 4);
  CHECK(dom.output.find("AR_MSSD") != std::string::npos);
}

TEST_CASE("rag6d report RUN_OR_RESULTS finds the run from its folder or from its results CSV") {
  const ToyRun toy;
  // The run folder: its config.json (absolute paths) names the data; the page goes inside it.
  const auto from_run = run_rag6d("report " + (toy.root / "run").string());
  INFO(from_run.output);
  REQUIRE(from_run.status == 0);
  const fs::path run_page = toy.root / "run" / "report.html";
  REQUIRE(fs::exists(run_page));
  std::ifstream run_in(run_page);
  const std::string run_html((std::istreambuf_iterator<char>(run_in)), std::istreambuf_iterator<char>());
  CHECK(run_html.find("id=\"training-table\"") != std::string::npos);
  CHECK(run_html.find("id=\"scores-table\"") == std::string::npos);  // no results given

  // The results CSV: the run config comes from the _timings.json beside it; scores are given.
  const auto from_results = run_rag6d("report " + toy.csv + " --scores " + toy.scores + " --gallery 1");
  INFO(from_results.output);
  REQUIRE(from_results.status == 0);
  const fs::path results_page = toy.root / "toy_builtin-test_report.html";
  REQUIRE(fs::exists(results_page));
  std::ifstream results_in(results_page);
  const std::string results_html((std::istreambuf_iterator<char>(results_in)), std::istreambuf_iterator<char>());
  for (const char* id : {"scores-table", "training-table", "recall-table"})
    CHECK(results_html.find(std::string("id=\"") + id + "\"") != std::string::npos);

  // Results without their scores: one clear error, no page.
  const auto no_scores = run_rag6d("report " + toy.csv + " --out " + (toy.root / "x.html").string());
  CHECK(no_scores.status == 1);
  CHECK(no_scores.output.find("results without scores") != std::string::npos);
  CHECK(!fs::exists(toy.root / "x.html"));
}

TEST_CASE("rag6d report on a missing or partial run is one clear error") {
  const fs::path root = rag6d::test::temp_dir("report_missing");
  nlohmann::json c = rag6d::read_json_file(rag6d::test::source_dir() + "/configs/tiny.json");
  c["train"] = {{"out", "run"}};
  const std::string config = (root / "run.json").string(), page = (root / "report.html").string();
  std::ofstream(config) << c.dump(1);
  auto report = [&] {
    const auto r = run_rag6d("report --config " + config + " --out " + page);
    INFO(r.output);
    CHECK(r.status == 1);
    CHECK(count(r.output, "\n") == 1);
    CHECK(r.output.rfind("rag6d report: error: cannot report on " + config + ": ", 0) == 0);
    CHECK(!fs::exists(page));
    return r.output;
  };
  CHECK(report().find("does not exist (not trained yet") != std::string::npos);
  fs::create_directories(root / "run");
  std::ofstream(root / "run" / "log.jsonl") << R"({"data":{"images":2},"step":0})" "\n";
  const std::string partial = report();
  CHECK(partial.find("has no logged training step") != std::string::npos);
  CHECK(partial.find("has no checkpoint") != std::string::npos);

  // RUN_OR_RESULTS that is neither, or a folder that is not a run.
  for (const auto& [arg, message] : {std::pair<std::string, std::string>{(root / "nothing").string(), "is neither a run folder nor a results CSV"},
                                     {root.string(), "is not a run folder: it has no config.json"},
                                     {(root / "missing.csv").string(), "no results file"}}) {
    const auto r = run_rag6d("report " + arg);
    INFO(r.output);
    CHECK(r.status == 1);
    CHECK(count(r.output, "\n") == 1);
    CHECK(r.output.find(message) != std::string::npos);
  }
  fs::remove_all(root);
}
