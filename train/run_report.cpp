#include "train/run_report.h"

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "bop/bop_images.h"
#include "bop/evaluation.h"
#include "core/base64.h"
#include "core/strict_json.h"
#include "pose/pose_error.h"
#include "pose/symmetry.h"
#include "render/mesh.h"
#include "render/pose_overlay.h"
#include "render/renderer.h"
#include "train/inference_timings.h"
#include "train/loss_curve.h"
#include "train/trainer.h"

namespace rag6d {

namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '&')
      out += "&amp;";
    else if (c == '<')
      out += "&lt;";
    else if (c == '>')
      out += "&gt;";
    else if (c == '"')
      out += "&quot;";
    else
      out += c;
  }
  return out;
}

std::string format(const char* pattern, double value) {
  char text[64];
  std::snprintf(text, sizeof text, pattern, value);
  return text;
}

// An <img> with the picture inline: PNG for plots (sharp lines), JPEG for photographs.
std::string inline_image(const cv::Mat& bgr, const std::string& alt, bool photo) {
  std::vector<unsigned char> bytes;
  const std::vector<int> params = photo ? std::vector<int>{cv::IMWRITE_JPEG_QUALITY, 90} : std::vector<int>{};
  if (!cv::imencode(photo ? ".jpg" : ".png", bgr, bytes, params))
    throw std::runtime_error("could not encode the image '" + alt + "'");
  return "<img alt=\"" + escape(alt) + "\" src=\"data:image/" + (photo ? "jpeg" : "png") + ";base64," +
         base64_encode(bytes) + "\">";
}

// What log.jsonl says about the run as a whole. A resumed run restarts the clock of its log lines:
// the training time is the sum of each segment's last time.
struct TrainingSummary {
  int64_t steps = 0;  // the last logged step + 1 (the checkpoint may be a few steps further)
  double seconds = 0;
  int segments = 0;
  json data;  // the last data line: images, instances, skipped
  double infonce = NAN, mask = NAN, validation = NAN;  // last logged values
};

TrainingSummary summarise_log(const std::string& path) {
  TrainingSummary s;
  std::ifstream in(path);
  std::string line;
  double segment_seconds = -1;
  while (std::getline(in, line)) {
    json j;
    try {
      j = json::parse(line);
    } catch (const std::exception&) {
      continue;  // a torn last line of a killed run
    }
    if (j.contains("data")) s.data = j["data"];
    if (j.contains("validation_loss")) s.validation = j["validation_loss"].get<double>();
    if (!j.contains("loss")) continue;
    s.steps = std::max<int64_t>(s.steps, j.at("step").get<int64_t>() + 1);
    s.infonce = j.value("infonce", NAN);
    s.mask = j.value("mask", NAN);
    const double t = j.value("seconds", 0.0);
    if (t < segment_seconds || segment_seconds < 0) {
      s.seconds += std::max(0.0, segment_seconds);
      ++s.segments;
    }
    segment_seconds = t;
  }
  s.seconds += std::max(0.0, segment_seconds);
  return s;
}

bool has_logged_step(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  while (std::getline(in, line))
    if (line.find("\"loss\"") != std::string::npos) return true;
  return false;
}

// One estimate against the GT instance of its object in its image that it is closest to (MSSD).
struct InstanceError {
  bop::PoseEstimate estimate;
  bop::GtPose truth;
  std::array<int, 4> box{-1, -1, -1, -1};  // the GT instance's bbox_visib
  double mssd = 0;                         // fraction of the diameter
  double mspd = 0;                         // pixels at 640 px image width
};

