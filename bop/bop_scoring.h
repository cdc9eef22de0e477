#pragma once
// BOP19 scoring of pre-computed pose errors (bop_toolkit_lib/pose_matching.py, score.py and
// eval_calc_scores.py): which ground-truth instances count, the greedy matching, and the means.
#include <map>
#include <utility>
#include <vector>

#include "bop/bop_scene.h"

namespace rag6d::bop {

// One pose estimate with its errors w.r.t. the GT instances of the same object in the image.
struct ScoredEstimate {
  double score = 0;
  // (gt_id, errors): one error per VSD tau, or a single error for MSSD / MSPD; already normalised.
  std::vector<std::pair<int, std::vector<double>>> errors;
};

// The GT instances that count as targets of an image (the toolkit's visib_gt_min = -1 rule used by
// BOP19): for each target object the inst_count most visible instances (by visib_fract; ties keep
// annotation order). Everything else, including all instances of non-target objects, is invalid.
std::vector<bool> valid_gt_instances(const std::vector<GtPose>& gts, const std::vector<GtInfo>& infos,
                                     const std::map<int, int>& inst_count_by_obj);

// Greedy matching of one object's estimates in one image: in descending score order (stable for
// equal scores), each estimate takes, among the valid GT instances not matched yet, the one with
// the smallest error strictly below `threshold` (error element `index`). Returns the number of
// matched GT instances (the true positives).
int count_true_positives(const std::vector<ScoredEstimate>& estimates, const std::vector<bool>& gt_valid, size_t index,
                         double threshold);

// np.mean of a float64 array, with NumPy's summation order (the first element, plus the pairwise
// sum of the rest in blocks of 8), so averages reproduce the toolkit's digits.
double numpy_mean(const std::vector<double>& values);

}  // namespace rag6d::bop
