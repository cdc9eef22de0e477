// rag6d-bench: the engine's speed on op cases and on whole training steps (docs/performance.md).
//
//   rag6d-bench --cases FILE [--threads N] [--repeat R] [--only NAME[,NAME...]]
//       Times every case of FILE (bench/cases.json; format in bench/op_cases.h) and prints
//       {"case name": median ms, ...} on stdout: forward + backward when the case has
//       "backward": true, else forward. A table with the forward alone and CPU times goes to stderr.
//   rag6d-bench --step CONFIG [--threads N] [--repeat R] [--batch B] [--forward-only]
//       Prints {"train_step_ms", "batch", "infer_ms_per_object", "forward_one_crop_ms",
//       "forward_one_crop_unfolded_ms", "pose_ms", "stages"}: one training step (forward, backward,
//       Adam) at the config's batch size (or B), and the inference of one object (network forward of
//       one crop with the batch norms folded, as inference runs it, + pose estimation); "stages" are
//       the per-stage median and p90 over R objects, as `rag6d infer` reports them. With
//       --forward-only: the forward of one crop alone (forward_one_crop_ms and _unfolded_ms).
//   rag6d-bench --peak [--threads N]
//       Prints {"threads", "vector_floats", "fp32_peak_gflops_per_thread", "fp32_peak_gflops"}: the
//       float32 FMA peak measured with register-resident FMA chains on every thread at once, the
//       limit the kernels' GFLOP/s are compared with.
// Threads default to RAG6D_THREADS / OMP_NUM_THREADS / all cores. Exit status 2 on bad flags,
// 1 on a bad file.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>

#include "apps/program_environment.h"
#include "bench/fma_peak.h"
#include "bench/network_step.h"
#include "bench/op_cases.h"
#include "core/parallel.h"

using namespace rag6d;
using json = nlohmann::json;