std::vector<InstanceError> instance_errors(const bop::EvaluationData& d) {
  std::map<int, std::vector<Pose>> symmetries;
  for (const auto& [obj_id, info] : d.models_info) symmetries[obj_id] = symmetry_transformations(info.symmetries);
  std::vector<InstanceError> errors;
  for (const bop::PoseEstimate& e : d.estimates) {
    const auto gt_scene = d.scene_gts.find(e.scene_id);
    const auto cam_scene = d.scene_cameras.find(e.scene_id);
    if (gt_scene == d.scene_gts.end() || cam_scene == d.scene_cameras.end() || !gt_scene->second.count(e.im_id) ||
        !d.model_points.count(e.obj_id) || !d.models_info.count(e.obj_id))
      continue;
    const std::vector<bop::GtPose>& gts = gt_scene->second.at(e.im_id);
    InstanceError best;
    best.mssd = std::numeric_limits<double>::infinity();
    for (size_t g = 0; g < gts.size(); ++g) {
      if (gts[g].obj_id != e.obj_id) continue;
      const double diameter = d.models_info.at(e.obj_id).diameter;
      const double m = mssd(e.pose, gts[g].pose, d.model_points.at(e.obj_id), symmetries[e.obj_id]) / diameter;
      if (m >= best.mssd) continue;
      best = {e, gts[g], {-1, -1, -1, -1}, m, 0};
      best.mspd = (640.0 / d.image_width) * mspd(e.pose, gts[g].pose, cam_scene->second.at(e.im_id).K,
                                                 d.model_points.at(e.obj_id), symmetries[e.obj_id]);
      const auto info = d.scene_gt_infos.find(e.scene_id);
      if (info != d.scene_gt_infos.end() && info->second.count(e.im_id) && g < info->second.at(e.im_id).size())
        best.box = info->second.at(e.im_id)[g].bbox_visib;
    }
    if (std::isfinite(best.mssd)) errors.push_back(best);
  }
  std::sort(errors.begin(), errors.end(), [](const auto& a, const auto& b) { return a.mssd < b.mssd; });
  return errors;
}

// The instance at twice the image's resolution (so that the contours stay sharp), cropped around
// its GT box and scaled to a common height.
cv::Mat instance_view(const InstanceError& e, const cv::Mat& rgb, const Eigen::Matrix3d& K, Renderer& renderer,
                      MeshHandle mesh) {
  constexpr int kScale = 2, kHeight = 200;
  cv::Mat big;
  cv::resize(rgb, big, cv::Size(), kScale, kScale, cv::INTER_LINEAR);
  const Intrinsics k0 = Intrinsics::from_K(K, rgb.cols, rgb.rows);
  // pixel centres at integers: an edge (c + 0.5) scales with the image
  const Intrinsics k{k0.fx * kScale, k0.fy * kScale, (k0.cx + 0.5) * kScale - 0.5, (k0.cy + 0.5) * kScale - 0.5,
                     big.cols, big.rows};
  draw_estimates_over_truth(big, renderer, k, {{mesh, e.truth.pose, e.truth.obj_id}},
                            {{mesh, e.estimate.pose, e.estimate.obj_id}});
  cv::Rect2d box(0, 0, rgb.cols, rgb.rows);
  if (e.box[2] > 0 && e.box[3] > 0) {
    const double side = 1.6 * std::max(e.box[2], e.box[3]) + 16;
    box = {e.box[0] + e.box[2] / 2.0 - side / 2, e.box[1] + e.box[3] / 2.0 - side / 2, side, side};
  }
  const cv::Rect crop = cv::Rect(cv::Rect2d(box.x * kScale, box.y * kScale, box.width * kScale, box.height * kScale)) &
                        cv::Rect(0, 0, big.cols, big.rows);
  cv::Mat view;
  cv::resize(big(crop), view, cv::Size(std::max(1, crop.width * kHeight / std::max(1, crop.height)), kHeight), 0, 0,
             cv::INTER_AREA);
  return view;
}

std::string table(const std::vector<std::string>& header, const std::vector<std::vector<std::string>>& rows,
                  const std::string& id) {
  std::string s = "<table id=\"" + id + "\"><tr>";
  for (const auto& h : header) s += "<th>" + escape(h) + "</th>";
  s += "</tr>\n";
  for (const auto& row : rows) {
    s += "<tr>";
    for (const auto& cell : row) s += "<td>" + escape(cell) + "</td>";
    s += "</tr>\n";
  }
  return s + "</table>\n";
}

