#pragma once
// Checks that a BOP split is complete and consistent, as a reader of it needs: every scene's
// scene_camera.json, scene_gt.json and scene_gt_info.json parse and list the same images with as
// many info entries as GT instances, and every listed image has its rgb and (when the scene has
// those folders) depth, mask and mask_visib files, which decode to the rgb image's size.
// `rag6d check` runs it; it is how an interrupted `rag6d synth` is shown to leave a valid dataset.
#include <string>
#include <vector>

#include "bop/bop_dataset.h"

namespace rag6d::bop {

struct SplitCheck {
  int scenes = 0, images = 0, instances = 0;
  std::vector<std::string> problems;  // one line each, naming the file; empty when the split is valid
};

SplitCheck check_split(const BopDataset& dataset, const std::string& split);

}  // namespace rag6d::bop
