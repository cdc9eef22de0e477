// rag6d infer: BOP results CSV for a split's test targets (train/inference.h).
#include <cstdio>

#include "apps/commands.h"
#include "core/log.h"
#include "models/encoders.h"
#include "train/inference.h"

namespace rag6d::cli {

namespace {

int run_infer(const Args& args) {
  const LoadedConfig config = load_run_config(args.get("config"));
  // The checkpoint holds the trained trunk and global encoder: only a random frozen ViT is worth a warning.
  warn_once(random_encoders_warning(config.config.model, true));
  InferenceOptions o;
  o.checkpoint = args.get("checkpoint");
  o.split = args.get("split");
  o.detections = args.get("detections");
  o.targets = args.get("targets");
  o.out = args.get("out");
  o.max_images = args.get_int("max-images");
  o.overlays = args.get_int("overlays");
  if (o.overlays < 0) throw UsageError("--overlays must not be negative");
  if (o.max_images < 0) throw UsageError("--max-images must not be negative");
  const InferenceReport r = run_inference(config, o);
  std::printf("%d images, %d target instances, %d poses found (%s boxes) in %.1f s; wrote %s\n", r.images, r.instances,
              r.found, r.gt_boxes ? "ground-truth" : "detection", r.seconds, o.out.c_str());
  if (!r.overlay_files.empty())
    std::printf("pose overlays (estimates green, GT blue): %s ... (%zu images)\n", r.overlay_files.front().c_str(),
                r.overlay_files.size());
  for (const auto& [reason, count] : r.not_found)
    std::printf("  no pose for %d instances: %s\n", count, reason.c_str());
  for (const auto& [reason, count] : r.depth_skipped)
    std::printf("  depth step skipped for %d poses: %s\n", count, reason.c_str());
  // The stages, then the whole per object as the last line.
  std::printf("timings per object (%s):\n", r.timings_file.c_str());
  for (size_t i = 0; i + 1 < r.stage_timings.size(); ++i)
    std::printf("  %-28s median %7.1f ms, p90 %7.1f ms\n", r.stage_timings[i].stage.c_str(),
                r.stage_timings[i].median_ms, r.stage_timings[i].p90_ms);
  const StageTiming& total = r.stage_timings.back();
  std::printf("per object: median %.1f ms, p90 %.1f ms\n", total.median_ms, total.p90_ms);
  return 0;
}

}  // namespace

const Command cmd_infer{"infer",
                        "Estimate the poses of a split's test targets and write a BOP results CSV.\n"
                        "Without --detections the crops come from the ground-truth boxes (bbox_visib).",
                        {{"config", "CFG", "run config (JSON)", "", true},
                         {"checkpoint", "CKPT", "trained checkpoint (rag6d train)", "", true},
                         {"split", "NAME", "dataset split", "test"},
                         {"detections", "FILE", "BOP-22/23 detections JSON (default: GT boxes)", ""},
                         {"targets", "FILE", "targets JSON (default: DATASET/test_targets_bop19.json)", ""},
                         {"out", "FILE.csv", "results CSV to write", "", true},
                         {"max-images", "N", "stop after N target images (0: all)", "0"},
                         {"overlays", "N", "write pose overlays of the first N images next to the CSV", "0"}},
                        run_infer};

}  // namespace rag6d::cli