std::string section_training(const LoadedConfig& c, const TrainingSummary& t) {
  std::string s = "<h2 id=\"training\">Training</h2>\n";
  s += inline_image(draw_panels(loss_panels(run_log_path(c), c.config.train)),
                    "loss curves: InfoNCE, mask loss and total against the training step", false);
  s += "<p class=\"note\">Thin: the logged values (every " + std::to_string(c.config.train.log_every) +
       " steps); bold: their moving average. Validation: the total loss on " +
       std::to_string(c.config.train.validation_images) + " held-out training images at each checkpoint.</p>\n";
  std::vector<std::vector<std::string>> rows = {
      {"last logged step", std::to_string(t.steps - 1)},
      {"batch", std::to_string(c.config.train.batch)},
      {"training time", format("%.0f s", t.seconds) + (t.segments > 1 ? " in " + std::to_string(t.segments) +
                                                                            " segments (resumed)"
                                                                      : "")},
      {"last InfoNCE", format("%.4f", t.infonce)},
      {"last mask loss", format("%.4f", t.mask)}};
  if (std::isfinite(t.validation)) rows.push_back({"last validation loss", format("%.4f", t.validation)});
  if (t.data.is_object())
    rows.push_back({"training data", std::to_string(t.data.value("instances", 0)) + " instances in " +
                                         std::to_string(t.data.value("images", 0)) + " images of split " +
                                         t.data.value("split", std::string("?"))});
  return s + table({"", ""}, rows, "training-table");
}

std::string section_scores(const json& scores) {
  std::string s = "<h2 id=\"scores\">Scores (BOP19)</h2>\n";
  const auto value = [&](const std::string& key) {
    return scores.contains(key) ? format("%.4f", scores[key].get<double>()) : std::string("-");
  };
  s += "<p class=\"ar\">AR = " + value("bop19_average_recall") + " &nbsp; (AR_VSD " +
       value("bop19_average_recall_vsd") + ", AR_MSSD " + value("bop19_average_recall_mssd") + ", AR_MSPD " +
       value("bop19_average_recall_mspd") + ")</p>\n";
  std::vector<std::vector<std::string>> rows;
  const json instances = scores.value("object_instances", json::object());
  for (const auto& [obj, n] : instances.items()) {
    std::vector<std::string> row = {obj, std::to_string(n.get<int>())};
    double sum = 0;
    int count = 0;
    for (const char* e : {"vsd", "mssd", "mspd"}) {
      const json per_object = scores.value(std::string("object_average_recall_") + e, json::object());
      if (per_object.contains(obj)) {
        row.push_back(format("%.4f", per_object[obj].get<double>()));
        sum += per_object[obj].get<double>();
        ++count;
      } else {
        row.push_back("-");
      }
    }
    row.push_back(count == 3 ? format("%.4f", sum / 3) : "-");
    rows.push_back(row);
  }
  rows.push_back({"all", std::to_string(scores.value("instances", 0)), value("bop19_average_recall_vsd"),
                  value("bop19_average_recall_mssd"), value("bop19_average_recall_mspd"),
                  value("bop19_average_recall")});
  return s + table({"obj_id", "instances", "AR_VSD", "AR_MSSD", "AR_MSPD", "AR"}, rows, "scores-table");
}

