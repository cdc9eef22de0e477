// rag6d check: whether a BOP split is complete and consistent (bop/bop_split_check.h).
#include <cstdio>

#include "apps/commands.h"
#include "bop/bop_split_check.h"

namespace rag6d::cli {

namespace {

constexpr size_t kProblemsShown = 20;

int run_check(const Args& args) {
  const bop::BopDataset dataset(args.get("dataset"));
  const std::string split = args.get("split");
  const bop::SplitCheck check = bop::check_split(dataset, split);
  for (size_t i = 0; i < check.problems.size() && i < kProblemsShown; ++i)
    std::printf("%s\n", check.problems[i].c_str());
  if (check.problems.size() > kProblemsShown) std::printf("... and %zu more\n", check.problems.size() - kProblemsShown);
  if (!check.problems.empty())
    throw std::runtime_error(dataset.split_dir(split) + ": " + std::to_string(check.problems.size()) + " problems in " +
                             std::to_string(check.scenes) + " scenes");
  std::printf("%s: valid, %d scenes, %d images, %d GT instances\n", dataset.split_dir(split).c_str(), check.scenes,
              check.images, check.instances);
  return 0;
}

}  // namespace

const Command cmd_check{
    "check",
    "Check that a BOP split is complete: annotations parse and agree, every image has its files.\n"
    "Every scene's scene_camera.json, scene_gt.json and scene_gt_info.json list the same images,\n"
    "and each image has rgb/, depth/, mask/ and mask_visib/ files (the folders the scene has)\n"
    "that decode to one image size. Exits non-zero, listing the problems, otherwise.",
    {{"dataset", "DIR", "BOP dataset folder", "", true}, {"split", "NAME", "split folder", "train"}},
    run_check};

}  // namespace rag6d::cli
