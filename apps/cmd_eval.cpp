// rag6d eval: BOP19 scores of a results CSV on a BOP dataset split (see bop/evaluation.h).
#include <algorithm>
#include <cctype>
#include <chrono>
#include <cstdio>
#include <iostream>

#include <nlohmann/json.hpp>

#include "apps/commands.h"
#include "bop/bop19_scores.h"
#include "bop/json_file.h"
#include "core/atomic_file.h"

namespace rag6d::cli {

namespace {

using namespace rag6d::bop;

void print_table(const EvaluationReport& report) {
  std::printf("%8s %10s", "obj_id", "instances");
  for (const ErrorRecalls& e : report.errors) {
    std::string name = "AR_" + error_name(e.type);
    std::transform(name.begin(), name.end(), name.begin(), ::toupper);
    std::printf(" %9s", name.c_str());
  }
  std::printf("\n");
  for (const auto& [obj_id, n] : report.object_instances) {
    std::printf("%8d %10d", obj_id, n);
    for (const ErrorRecalls& e : report.errors) std::printf(" %9.4f", e.object_average_recall.at(obj_id));
    std::printf("\n");
  }
  std::printf("%8s %10d", "all", report.instances);
  for (const ErrorRecalls& e : report.errors) std::printf(" %9.4f", e.average_recall);
  std::printf("\n");
  if (report.average_recall)
    std::printf("AR (BOP19) = %.4f\n", *report.average_recall);
  else
    std::printf("AR (BOP19): not computed (needs vsd, mssd and mspd)\n");
}

// The toolkit derives method, dataset and split from the file name; we only point out a mismatch.
void describe_results_name(const std::string& path, const std::string& split) {
  try {
    const ResultsName name = parse_results_filename(path);
    std::cout << "method " << name.method << ", dataset " << name.dataset << ", split " << name.split << "\n";
    if (name.split != split)
      std::cout << "warning: the results file name says split '" << name.split << "', evaluating split '" << split
                << "'\n";
  } catch (const std::runtime_error& e) {
    std::cout << "warning: " << e.what() << "\n";
  }
}

int run_eval(const Args& args) {
  const auto start = std::chrono::steady_clock::now();
  const BopDataset dataset(args.get("dataset"));
  const std::string split = args.get("split");
  check_output_file(args.get("out"));
  EvaluationSettings settings;
  try {
    settings.errors = parse_error_types(args.get("errors"));
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--errors: ") + e.what());
  }

  const EvaluationData data =
      load_evaluation_data(dataset, split, args.get("results"), args.get("targets"), settings.errors);
  const Bop19Scores scores = evaluate_split(dataset, split, data, settings);
  if (scores.skipped.count("vsd"))
    std::cout << "VSD skipped: " << scores.skipped.at("vsd") << "; AR_VSD and the overall AR are not computed\n";
  const EvaluationReport& report = scores.report;
  describe_results_name(args.get("results"), split);
  std::cout << report.estimates << " estimates, " << report.estimates_evaluated << " evaluated against "
            << report.instances << " target instances in " << report.images << " images\n";
  print_table(report);
  write_text_file_atomic(args.get("out"), scores_json(scores).dump(2) + "\n");
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("wrote %s (%.2f s)\n", args.get("out").c_str(), seconds);
  return 0;
}

}  // namespace

extern const Command cmd_eval{
    "eval",
    "BOP19 evaluation of a results CSV: AR_VSD, AR_MSSD, AR_MSPD and AR as the BOP toolkit computes them",
    {
        {"dataset", "DIR", "BOP dataset folder (models_eval/ or models/, camera.json, the split)", "", true},
        {"split", "NAME", "split folder", "test"},
        {"results", "FILE", "results CSV (scene_id,im_id,obj_id,score,R,t,time)", "", true},
        {"targets", "FILE", "targets JSON [default: DIR/test_targets_bop19.json]", ""},
        {"errors", "LIST", "pose errors to compute, comma-separated", "vsd,mssd,mspd"},
        {"out", "FILE", "scores JSON to write (the toolkit's scores_bop19.json keys, plus recalls)", "", true},
    },
    run_eval,
};

}  // namespace rag6d::cli