std::string section_recall(const json& scores) {
  std::string s = "<h2 id=\"recall\">Recall against the error thresholds</h2>\n";
  const std::vector<double> fractions = bop::bop19_fractions(), pixels = bop::bop19_mspd_thresholds();
  // VSD's recalls are tau-major: the mean over the taus at each threshold.
  std::vector<double> vsd;
  if (scores.contains("recalls_vsd")) {
    const std::vector<double> r = scores["recalls_vsd"].get<std::vector<double>>();
    const size_t taus = r.size() / fractions.size();
    for (size_t th = 0; th < fractions.size() && taus > 0; ++th) {
      double sum = 0;
      for (size_t tau = 0; tau < taus; ++tau) sum += r[tau * fractions.size() + th];
      vsd.push_back(sum / taus);
    }
  }
  const auto recalls = [&](const char* key) {
    return scores.contains(key) ? scores[key].get<std::vector<double>>() : std::vector<double>{};
  };
  const std::vector<double> mssd = recalls("recalls_mssd"), mspd = recalls("recalls_mspd");
  const auto panel = [](const std::string& title, const std::string& x_label, const std::vector<double>& x,
                        const std::vector<double>& y, double x_scale) {
    PlotPanel p;
    p.title = title;
    p.x_label = x_label;
    p.series = {{"recall", {}, true}};
    for (size_t i = 0; i < x.size() && i < y.size(); ++i) p.series[0].points.emplace_back(x[i] * x_scale, y[i]);
    p.y_range = std::make_pair(0.0, 1.0);
    return p;
  };
  s += inline_image(draw_panels({panel("VSD recall (mean over tau)", "threshold (% of misalignment)", fractions, vsd,
                                       100),
                                 panel("MSSD recall", "threshold (% of the object diameter)", fractions, mssd, 100),
                                 panel("MSPD recall", "threshold (px at 640 px width)", pixels, mspd, 1)}),
                    "recall against the thresholds of VSD, MSSD and MSPD", false);
  std::vector<std::vector<std::string>> rows;
  for (size_t i = 0; i < fractions.size(); ++i) {
    const auto at = [&](const std::vector<double>& r) { return i < r.size() ? format("%.3f", r[i]) : "-"; };
    rows.push_back({format("%.2f", fractions[i]), at(vsd), at(mssd), format("%.0f px", pixels[i]), at(mspd)});
  }
  return s + table({"VSD / MSSD threshold", "VSD recall", "MSSD recall", "MSPD threshold", "MSPD recall"}, rows,
                   "recall-table");
}

std::string section_gallery(const LoadedConfig& c, const bop::BopDataset& dataset, const std::string& split,
                            const bop::EvaluationData& data, int count) {
  const std::vector<InstanceError> errors = instance_errors(data);
  std::string s = "<h2 id=\"gallery\">Pose overlays</h2>\n<p class=\"note\">Estimate green, ground truth blue; "
                  "instances ranked by MSSD (% of the object diameter), of " +
                  std::to_string(errors.size()) + " estimates matched to a GT instance.</p>\n";
  if (errors.empty()) return s + "<p>No estimate matches a ground-truth instance.</p>\n";
  Renderer renderer;
  std::map<int, MeshHandle> meshes;
  const std::string models = c.resolve(c.config.dataset.root) + "/" + c.config.dataset.models;
  auto figures = [&](const std::vector<InstanceError>& chosen, const std::string& id) {
    std::string f = "<div class=\"gallery\" id=\"" + id + "\">\n";
    for (const InstanceError& e : chosen) {
      if (!meshes.count(e.estimate.obj_id))
        meshes[e.estimate.obj_id] = renderer.upload(load_mesh(dataset.model_path(models, e.estimate.obj_id)));
      const cv::Mat rgb = bop::read_rgb(dataset.rgb_path(split, e.estimate.scene_id, e.estimate.im_id));
      const cv::Mat view = instance_view(e, rgb, data.scene_cameras.at(e.estimate.scene_id).at(e.estimate.im_id).K,
                                         renderer, meshes.at(e.estimate.obj_id));
      char caption[160];
      std::snprintf(caption, sizeof caption, "obj %d, scene %d image %d: MSSD %.1f%%, MSPD %.1f px",
                    e.estimate.obj_id, e.estimate.scene_id, e.estimate.im_id, 100 * e.mssd, e.mspd);
      f += "<figure>" + inline_image(view, caption, true) + "<figcaption>" + escape(caption) +
           "</figcaption></figure>\n";
    }
    return f + "</div>\n";
  };
  const size_t n = std::min<size_t>(count, (errors.size() + 1) / 2);
  s += "<h3>Lowest error</h3>\n" + figures({errors.begin(), errors.begin() + n}, "best");
  s += "<h3>Highest error</h3>\n" + figures({errors.end() - n, errors.end()}, "worst");
  return s;
}

