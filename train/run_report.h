#pragma once
// `rag6d report`: one self-contained HTML page about a run, every image inline (data: URIs), for a
// person to open in a browser. Sections: the run config; the loss curves (train/loss_curve.h) and
// the training data; given the results of `rag6d infer` and their scores from `rag6d eval`, the
// scores per object, the recall against the error thresholds of VSD, MSSD and MSPD, a gallery of
// the instances with the lowest and the highest MSSD (estimate green, ground truth blue); timings.
#include <string>

namespace rag6d {

struct ReportInputs {
  std::string config;   // run config (JSON): train.out is the run folder, dataset.root the test data
  std::string results;  // BOP results CSV (rag6d infer); empty: a training-only report
  std::string scores;   // scores JSON (rag6d eval) of those results; required with results
  std::string timings;  // optional JSON object {"stage": seconds} (rag6d demo writes one)
  int gallery = 4;      // instances shown at each end of the error ranking
};

// What `rag6d report RUN_OR_RESULTS` reports on: a run folder (its config.json, which rag6d train
// writes with absolute paths) or a results CSV of rag6d infer (the run config its _timings.json
// names); the scores are still to be given. Throws one error naming the path when it is neither.
ReportInputs report_inputs(const std::string& run_or_results);

// The page. A missing or incomplete input (no training logged, no checkpoint, results without
// scores, scores of other results) throws one std::runtime_error naming every problem.
std::string report_html(const ReportInputs& inputs);

}  // namespace rag6d
