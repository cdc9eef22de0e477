// rag6d gt-info: recomputes scene_gt_info.json (and optionally the masks) of a BOP split.
#include <cstdio>

#include "apps/commands.h"
#include "bop/gt_info.h"
#include "bop/split_gt_info.h"

namespace rag6d::cli {

namespace {

int run_gt_info(const Args& args) {
  const double delta = args.get_double("delta");
  if (!(delta >= 0)) throw UsageError("--delta must be a non-negative number of millimetres");
  const bop::BopDataset dataset(args.get("dataset"));
  const SplitGtInfoReport r = compute_split_gt_info(dataset, args.get("split"), delta, args.flag("masks"));
  std::printf("%s/%s: GT info of %d instances in %d images of %d scenes%s\n", dataset.root().c_str(),
              args.get("split").c_str(), r.instances, r.images, r.scenes, args.flag("masks") ? ", with masks" : "");
  return 0;
}

}  // namespace

const Command cmd_gt_info{
    "gt-info",
    "Recompute scene_gt_info.json (and the masks) of a BOP split from its depth images.\n"
    "bbox_obj, bbox_visib, px_count_* and visib_fract of every GT instance, as the BOP toolkit's\n"
    "calc_gt_info.py; --masks also writes mask/ and mask_visib/ (calc_gt_masks.py).",
    {{"dataset", "DIR", "BOP dataset folder (with models/)", "", true},
     {"split", "NAME", "split folder, e.g. test or train_pbr", "", true},
     {"delta", "MM", "visibility tolerance: 15 for sensor depth (BOP), 5 for synthetic depth", "15"},
     {"masks", "", "also write mask/ and mask_visib/", ""}},
    run_gt_info};

}  // namespace rag6d::cli
