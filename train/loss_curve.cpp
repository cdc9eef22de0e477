#include "train/loss_curve.h"

#include <cmath>
#include <cstdio>
#include <fstream>

#include <nlohmann/json.hpp>

#include "bop/bop_images.h"

namespace rag6d {

std::vector<PlotPanel> loss_panels(const std::string& log_path, const TrainConfig& train) {
  const bool bce = train.mask_loss == "bce";
  PlotPanel infonce, mask, retrieval, total;
  infonce.title = "InfoNCE (nats)";
  infonce.reference = std::log(1.0 + train.n_neg);
  infonce.reference_name = "chance: ln(1 + n_neg)";
  mask.title = bce ? "mask loss: BCE (nats)" : "mask loss: L1 (mean |p - mask|)";
  retrieval.title = "retrieval: cross-entropy over the KB points (nats)";
  char total_title[96];
  if (train.retrieval_weight > 0)
    std::snprintf(total_title, sizeof total_title, "total: InfoNCE + %g x mask + %g x retrieval", train.mask_weight,
                  train.retrieval_weight);
  else
    std::snprintf(total_title, sizeof total_title, "total: InfoNCE + %g x mask", train.mask_weight);
  total.title = total_title;
  for (PlotPanel* p : {&infonce, &mask, &retrieval, &total}) {
    p->x_label = "training step";
    p->series = {{"train", {}, false}};
  }
  total.series.push_back({"validation", {}, true});
  std::ifstream in(log_path);
  std::string line;
  while (std::getline(in, line)) {
    try {
      const nlohmann::json j = nlohmann::json::parse(line);
      const double x = j.at("step").get<double>();
      if (j.contains("infonce")) infonce.series[0].points.emplace_back(x, j["infonce"].get<double>());
      if (j.contains("mask")) mask.series[0].points.emplace_back(x, j["mask"].get<double>());
      if (j.contains("retrieval")) retrieval.series[0].points.emplace_back(x, j["retrieval"].get<double>());
      if (j.contains("loss")) total.series[0].points.emplace_back(x, j["loss"].get<double>());
      if (j.contains("validation_loss")) total.series[1].points.emplace_back(x, j["validation_loss"].get<double>());
    } catch (const std::exception&) {
    }
  }
  if (total.series[1].points.empty()) total.series.pop_back();
  if (train.retrieval_weight > 0) return {infonce, mask, retrieval, total};
  return {infonce, mask, total};
}

void write_loss_curve(const std::string& path, const std::vector<PlotPanel>& panels) {
  bop::write_rgb(path, draw_panels(panels));
}

}  // namespace rag6d
