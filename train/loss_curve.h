#pragma once
// A loss-curve picture of a training run (OpenCV drawing): the training losses against the step,
// on a log scale, with the validation loss when there is one.
#include <string>
#include <vector>

namespace rag6d {

struct LossSeries {
  std::string name;
  std::vector<std::pair<double, double>> points;  // (step, loss)
};

// Writes a PNG atomically; series with no positive loss are skipped.
void write_loss_curve(const std::string& path, const std::vector<LossSeries>& series);

}  // namespace rag6d
