// rag6d report: one self-contained HTML page about a run and its scores (train/run_report.h).
#include <cstdio>

#include "apps/commands.h"
#include "core/atomic_file.h"
#include "train/run_report.h"

namespace rag6d::cli {

namespace {

int run_report(const Args& args) {
  ReportInputs in;
  in.config = args.get("config");
  in.results = args.get("results");
  in.scores = args.get("scores");
  in.timings = args.get("timings");
  in.gallery = args.get_int("gallery");
  if (in.gallery < 1 || in.gallery > 50) throw UsageError("--gallery must be in 1..50");
  const std::string out = args.get("out");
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
    "The run is the config's train.out folder (rag6d train); with --results and --scores (rag6d infer,\n"
    "rag6d eval) the page adds the scores per object, recall against the VSD, MSSD and MSPD thresholds\n"
    "and the instances with the lowest and highest error. Images are inline: the file stands alone.",
    {{"config", "CFG", "run config (JSON) of the run", "", true},
     {"results", "FILE.csv", "BOP results CSV of the run's network (rag6d infer)", ""},
     {"scores", "FILE.json", "scores of those results (rag6d eval --out)", ""},
     {"timings", "FILE.json", "optional JSON object of stage -> seconds to list (rag6d demo writes one)", ""},
     {"gallery", "N", "instances shown with the lowest and with the highest error", "4"},
     {"out", "FILE.html", "the page to write", "", true}},
    run_report};

}  // namespace rag6d::cli
