// Every command, given a missing file, a folder instead of a file (or a file instead of a folder),
// an empty file, a file of the wrong format or an unwritable output path: one error line naming the
// path, a non-zero exit, and no partial output left behind.
#include <catch2/catch.hpp>

#include <algorithm>
#include <fstream>

#include "apps/run_command.h"
#include "core/strict_json.h"
#include "nn/linear.h"
#include "test_data.h"
#include "train/checkpoint.h"

using namespace rag6d;
using test::run_rag6d;
namespace fs = std::filesystem;

namespace {

// A small valid test split, a config, a checkpoint, and the bad inputs, shared by the cases below.
struct Inputs {
  fs::path root = test::temp_dir("bad_input");
  std::string data = (root / "data").string();
  std::string config = (root / "run.json").string();
  std::string checkpoint = (root / "checkpoint.safetensors").string();
  std::string results = (root / "m_builtin-test.csv").string();
  std::string module = (root / "resnet.json").string();
  // The bad ones.
  std::string missing = (root / "missing.json").string();
  std::string folder = (root / "folder").string();
  std::string empty = (root / "empty.json").string();
  std::string text = (root / "text.json").string();            // a file of the wrong format
  std::string plain = (root / "plain").string();               // a file where a folder belongs
  std::string unwritable = (root / "plain" / "out").string();  // below a file: can never be created

  Inputs() {
    setenv("RAG6D_QUIET", "1", 1);
    REQUIRE(run_rag6d("objects --out " + data + " --resolution 6").status == 0);
    REQUIRE(run_rag6d("synth --models " + data + "/models --out " + data +
                      " --split test --scenes 1 --images 1 --width 64 --height 48 --objects-per-image 2")
                .status == 0);
    nlohmann::json c = read_json_file(test::source_dir() + "/configs/tiny.json");
    c["dataset"] = {{"root", "data"}};
    std::ofstream(config) << c.dump();
    nn::Linear layer(2, 2);
    save_checkpoint(checkpoint, layer, nullptr, {});
    std::ofstream(results) << "scene_id,im_id,obj_id,score,R,t,time\n";
    std::ofstream(module) << R"({"arch": "resnet", "depth": 18})";
    fs::create_directories(folder);
    std::ofstream{empty};
    std::ofstream(text) << "this is not the expected format\n";
    std::ofstream(plain) << "a file\n";
  }
  ~Inputs() { fs::remove_all(root); }
};

Inputs& inputs() {
  static Inputs in;
  return in;
}

// Runs `rag6d ARGS`, expecting a failure reported on one line that names `path`.
void check_fails_naming(const std::string& args, const std::string& path) {
  const auto r = run_rag6d("--quiet " + args);
  INFO("rag6d " << args << "\n" << r.output);
  CHECK(r.status != 0);
  CHECK(std::count(r.output.begin(), r.output.end(), '\n') == 1);
  CHECK_THAT(r.output, Catch::StartsWith("rag6d ") && Catch::Contains(": error: ") && Catch::Contains(path));
}

// The four bad versions of a file input, substituted for {} in `args`.
void check_bad_files(const std::string& args, const std::vector<std::string>& bad) {
  for (const std::string& path : bad) {
    std::string a = args;
    a.replace(a.find("{}"), 2, path);
    check_fails_naming(a, path);
  }
}

std::vector<std::string> bad_files() {
  const Inputs& in = inputs();
  return {in.missing, in.folder, in.empty, in.text};
}

std::vector<std::string> bad_folders() {
  const Inputs& in = inputs();
  return {in.missing, in.plain};
}

// After a failed write, neither the output nor a temporary of it exists.
void check_nothing_written(const fs::path& folder) {
  for (const auto& entry : fs::directory_iterator(folder))
    CHECK(entry.path().filename().string().find(".tmp.") == std::string::npos);
}

}  // namespace

