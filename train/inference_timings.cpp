#include "train/inference_timings.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>

namespace rag6d {

double quantile(std::vector<double> values, double q) {
  if (values.empty()) return 0;
  std::sort(values.begin(), values.end());
  const double position = q * double(values.size() - 1);
  const size_t below = size_t(std::floor(position));
  const size_t above = std::min(below + 1, values.size() - 1);
  return values[below] + (position - double(below)) * (values[above] - values[below]);
}

std::vector<StageTiming> summarize_timings(const std::vector<ObjectTimings>& objects, bool depth) {
  using Field = std::function<double(const ObjectTimings&)>;
  std::vector<std::pair<std::string, Field>> stages = {
      {"image load", [](const ObjectTimings& t) { return t.load_ms; }},
      {"crop", [](const ObjectTimings& t) { return t.crop_ms; }},
      {"network forward", [](const ObjectTimings& t) { return t.forward_ms; }},
      {"correspondence distribution", [](const ObjectTimings& t) { return t.pose.distribution_ms; }},
      {"hypothesis sampling", [](const ObjectTimings& t) { return t.pose.sampling_ms; }},
      {"P3P", [](const ObjectTimings& t) { return t.pose.p3p_ms; }},
      {"scoring", [](const ObjectTimings& t) { return t.pose.scoring_ms; }},
      {"refinement", [](const ObjectTimings& t) { return t.pose.refinement_ms; }}};
  if (depth) stages.push_back({"depth step / ICP", [](const ObjectTimings& t) { return t.depth_ms; }});
  stages.push_back({"per object", [](const ObjectTimings& t) { return t.total_ms; }});
  std::vector<StageTiming> summary;
  for (const auto& [name, field] : stages) {
    std::vector<double> values;
    for (const ObjectTimings& t : objects) values.push_back(field(t));
    summary.push_back({name, quantile(values, 0.5), quantile(values, 0.9)});
  }
  return summary;
}

std::string timings_path(const std::string& results_csv) {
  const std::filesystem::path p(results_csv);
  return (p.parent_path() / (p.stem().string() + "_timings.json")).string();
}

std::string timings_json(const std::vector<StageTiming>& stages, const TimedRun& run) {
  nlohmann::ordered_json j;
  j["config"] = run.config;
  j["checkpoint"] = run.checkpoint;
  j["threads"] = run.threads;
  j["objects"] = run.objects;
  j["stages"] = nlohmann::ordered_json::array();
  for (const StageTiming& s : stages)
    j["stages"].push_back({{"stage", s.stage}, {"median_ms", s.median_ms}, {"p90_ms", s.p90_ms}});
  return j.dump(2) + "\n";
}

}  // namespace rag6d
