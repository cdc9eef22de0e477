// Data-parallel training with MPI (train/data_parallel.h): two processes on this machine must train
// the same network as one process with the same global batch.
#include <catch2/catch.hpp>

#include <unistd.h>
#include <algorithm>
#include <cmath>
#include <fstream>

#include "apps/run_command.h"
#include "core/safetensors.h"
#include "core/strict_json.h"
#include "models/encoders.h"
#include "test_data.h"
#include "train/knowledge_bases.h"
#include "train/test_datasets.h"

using namespace rag6d;
namespace fs = std::filesystem;

#ifdef RAG6D_MPIEXEC

namespace {

// configs/tiny.json over the tiny synthetic split; batch 3 so that 2 processes get unequal shards.
std::string write_config(const fs::path& root, const std::string& out, int steps, const nlohmann::json& kb = {}) {
  nlohmann::json c = read_json_file(test::source_dir() + "/configs/tiny.json");
  c["dataset"] = {{"root", "data"}, {"models", "../objects/models"}, {"min_px_count_visib", 100}};
  c["kb"]["out"] = "kb";
  c["kb"]["points"] = 64;
  if (!kb.is_null()) c["kb"].update(kb);
  c["train"] = {{"out", out},     {"batch", 3},   {"steps", steps}, {"n_pos", 32},       {"n_neg", 32},
                {"log_every", 1}, {"workers", 1}, {"lr", 1e-3},     {"warmup_steps", 1}, {"sync_batchnorm", true}};
  const std::string path = (root / (out + ".json")).string();
  std::ofstream(path) << c.dump(1);
  return path;
}

// mpirun with 2 processes of one thread each. As root OpenMPI needs its consent flag; on a 1-core
// machine --oversubscribe lets it start 2 processes; containers often forbid the cross-process
// memory copies of its shared-memory transport, so the test does without them.
test::CommandResult mpirun2(const std::string& rag6d_arguments) {
  std::string line = std::string(RAG6D_MPIEXEC) + " -np 2 --oversubscribe --bind-to none";
  if (geteuid() == 0) line += " --allow-run-as-root";
  return test::run_command("OMPI_MCA_btl_vader_single_copy_mechanism=none " + line + " " + RAG6D_EXE +
                           " --threads 1 --quiet " + rag6d_arguments);
}

test::CommandResult train(const std::string& config, const std::string& extra = "") {
  return test::run_rag6d("--threads 1 --quiet train --config " + config + extra);
}

// The largest |a - b| over the tensors of two checkpoints whose names end with `suffix`, relative to
// the largest |a|.
double relative_difference(const fs::path& a, const fs::path& b, const std::string& suffix) {
  const auto ta = load_safetensors(a.string()), tb = load_safetensors(b.string());
  double diff = 0, scale = 0;
  int compared = 0;
  for (const auto& [name, x] : ta) {
    if (name.size() < suffix.size() || name.compare(name.size() - suffix.size(), suffix.size(), suffix) != 0) continue;
    REQUIRE(tb.count(name));
    const std::vector<double> u = x.to_doubles(), v = tb.at(name).to_doubles();
    REQUIRE(u.size() == v.size());
    for (size_t i = 0; i < u.size(); ++i) {
      diff = std::max(diff, std::abs(u[i] - v[i]));
      scale = std::max(scale, std::abs(u[i]));
    }
    ++compared;
  }
  REQUIRE(compared > 0);
  return diff / scale;
}

std::vector<double> logged_losses(const fs::path& run) {
  std::vector<double> losses;
  std::ifstream in(run / "log.jsonl");
  std::string line;
  while (std::getline(in, line)) {
    const nlohmann::json j = nlohmann::json::parse(line);
    if (j.contains("loss")) losses.push_back(j["loss"].get<double>());  // not the data lines
  }
  return losses;
}

// Two runs trained on the same batches with the same gradients: the same whole-batch losses, and
// the same Adam moments (the running averages of the gradients and of their squares). Parameters
// are not compared element by element: Adam turns the rounding noise of (near-)zero gradients into
// steps of size lr, so even one process with 1 and with 2 threads differs there by up to ~lr.
// Measured on the tiny config and split (2026-12-24, the KB rendered under per-crop normalisation): after
// the first step the moments of 1 and 2 processes differ by 2e-6 relative (rounding: the gradients are
// the same); after 3 steps by 5.8e-3, as Adam's lr-sized steps on near-zero gradients feed that rounding
// back (1 and 2 threads of one process give identical moments); without synchronised BatchNorm, by 0.1.
// The feedback depends on the data: after the training crops' ground truth came from simplified
// meshes (d0d37e1) the 3-step moments differed by 1.1e-2, so the bound is 2e-2, still well below 0.1.
void require_same_training(const fs::path& a, const fs::path& b) {
  const std::vector<double> la = logged_losses(a), lb = logged_losses(b);
  REQUIRE(la.size() == lb.size());
  for (size_t i = 0; i < la.size(); ++i) CHECK(lb[i] == Approx(la[i]).epsilon(1e-4));
  const fs::path ca = a / "checkpoint.safetensors", cb = b / "checkpoint.safetensors";
  CHECK(relative_difference(ca, cb, ".exp_avg") < 2e-2);
  CHECK(relative_difference(ca, cb, ".exp_avg_sq") < 2e-2);
}

// The tiny split in ROOT, its KBs, and 3 steps of the same run by one process (ROOT/one) and by
// two (ROOT/two), `kb` merged into the configs' kb section; both must succeed.
void train_one_and_two(const fs::path& root, const nlohmann::json& kb = {}) {
  test::write_tiny_train_split(root, 1, 3);
  const std::string one = write_config(root, "one", 3, kb), two = write_config(root, "two", 3, kb);
  const LoadedConfig loaded = load_run_config(one);
  build_run_knowledge_bases(loaded, *make_vit(loaded.config.model.vit, loaded.base_dir), false);
  const auto single = train(one);
  INFO(single.output);
  REQUIRE(single.status == 0);
  const auto parallel = mpirun2("train --config " + two);
  INFO(parallel.output);
  REQUIRE(parallel.status == 0);
  // rank 0 alone reports
  const std::string done = "trained steps 0..3";
  CHECK(parallel.output.find(done) != std::string::npos);
  CHECK(parallel.output.find(done) == parallel.output.rfind(done));
}

}  // namespace

