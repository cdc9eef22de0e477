#pragma once
// The loss curves of a training run's log.jsonl (train/trainer.h), one panel per loss: InfoNCE
// (with the chance level), the mask loss, and their weighted total with the validation loss.
// `rag6d train` writes them to loss_curve.png at every checkpoint; `rag6d report` shows them.
#include <string>
#include <vector>

#include "train/plot.h"
#include "train/run_config.h"

namespace rag6d {

// Lines that do not parse (a torn last line of a killed run) are skipped.
std::vector<PlotPanel> loss_panels(const std::string& log_path, const TrainConfig& train);

// Writes draw_panels(panels) as a PNG, atomically.
void write_loss_curve(const std::string& path, const std::vector<PlotPanel>& panels);

}  // namespace rag6d
