#pragma once
// GT info for an existing BOP split (what the toolkit's calc_gt_info.py and calc_gt_masks.py do):
// per image, every GT instance is rendered alone and compared with the image's depth.
#include <string>

#include "bop/bop_dataset.h"

namespace rag6d {

struct SplitGtInfoReport {
  int scenes = 0, images = 0, instances = 0;
};

// Rewrites scene_gt_info.json of every scene of the split (atomically) and, with `write_masks`, the
// mask/ and mask_visib/ images. Needs the depth images and the models in models/. `delta_mm`: the
// visibility tolerance (kVisibilityDeltaReal for sensor depth).
SplitGtInfoReport compute_split_gt_info(const bop::BopDataset& dataset, const std::string& split, double delta_mm,
                                        bool write_masks);

}  // namespace rag6d
