// rag6d report: one self-contained HTML page about a run and its scores (train/run_report.h).
#include <cstdio>
#include <filesystem>
#include <utility>

#include "apps/commands.h"
#include "core/atomic_file.h"
#include "train/run_report.h"

namespace rag6d::cli {

namespace {

int run_report(const Args& args) {
  const std::string target = args.positional();
  if (target.empty() && !args.has("config"))
    throw UsageError("give the run folder or the results CSV (rag6d report RUN_OR_RESULTS), or --config CFG");
  ReportInputs in = target.empty() ? ReportInputs{} : report_inputs(target);
  for (auto [name, field] : {std::pair{"config", &in.config}, {"results", &in.results}, {"scores", &in.scores},
                             {"timings", &in.timings}})
    if (args.has(name)) *field = args.get(name);
  in.gallery = args.get_int("gallery");
  if (in.gallery < 1 || in.gallery > 50) throw UsageError("--gallery must be in 1..50");
  // Default: inside the run folder, or beside the results.
  const std::filesystem::path t(target);
  if (!args.has("out") && target.empty()) throw UsageError("give --out FILE.html");
  const std::string out = args.has("out")               ? args.get("out")
                          : std::filesystem::is_directory(t) ? (t / "report.html").string()
                                                             : (t.parent_path() / (t.stem().string() + "_report.html")).string();
  check_output_file(out);
  const std::string html = report_html(in);
  write_text_atomically(out, html);
  std::printf("wrote %s (%.0f kB, images inline): open it in a browser\n", out.c_str(), html.size() / 1024.0);
  return 0;
}

}  // namespace

const Command cmd_report{
    "report",
    "Write one self-contained HTML page about a run: config, loss curves, scores, overlays, timings.\n"
    "RUN_OR_RESULTS is a run folder (train.out of rag6d train) or a results CSV of rag6d infer, whose\n"
    "run it finds; with results and --scores (rag6d eval --out) the page adds the scores per object,\n"
    "recall against the VSD, MSSD and MSPD thresholds and the instances with the lowest and highest\n"
    "error. Images are inline: the file stands alone.",
    {{"config", "CFG", "run config (JSON) of the run, instead of (or overriding) the one RUN_OR_RESULTS names", ""},
     {"results", "FILE.csv", "BOP results CSV of the run's network (rag6d infer)", ""},
     {"scores", "FILE.json", "scores of those results (rag6d eval --out)", ""},
     {"timings", "FILE.json", "optional JSON object of stage -> seconds to list (rag6d demo writes one)", ""},
     {"gallery", "N", "instances shown with the lowest and with the highest error", "4"},
     {"out", "FILE.html", "the page to write (default: RUN/report.html, or CSV's name + _report.html)", ""}},
    run_report,
    "RUN_OR_RESULTS"};

}  // namespace rag6d::cli