TEST_CASE("bad input: the config-driven commands (kb, train, model-info, infer)") {
  const Inputs& in = inputs();
  for (const char* command : {"kb", "train", "model-info"})
    check_bad_files(std::string(command) + " --config {}", bad_files());
  check_bad_files("infer --config {} --checkpoint " + in.checkpoint + " --out " + in.root.string() + "/r.csv",
                  bad_files());
  check_bad_files("infer --config " + in.config + " --checkpoint {} --out " + in.root.string() + "/r.csv", bad_files());
  check_bad_files("infer --config " + in.config + " --checkpoint " + in.checkpoint + " --detections {} --out " +
                      in.root.string() + "/r.csv",
                  bad_files());
  check_bad_files("infer --config " + in.config + " --checkpoint " + in.checkpoint + " --targets {} --out " +
                      in.root.string() + "/r.csv",
                  bad_files());
  for (const std::string& out : {in.unwritable, in.folder})
    check_fails_naming("infer --config " + in.config + " --checkpoint " + in.checkpoint + " --out " + out, out);
  CHECK_FALSE(fs::exists(in.root / "r.csv"));
  check_nothing_written(in.root);
}

TEST_CASE("bad input: eval") {
  const Inputs& in = inputs();
  const std::string out = " --out " + in.root.string() + "/scores.json";
  check_bad_files("eval --dataset {} --results " + in.results + out, bad_folders());
  check_bad_files("eval --dataset " + in.data + " --results {}" + out, bad_files());
  check_bad_files("eval --dataset " + in.data + " --results " + in.results + " --targets {}" + out, bad_files());
  for (const std::string& path : {in.unwritable, in.folder})
    check_fails_naming("eval --dataset " + in.data + " --results " + in.results + " --out " + path, path);
  CHECK_FALSE(fs::exists(in.root / "scores.json"));
  check_nothing_written(in.root);
}

TEST_CASE("bad input: forward") {
  const Inputs& in = inputs();
  const std::string out = " --output " + in.root.string() + "/features.safetensors";
  check_bad_files("forward --module {} --input " + in.checkpoint + out, bad_files());
  check_bad_files("forward --module " + in.module + " --input {}" + out, bad_files());
  // A valid safetensors file without the tensor "x" is the wrong format too.
  check_fails_naming("forward --module " + in.module + " --input " + in.checkpoint + out, in.checkpoint);
  CHECK_FALSE(fs::exists(in.root / "features.safetensors"));
}

TEST_CASE("bad input: objects, synth, gt-info, render-gt, check, demo") {
  const Inputs& in = inputs();
  check_fails_naming("objects --out " + in.unwritable, in.unwritable);
  check_bad_files("synth --models {} --out " + in.root.string() + "/synth", bad_folders());
  check_fails_naming("synth --models " + in.folder + " --out " + in.root.string() + "/synth", in.folder);  // no models
  check_bad_files("synth --models " + in.data + "/models --out " + in.root.string() + "/synth --camera {}",
                  bad_files());
  check_fails_naming("synth --models " + in.data + "/models --out " + in.unwritable, in.unwritable);
  CHECK_FALSE(fs::exists(in.root / "synth"));
  check_bad_files("gt-info --dataset {} --split test", bad_folders());
  check_fails_naming("gt-info --dataset " + in.data + " --split nosuchsplit", in.data + "/nosuchsplit");
  check_bad_files("render-gt --dataset {} --scene 0 --image 0 --out " + in.root.string() + "/o.png", bad_folders());
  for (const std::string& out : {in.unwritable + ".png", in.folder + "/sub/o.png"})
    check_fails_naming("render-gt --dataset " + in.data + " --split test --scene 0 --image 0 --out " + out, out);
  CHECK_FALSE(fs::exists(in.root / "o.png"));
  check_bad_files("check --dataset {}", bad_folders());
  check_fails_naming("demo --out " + in.unwritable, in.unwritable);
}

