#pragma once
// The scores of `rag6d eval` as a library call (the CLI and the Python module share it): the BOP19
// evaluation of a split, leaving out VSD with its reason when the split has no depth images, and
// the scores JSON (the toolkit's scores_bop19.json keys, plus recalls, instance counts and the
// errors skipped).
#include <map>
#include <string>

#include <nlohmann/json.hpp>

#include "bop/evaluation.h"

namespace rag6d::bop {

struct Bop19Scores {
  EvaluationReport report;
  std::map<std::string, std::string> skipped;  // error name ("vsd") -> why it was not computed
};

// Throws when VSD was the only error asked for and it had to be skipped.
Bop19Scores evaluate_split(const BopDataset& dataset, const std::string& split, const EvaluationData& data,
                           EvaluationSettings settings);

nlohmann::ordered_json scores_json(const Bop19Scores& scores);

}  // namespace rag6d::bop