namespace {

struct Flags {
  std::string cases, step, only;
  int threads = 0, repeat = 5, batch = 0;
  bool peak = false, forward_only = false;
};

constexpr const char* kUsage =
    "usage: rag6d-bench --cases FILE [--threads N] [--repeat R] [--only NAME,...]\n"
    "       rag6d-bench --step CONFIG [--threads N] [--repeat R] [--batch B] [--forward-only]\n"
    "       rag6d-bench --peak [--threads N]\n";

[[noreturn]] void usage(const std::string& error) {
  std::fprintf(stderr, "rag6d-bench: %s\n%s", error.c_str(), kUsage);
  std::exit(2);
}

int positive(const std::string& flag, const char* value) {
  char* end = nullptr;
  const long v = std::strtol(value, &end, 10);
  if (*end || v <= 0) usage(flag + " needs a positive integer, got \"" + value + "\"");
  return static_cast<int>(v);
}

Flags parse(int argc, char** argv) {
  Flags f;
  for (int i = 1; i < argc; ++i) {
    const std::string flag = argv[i];
    if (flag == "--help" || flag == "-h") {
      std::printf("%s", kUsage);
      std::exit(0);
    }
    if (flag == "--peak" || flag == "--forward-only") {
      (flag == "--peak" ? f.peak : f.forward_only) = true;
      continue;
    }
    if (i + 1 >= argc) usage(flag + " needs a value");
    const char* value = argv[++i];
    if (flag == "--cases")
      f.cases = value;
    else if (flag == "--step")
      f.step = value;
    else if (flag == "--only")
      f.only = value;
    else if (flag == "--threads")
      f.threads = positive(flag, value);
    else if (flag == "--repeat")
      f.repeat = positive(flag, value);
    else if (flag == "--batch")
      f.batch = positive(flag, value);
    else
      usage("unknown flag " + flag);
  }
  if (int(!f.cases.empty()) + int(!f.step.empty()) + int(f.peak) != 1)
    usage("give exactly one of --cases FILE, --step CONFIG and --peak");
  return f;
}

std::set<std::string> names(const std::string& list) {
  std::set<std::string> out;
  std::stringstream ss(list);
  for (std::string name; std::getline(ss, name, ',');)
    if (!name.empty()) out.insert(name);
  return out;
}

void run_cases(const Flags& f) {
  std::ifstream in(f.cases);
  if (!in) throw std::runtime_error(f.cases + ": cannot open the cases file");
  json cases;
  try {
    cases = json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(f.cases + ": not valid JSON (" + e.what() + ")");
  }
  if (!cases.is_array()) throw std::runtime_error(f.cases + ": expected a JSON list of cases");
  const std::set<std::string> only = names(f.only);
  json result = json::object();
  std::fprintf(stderr, "%d threads, float32, median of %d runs (wall ms; CPU ms of all threads in brackets)\n",
               num_threads(), f.repeat);
  for (const json& c : cases) {
    if (!only.empty() && !only.count(c.value("name", ""))) continue;
    bench::CaseResult r;
    try {
      r = bench::run_case(c, f.repeat);
    } catch (const std::exception& e) {
      throw std::runtime_error(f.cases + ": " + e.what());
    }
    std::fprintf(stderr, "%-16s forward %9.2f (%9.2f)", r.name.c_str(), r.forward.wall_ms, r.forward.cpu_ms);
    if (r.backward) std::fprintf(stderr, "   forward+backward %9.2f (%9.2f)", r.total.wall_ms, r.total.cpu_ms);
    std::fprintf(stderr, "\n");
    result[r.name] = r.total.wall_ms;
  }
  std::printf("%s\n", result.dump(1).c_str());
}

void run_step(const Flags& f) {
  const bench::StepResult r = bench::run_network_step(f.step, f.batch, f.repeat, f.forward_only);
  if (f.forward_only) {
    const json out = {{"config", f.step},
                      {"threads", num_threads()},
                      {"forward_one_crop_ms", r.forward_one_crop.wall_ms},
                      {"forward_one_crop_unfolded_ms", r.forward_one_crop_unfolded.wall_ms}};
    std::printf("%s\n", out.dump(1).c_str());
    return;
  }
  json stages = json::array();
  for (const StageTiming& s : r.stages)
    stages.push_back({{"stage", s.stage}, {"median_ms", s.median_ms}, {"p90_ms", s.p90_ms}});
  const json out = {{"config", f.step},
                    {"threads", num_threads()},
                    {"batch", r.batch},
                    {"train_step_ms", r.train_step.wall_ms},
                    {"train_step_cpu_ms", r.train_step.cpu_ms},
                    {"infer_ms_per_object", r.forward_one_crop.wall_ms + r.pose.wall_ms},
                    {"forward_one_crop_ms", r.forward_one_crop.wall_ms},
                    {"forward_one_crop_unfolded_ms", r.forward_one_crop_unfolded.wall_ms},
                    {"pose_ms", r.pose.wall_ms},
                    {"stages", stages}};
  std::printf("%s\n", out.dump(1).c_str());
}

void run_peak() {
  const bench::Peak p = bench::measure_fma_peak();
  const json out = {{"threads", p.threads},
                    {"vector_floats", p.vector_floats},
                    {"fp32_peak_gflops_per_thread", p.per_thread_gflops},
                    {"fp32_peak_gflops", p.total_gflops}};
  std::printf("%s\n", out.dump(1).c_str());
}

}  // namespace

int main(int argc, char** argv) {
  apply_program_settings(read_program_environment());  // RAG6D_THREADS, RAG6D_QUIET
  const Flags f = parse(argc, argv);
  if (f.threads > 0) set_num_threads(f.threads);
  try {
    if (!f.cases.empty())
      run_cases(f);
    else if (!f.step.empty())
      run_step(f);
    else
      run_peak();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "rag6d-bench: %s\n", e.what());
    return 1;
  }
  return 0;
}