std::string section_timings(const TrainingSummary& t, const bop::EvaluationData* data, const json& timings) {
  std::vector<std::vector<std::string>> rows;
  for (const auto& [stage, seconds] : timings.items())
    rows.push_back({stage, format("%.1f s", seconds.get<double>())});
  if (t.steps > 0 && t.seconds > 0)
    rows.push_back({"training speed", format("%.2f steps/s", t.steps / t.seconds) +
                                          (t.segments > 1 ? " (over every segment)" : "")});
  if (data) {
    std::map<std::pair<int, int>, double> per_image;
    for (const auto& e : data->estimates)
      if (e.time >= 0) per_image[{e.scene_id, e.im_id}] = e.time;
    double sum = 0;
    for (const auto& [image, seconds] : per_image) sum += seconds;
    if (!per_image.empty())
      rows.push_back({"inference per image", format("%.2f s", sum / per_image.size()) + " (" +
                                                 std::to_string(per_image.size()) + " images)"});
  }
  return "<h2 id=\"timings\">Timings</h2>\n" + table({"", ""}, rows, "timings-table");
}

const char* kStyle = R"(<style>
body { font-family: sans-serif; max-width: 1300px; margin: 1em auto; color: #222; }
table { border-collapse: collapse; margin: 0.5em 0 1em; }
th, td { border: 1px solid #ccc; padding: 3px 10px; text-align: right; }
th { background: #f0f0f0; }
td:first-child { text-align: left; }
pre { background: #f7f7f7; padding: 0.6em; max-height: 28em; overflow: auto; font-size: 85%; }
img { max-width: 100%; }
.gallery { display: flex; flex-wrap: wrap; gap: 10px; }
figure { margin: 0; } figcaption { font-size: 80%; max-width: 260px; }
.ar { font-size: 130%; } .note { color: #555; font-size: 90%; }
</style>
)";

// Counts the images that decoded (a broken data: URI has no natural width) into the page itself,
// so that a headless browser's DOM dump shows it.
const char* kImageCheck = R"(<script>
window.addEventListener('load', function () {
  var images = document.images, ok = 0;
  for (var i = 0; i < images.length; ++i) if (images[i].complete && images[i].naturalWidth > 0) ++ok;
  document.body.setAttribute('data-images', images.length);
  document.body.setAttribute('data-images-decoded', ok);
});
</script>
)";

}  // namespace

ReportInputs report_inputs(const std::string& run_or_results) {
  ReportInputs in;
  if (fs::is_directory(run_or_results)) {
    in.config = (fs::path(run_or_results) / "config.json").string();  // written by rag6d train
    if (!fs::exists(in.config))
      throw std::runtime_error(run_or_results + " is not a run folder: it has no config.json (rag6d train writes it)");
    const LoadedConfig c = load_run_config(in.config);
    const std::string named_run = c.resolve(c.config.train.out);
    if (!fs::exists(named_run) || !fs::equivalent(named_run, run_or_results))
      throw std::runtime_error(in.config + " does not name this folder as its train.out (written by an older rag6d, "
                               "with relative paths, or moved): give the run config, rag6d report --config CFG");
  } else if (fs::path(run_or_results).extension() == ".csv") {
    const std::string timings = timings_path(run_or_results);
    if (!fs::exists(run_or_results)) throw std::runtime_error("no results file " + run_or_results);
    if (!fs::exists(timings))
      throw std::runtime_error("no " + timings + " beside " + run_or_results +
                               " (rag6d infer writes it, naming the run config): give --config CFG");
    const json t = read_json_file(timings);
    if (!t.contains("config") || !t["config"].is_string())
      throw std::runtime_error(timings + " names no run config (written by an older rag6d infer): give --config CFG");
    in.config = t["config"].get<std::string>();
    in.results = run_or_results;
  } else {
    throw std::runtime_error(run_or_results + " is neither a run folder nor a results CSV");
  }
  return in;
}

std::string report_html(const ReportInputs& in) {
  const LoadedConfig c = load_run_config(in.config);
  std::vector<std::string> problems;
  const std::string run_dir = c.resolve(c.config.train.out), log = run_log_path(c);
  if (!fs::is_directory(run_dir))
    problems.push_back("the run folder " + run_dir + " does not exist (not trained yet: rag6d train --config " +
                       in.config + ")");
  else if (!fs::exists(log) || !has_logged_step(log))
    problems.push_back(log + " has no logged training step (the run never trained)");
  if (fs::is_directory(run_dir) && !fs::exists(run_checkpoint_path(c)))
    problems.push_back("the run has no checkpoint " + run_checkpoint_path(c) + " (stopped before its first)");
  if (!in.results.empty() && !fs::exists(in.results)) problems.push_back("no results file " + in.results);
  if (!in.results.empty() && in.scores.empty())
    problems.push_back("results without scores: give --scores (rag6d eval --results " + in.results + " --out ...)");
  if (in.results.empty() && !in.scores.empty()) problems.push_back("scores without the results they score");
  if (!in.scores.empty() && !fs::exists(in.scores)) problems.push_back("no scores file " + in.scores);
  if (!in.timings.empty() && !fs::exists(in.timings)) problems.push_back("no timings file " + in.timings);
  auto fail = [&] {
    std::string message = "cannot report on " + in.config + ": ";
    for (size_t i = 0; i < problems.size(); ++i) message += (i ? "; " : "") + problems[i];
    throw std::runtime_error(message);
  };
  if (!problems.empty()) fail();

  json scores, timings = json::object();
  if (!in.scores.empty()) scores = read_json_file(in.scores);
  if (!in.timings.empty()) timings = read_json_file(in.timings);
  std::optional<bop::BopDataset> dataset;
  std::optional<bop::EvaluationData> data;
  const std::string split = c.config.dataset.test_split;
  if (!in.results.empty()) {
    dataset.emplace(c.resolve(c.config.dataset.root));
    data = bop::load_evaluation_data(*dataset, split, in.results, "",
                                     {bop::PoseErrorType::mssd, bop::PoseErrorType::mspd});
    if (scores.value("estimates", -1) != static_cast<int>(data->estimates.size()))
      problems.push_back(in.scores + " scores " + std::to_string(scores.value("estimates", -1)) + " estimates, " +
                         in.results + " holds " + std::to_string(data->estimates.size()) +
                         ": they belong to different runs (rerun rag6d eval)");
    if (!problems.empty()) fail();
  }

  const TrainingSummary training = summarise_log(log);
  std::string html = "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>rag6d report: " +
                     escape(in.config) + "</title>\n" + kStyle + kImageCheck + "</head><body>\n";
  html += "<h1>rag6d report</h1>\n<p>Run config <code>" + escape(fs::absolute(in.config).string()) +
          "</code>, run folder <code>" + escape(fs::absolute(run_dir).string()) + "</code>" +
          (in.results.empty() ? "" : ", results <code>" + escape(in.results) + "</code>") + ".</p>\n";
  if (!scores.is_null()) html += section_scores(scores);
  html += section_training(c, training);
  if (data) {
    html += section_recall(scores);
    html += section_gallery(c, *dataset, split, *data, in.gallery);
  }
  html += section_timings(training, data ? &*data : nullptr, timings);
  html += "<h2 id=\"config\">Config</h2>\n<pre>" + escape(json(c.config).dump(2)) + "</pre>\n</body></html>\n";
  return html;
}

}  // namespace rag6d
