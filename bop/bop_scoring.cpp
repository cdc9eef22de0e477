#include "bop/bop_scoring.h"

#include <algorithm>
#include <numeric>
#include <stdexcept>

namespace rag6d::bop {

std::vector<bool> valid_gt_instances(const std::vector<GtPose>& gts, const std::vector<GtInfo>& infos,
                                     const std::map<int, int>& inst_count_by_obj) {
  if (gts.size() != infos.size())
    throw std::runtime_error("scene_gt and scene_gt_info disagree on the number of instances (" +
                             std::to_string(gts.size()) + " vs " + std::to_string(infos.size()) + ")");
  std::vector<size_t> order(gts.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return infos[a].visib_fract > infos[b].visib_fract; });
  std::map<int, int> to_add = inst_count_by_obj;
  std::vector<bool> valid(gts.size(), false);
  for (size_t gt_id : order) {
    auto it = to_add.find(gts[gt_id].obj_id);
    if (it != to_add.end() && it->second > 0) {
      valid[gt_id] = true;
      --it->second;
    }
  }
  return valid;
}

int count_true_positives(const std::vector<ScoredEstimate>& estimates, const std::vector<bool>& gt_valid, size_t index,
                         double threshold) {
  std::vector<size_t> order(estimates.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return estimates[a].score > estimates[b].score; });
  std::vector<bool> matched(gt_valid.size(), false);
  int true_positives = 0;
  for (size_t e : order) {
    int best_gt = -1;
    double best_error = threshold;
    for (const auto& [gt_id, errors] : estimates[e].errors) {
      if (!gt_valid.at(gt_id) || matched[gt_id]) continue;
      if (errors.at(index) < best_error) {
        best_gt = gt_id;
        best_error = errors[index];
      }
    }
    if (best_gt >= 0) {
      matched[best_gt] = true;
      ++true_positives;
    }
  }
  return true_positives;
}

namespace {

// NumPy's pairwise summation (numpy/core/src/umath/loops_utils.h), block size 128, unrolled by 8.
double pairwise_sum(const double* a, size_t n) {
  if (n < 8) {
    double s = 0.0;
    for (size_t i = 0; i < n; ++i) s += a[i];
    return s;
  }
  if (n <= 128) {
    double r[8];
    for (int k = 0; k < 8; ++k) r[k] = a[k];
    size_t i = 8;
    for (; i < n - (n % 8); i += 8)
      for (int k = 0; k < 8; ++k) r[k] += a[i + k];
    double s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
    for (; i < n; ++i) s += a[i];
    return s;
  }
  size_t half = n / 2;
  half -= half % 8;
  return pairwise_sum(a, half) + pairwise_sum(a + half, n - half);
}

}  // namespace

double numpy_mean(const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("numpy_mean: no values");
  // A reduction starts from the first element and adds the pairwise sum of the others.
  const double sum = values[0] + pairwise_sum(values.data() + 1, values.size() - 1);
  return sum / static_cast<double>(values.size());
}

}  // namespace rag6d::bop