TEST_CASE("bad input: pretrain and kb-check (configs without a ViT, missing photo, model or scene folders)") {
  const Inputs& in = inputs();
  nlohmann::json c = read_json_file(in.config);
  c["model"]["variant"] = "surfemb";
  const std::string surfemb = (in.root / "surfemb.json").string();
  std::ofstream(surfemb) << c.dump();
  for (const char* command : {"pretrain", "kb-check"}) {
    check_bad_files(std::string(command) + " --config {}", bad_files());
    check_fails_naming(std::string(command) + " --config " + surfemb, surfemb);
    check_bad_files(std::string(command) + " --config " + in.config + " --textures {}", bad_folders());
    check_bad_files(std::string(command) + " --config " + in.config + " --models {}", bad_folders());
  }
  check_fails_naming("pretrain --config " + in.config + " --textures " + in.folder, in.folder);  // no photographs
  check_bad_files("kb-check --config " + in.config + " --real {}", bad_folders());
  check_fails_naming("pretrain --config " + in.config + " --out " + in.unwritable, in.unwritable);
  check_fails_naming("pretrain --config " + in.config + " --resume", "run.vit.checkpoint.safetensors");
  CHECK_FALSE(fs::exists(in.root / "run.vit.safetensors"));
  CHECK_FALSE(fs::exists(in.root / "run.vit.checkpoint.safetensors"));
  check_nothing_written(in.root);
}

TEST_CASE("bad input: a config whose output folders cannot be created (kb.out, train.out)") {
  const Inputs& in = inputs();
  nlohmann::json c = read_json_file(in.config);
  c["kb"]["out"] = "plain/kb";
  c["train"] = {{"out", "plain/run"}};
  const std::string config = (in.root / "unwritable_outputs.json").string();
  std::ofstream(config) << c.dump();
  check_fails_naming("kb --config " + config, in.plain + "/kb");
  check_fails_naming("train --config " + config, in.plain + "/run");
}

TEST_CASE("bad input: a file given as a folder is called a file, not a missing folder") {
  const Inputs& in = inputs();
  const std::string out = in.root.string();
  nlohmann::json c = read_json_file(in.config);
  c["dataset"]["root"] = "plain";
  const std::string file_as_dataset = (in.root / "file_as_dataset.json").string();
  std::ofstream(file_as_dataset) << c.dump();
  c = read_json_file(in.config);
  c["kb"]["out"] = "plain";
  c["train"] = {{"out", "plain"}};
  const std::string file_as_outputs = (in.root / "file_as_outputs.json").string();
  std::ofstream(file_as_outputs) << c.dump();
  const std::vector<std::string> commands = {
      "check --dataset {}",
      "eval --dataset {} --results " + in.results + " --out " + out + "/s.json",
      "gt-info --dataset {} --split test",
      "render-gt --dataset {} --scene 0 --image 0 --out " + out + "/o.png",
      "models-info --models {}",
      "synth --models {} --out " + out + "/synth",
      "synth --models " + in.data + "/models --out {}",
      "objects --out {}",
      "demo --out {}",
      "kb --config " + file_as_dataset,
      "train --config " + file_as_dataset,
      "infer --config " + file_as_dataset + " --checkpoint " + in.checkpoint + " --out " + out + "/r.csv",
      "kb --config " + file_as_outputs,
      "train --config " + file_as_outputs};
  for (const std::string& args : commands) {
    std::string a = args;
    if (a.find("{}") != std::string::npos) a.replace(a.find("{}"), 2, in.plain);
    const auto r = run_rag6d("--quiet " + a);
    INFO("rag6d " << a << "\n" << r.output);
    CHECK(r.status != 0);
    CHECK_THAT(r.output, Catch::Contains(in.plain + ": is a file, expected the ") ||
                             Catch::Contains(": " + in.plain + " is not a folder"));
  }
  CHECK_FALSE(fs::exists(in.root / "synth"));
  CHECK_FALSE(fs::exists(in.root / "r.csv"));
}
