#include "bop/bop19_scores.h"

#include <algorithm>
#include <stdexcept>

namespace rag6d::bop {

Bop19Scores evaluate_split(const BopDataset& dataset, const std::string& split, const EvaluationData& data,
                           EvaluationSettings settings) {
  Bop19Scores scores;
  const auto vsd = std::find(settings.errors.begin(), settings.errors.end(), PoseErrorType::vsd);
  if (vsd != settings.errors.end()) {
    const std::string reason = vsd_unavailable_reason(dataset, split, data);
    if (!reason.empty()) {
      scores.skipped["vsd"] = reason;
      settings.errors.erase(vsd);
    }
  }
  if (settings.errors.empty())
    throw std::runtime_error("nothing to evaluate: VSD was the only error requested and it was skipped");
  scores.report = evaluate_bop19(data, settings);
  return scores;
}

nlohmann::ordered_json scores_json(const Bop19Scores& scores) {
  const EvaluationReport& report = scores.report;
  nlohmann::ordered_json j;
  if (report.average_recall) j["bop19_average_recall"] = *report.average_recall;
  for (const ErrorRecalls& e : report.errors) j["bop19_average_recall_" + error_name(e.type)] = e.average_recall;
  j["bop19_average_time_per_image"] = report.average_time_per_image;
  for (const ErrorRecalls& e : report.errors) {
    nlohmann::ordered_json per_object;
    for (const auto& [obj_id, ar] : e.object_average_recall) per_object[std::to_string(obj_id)] = ar;
    j["object_average_recall_" + error_name(e.type)] = per_object;
    j["recalls_" + error_name(e.type)] = e.recalls;
  }
  nlohmann::ordered_json instances;
  for (const auto& [obj_id, n] : report.object_instances) instances[std::to_string(obj_id)] = n;
  j["object_instances"] = instances;
  j["instances"] = report.instances;
  j["estimates"] = report.estimates;
  j["estimates_evaluated"] = report.estimates_evaluated;
  for (const auto& [name, reason] : scores.skipped) j["skipped_" + name] = reason;
  return j;
}

}  // namespace rag6d::bop