TEST_CASE("mpirun -np 2 rag6d train matches one process with the same global batch, and resumes with any K") {
  const fs::path root = test::temp_dir("distributed");
  train_one_and_two(root);
  require_same_training(root / "one", root / "two");

  // 2 steps on 2 processes, then the third on one.
  const std::string split = write_config(root, "split", 2);
  REQUIRE(mpirun2("train --config " + split).status == 0);
  const auto resumed = train(write_config(root, "split", 3), " --resume");
  INFO(resumed.output);
  REQUIRE(resumed.status == 0);
  require_same_training(root / "one", root / "split");
  fs::remove_all(root);
}

TEST_CASE("mpirun -np 2 with kb.features \"network\": the KB refreshes keep the processes training as one") {
  const fs::path root = test::temp_dir("distributed_network_kb");
  train_one_and_two(root, {{"features", "network"}, {"refresh_every", 1}});
  require_same_training(root / "one", root / "two");
  CHECK(relative_difference(root / "one" / "checkpoint.safetensors", root / "two" / "checkpoint.safetensors",
                            ".features") < 2e-2);  // the KBs, knowledge.<i>.features
  fs::remove_all(root);
}

TEST_CASE("mpirun: an error on one or on every process stops them all with the message") {
  const fs::path root = test::temp_dir("distributed_error");
  nlohmann::json c = read_json_file(test::source_dir() + "/configs/tiny.json");
  c["train"] = {{"out", "run"}, {"batch", 1}};
  const std::string config = (root / "run.json").string();
  std::ofstream(config) << c.dump(1);
  const auto every = mpirun2("train --config " + config);
  INFO(every.output);
  CHECK(every.status != 0);
  CHECK_THAT(every.output,
             Catch::Contains("of 2: rag6d train: error: train.batch (1) is smaller than the number of processes (2)"));

  // Only rank 0 looks at the run folder: rank 1 goes on until rank 0's abort ends it.
  c["train"]["batch"] = 2;
  std::ofstream(config) << c.dump(1);
  fs::create_directories(root / "run");
  std::ofstream(root / "run" / "checkpoint.safetensors") << "earlier run";
  const auto one = mpirun2("train --config " + config);
  INFO(one.output);
  CHECK(one.status != 0);
  CHECK_THAT(one.output, Catch::Contains("rank 0 of 2: rag6d train: error: ") && Catch::Contains("pass --resume"));
  fs::remove_all(root);
}

#else

TEST_CASE("mpirun rag6d train (skipped: built without MPI)") {
  WARN("skipped: rag6d was built without MPI (install libopenmpi-dev openmpi-bin and configure with -DRAG6D_MPI=ON)");
}

#endif
