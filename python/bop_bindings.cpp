// rag6d.bop: the BOP19 evaluation (the scores dict of `rag6d eval`'s JSON) and BOP files as Python
// values: results as a dict of arrays, scene files as {im_id: ...} dicts with the files' key names.
#include <cstring>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <opencv2/imgproc.hpp>

#include "bop/bop19_scores.h"
#include "bop/bop_detections.h"
#include "bop/bop_images.h"
#include "bop/bop_models_info.h"
#include "bop/bop_results.h"
#include "bop/bop_scene.h"
#include "bop/bop_targets.h"
#include "python/bindings.h"

namespace py = pybind11;

namespace rag6d::python {

namespace {

using bop::PoseEstimate;

const char* const kResultsKeys = "scene_id, im_id, obj_id, score, R (N, 3, 3), t (N, 3) and time";

// A results dict: scene_id, im_id, obj_id, score, time (N,), R (N, 3, 3), t (N, 3).
py::dict results_to_arrays(const std::vector<PoseEstimate>& estimates) {
  const auto n = static_cast<py::ssize_t>(estimates.size());
  py::array_t<int64_t> scene({n}), im({n}), obj({n});
  py::array_t<double> score({n}), time({n}), R({n, py::ssize_t(3), py::ssize_t(3)}), t({n, py::ssize_t(3)});
  auto s = scene.mutable_unchecked<1>(), i = im.mutable_unchecked<1>(), o = obj.mutable_unchecked<1>();
  auto c = score.mutable_unchecked<1>(), w = time.mutable_unchecked<1>();
  auto r = R.mutable_unchecked<3>();
  auto x = t.mutable_unchecked<2>();
  for (py::ssize_t k = 0; k < n; ++k) {
    const PoseEstimate& e = estimates[k];
    s(k) = e.scene_id;
    i(k) = e.im_id;
    o(k) = e.obj_id;
    c(k) = e.score;
    w(k) = e.time;
    for (int a = 0; a < 3; ++a) {
      x(k, a) = e.pose.t(a);
      for (int b = 0; b < 3; ++b) r(k, a, b) = e.pose.R(a, b);
    }
  }
  return py::dict(py::arg("scene_id") = scene, py::arg("im_id") = im, py::arg("obj_id") = obj, py::arg("score") = score,
                  py::arg("R") = R, py::arg("t") = t, py::arg("time") = time);
}

std::string tuple_text(const std::vector<std::string>& items) {
  std::string s;
  for (const auto& i : items) s += (s.empty() ? "" : ", ") + i;
  return "(" + s + ")";
}

// The array results[key] with the given trailing shape and as many rows as the others; errors name the key.
template <class T>
py::array_t<T> results_column(const py::dict& results, const char* key, std::vector<py::ssize_t> trailing,
                              py::ssize_t& rows) {
  if (!results.contains(key))
    throw std::invalid_argument(std::string("results: no '") + key + "' (expected " + kResultsKeys + ")");
  const auto a = py::array_t<T, py::array::c_style | py::array::forcecast>::ensure(results[key]);
  if (!a) throw std::invalid_argument(std::string("results['") + key + "']: not convertible to an array");
  bool ok = a.ndim() == static_cast<py::ssize_t>(1 + trailing.size()) && (rows < 0 || a.shape(0) == rows);
  for (size_t d = 0; ok && d < trailing.size(); ++d) ok = a.shape(d + 1) == trailing[d];
  if (!ok) {
    std::vector<std::string> want{rows < 0 ? "N" : std::to_string(rows)}, got;
    for (py::ssize_t t : trailing) want.push_back(std::to_string(t));
    for (py::ssize_t d = 0; d < a.ndim(); ++d) got.push_back(std::to_string(a.shape(d)));
    throw std::invalid_argument(std::string("results['") + key + "']: expected shape " + tuple_text(want) + ", got " +
                                tuple_text(got));
  }
  rows = a.shape(0);
  return a;
}

std::vector<PoseEstimate> results_from_arrays(const py::dict& results) {
  py::ssize_t n = -1;
  const auto scene = results_column<int64_t>(results, "scene_id", {}, n);
  const auto im = results_column<int64_t>(results, "im_id", {}, n);
  const auto obj = results_column<int64_t>(results, "obj_id", {}, n);
  const auto score = results_column<double>(results, "score", {}, n);
  const auto R = results_column<double>(results, "R", {3, 3}, n);
  const auto t = results_column<double>(results, "t", {3}, n);
  py::ssize_t rows = n;
  const auto time =
      results.contains("time") ? results_column<double>(results, "time", {}, rows) : py::array_t<double>();
  std::vector<PoseEstimate> out(static_cast<size_t>(n));
  for (py::ssize_t k = 0; k < n; ++k) {
    PoseEstimate& e = out[k];
    e.scene_id = static_cast<int>(scene.at(k));
    e.im_id = static_cast<int>(im.at(k));
    e.obj_id = static_cast<int>(obj.at(k));
    e.score = score.at(k);
    e.time = time ? time.at(k) : -1;
    for (int a = 0; a < 3; ++a) {
      e.pose.t(a) = t.at(k, a);
      for (int b = 0; b < 3; ++b) e.pose.R(a, b) = R.at(k, a, b);
    }
  }
  return out;
}

std::vector<bop::PoseErrorType> error_types(const py::object& errors) {
  if (errors.is_none()) return bop::EvaluationSettings().errors;
  if (py::isinstance<py::str>(errors)) return bop::parse_error_types(errors.cast<std::string>());
  std::string list;
  for (const py::handle e : errors) list += (list.empty() ? "" : ",") + e.cast<std::string>();
  return bop::parse_error_types(list);
}

py::object evaluate(const std::string& dataset_root, const std::string& split, const py::object& results,
                    const py::object& targets, const py::object& errors) {
  const bop::BopDataset dataset(dataset_root);
  bop::EvaluationSettings settings;
  settings.errors = error_types(errors);
  const std::string targets_path = targets.is_none() ? "" : py::str(targets).cast<std::string>();
  const bool from_file = py::isinstance<py::str>(results) || py::hasattr(results, "__fspath__");
  const std::vector<PoseEstimate> given =
      from_file ? std::vector<PoseEstimate>{} : results_from_arrays(results.cast<py::dict>());
  const std::string path = from_file ? py::str(results).cast<std::string>() : "";
  std::string scores;
  {
    py::gil_scoped_release released;
    const bop::EvaluationData data =
        from_file ? bop::load_evaluation_data(dataset, split, path, targets_path, settings.errors)
                  : bop::load_evaluation_data(dataset, split, given, "results", targets_path, settings.errors);
    scores = bop::scores_json(bop::evaluate_split(dataset, split, data, settings)).dump();
  }
  return from_json_text(scores);
}

py::dict pose_dict(const Pose& pose, const char* R_key, const char* t_key) {
  py::dict d;
  d[R_key] = pose.R;
  d[t_key] = pose.t;
  return d;
}

Pose pose_of(const py::dict& d, const char* R_key, const char* t_key) {
  return {d[R_key].cast<Eigen::Matrix3d>(), d[t_key].cast<Eigen::Vector3d>()};
}

py::dict read_scene_camera(const std::string& path) {
  py::dict out;
  for (const auto& [im_id, cam] : bop::read_scene_camera(path)) {
    py::dict d = cam.world_to_camera ? pose_dict(*cam.world_to_camera, "cam_R_w2c", "cam_t_w2c") : py::dict();
    d["cam_K"] = cam.K;
    d["depth_scale"] = cam.depth_scale;
    out[py::int_(im_id)] = d;
  }
  return out;
}

void write_scene_camera(const std::string& path, const py::dict& scene) {
  bop::SceneCamera cameras;
  for (const auto& [im_id, value] : scene) {
    const py::dict d = value.cast<py::dict>();
    bop::ImageCamera& cam = cameras[im_id.cast<int>()];
    cam.K = d["cam_K"].cast<Eigen::Matrix3d>();
    cam.depth_scale = d.contains("depth_scale") ? d["depth_scale"].cast<double>() : 1.0;
    if (d.contains("cam_R_w2c")) cam.world_to_camera = pose_of(d, "cam_R_w2c", "cam_t_w2c");
  }
  bop::write_scene_camera(path, cameras);
}

py::dict read_scene_gt(const std::string& path) {
  py::dict out;
  for (const auto& [im_id, poses] : bop::read_scene_gt(path)) {
    py::list list;
    for (const bop::GtPose& g : poses) {
      py::dict d = pose_dict(g.pose, "cam_R_m2c", "cam_t_m2c");
      d["obj_id"] = g.obj_id;
      list.append(d);
    }
    out[py::int_(im_id)] = list;
  }
  return out;
}

void write_scene_gt(const std::string& path, const py::dict& scene) {
  bop::SceneGt gt;
  for (const auto& [im_id, poses] : scene)
    for (const py::handle p : poses) {
      const py::dict d = p.cast<py::dict>();
      gt[im_id.cast<int>()].push_back({d["obj_id"].cast<int>(), pose_of(d, "cam_R_m2c", "cam_t_m2c")});
    }
  bop::write_scene_gt(path, gt);
}

py::dict read_scene_gt_info(const std::string& path) {
  py::dict out;
  for (const auto& [im_id, infos] : bop::read_scene_gt_info(path)) {
    py::list list;
    for (const bop::GtInfo& g : infos) {
      list.append(py::dict(py::arg("bbox_obj") = g.bbox_obj, py::arg("bbox_visib") = g.bbox_visib,
                           py::arg("px_count_all") = g.px_count_all, py::arg("px_count_valid") = g.px_count_valid,
                           py::arg("px_count_visib") = g.px_count_visib, py::arg("visib_fract") = g.visib_fract));
    }
    out[py::int_(im_id)] = list;
  }
  return out;
}

py::list read_targets(const std::string& path) {
  py::list out;
  for (const bop::TestTarget& t : bop::read_targets(path))
    out.append(py::dict(py::arg("scene_id") = t.scene_id, py::arg("im_id") = t.im_id, py::arg("obj_id") = t.obj_id,
                        py::arg("inst_count") = t.inst_count));
  return out;
}

void write_targets(const std::string& path, const py::list& targets) {
  std::vector<bop::TestTarget> out;
  for (const py::handle t : targets) {
    const py::dict d = t.cast<py::dict>();
    out.push_back(
        {d["scene_id"].cast<int>(), d["im_id"].cast<int>(), d["obj_id"].cast<int>(), d["inst_count"].cast<int>()});
  }
  bop::write_targets(path, out);
}

py::list read_detections(const std::string& path) {
  py::list out;
  for (const bop::Detection& d : bop::read_detections(path))
    out.append(py::dict(py::arg("scene_id") = d.scene_id, py::arg("image_id") = d.image_id,
                        py::arg("category_id") = d.category_id, py::arg("score") = d.score, py::arg("bbox") = d.bbox,
                        py::arg("time") = d.time));
  return out;
}

py::dict read_models_info(const std::string& path) {
  py::dict out;
  for (const auto& [obj_id, info] : bop::read_models_info(path))
    out[py::int_(obj_id)] =
        py::dict(py::arg("diameter") = info.diameter, py::arg("min") = info.min, py::arg("size") = info.size);
  return out;
}

// An image file as an (H, W, 3) uint8 RGB array, the layout PoseEstimator.estimate takes.
py::array_t<uint8_t> read_rgb(const std::string& path) {
  cv::Mat rgb;
  cv::cvtColor(bop::read_rgb(path), rgb, cv::COLOR_BGR2RGB);
  py::array_t<uint8_t> out({py::ssize_t(rgb.rows), py::ssize_t(rgb.cols), py::ssize_t(3)});
  std::memcpy(out.mutable_data(), rgb.data, rgb.total() * rgb.elemSize());
  return out;
}

}  // namespace

void bind_bop(py::module_& m) {
  m.def("evaluate", &evaluate, py::arg("dataset"), py::arg("split"), py::arg("results"),
        py::arg("targets") = py::none(), py::arg("errors") = py::none(),
        "BOP19 scores of results (a results CSV path, or a dict of arrays as read_results gives) on a dataset split:\n"
        "the dict of `rag6d eval`'s JSON. targets: a targets JSON (default: DATASET/test_targets_bop19.json);\n"
        "errors: 'vsd,mssd,mspd' (the default) or a list of them; VSD is skipped, with skipped_vsd, without depth.");
  m.def(
      "read_results", [](const std::string& path) { return results_to_arrays(bop::read_results(path)); },
      py::arg("path"),
      "A results CSV as a dict of arrays: scene_id, im_id, obj_id, score, R (N, 3, 3), t (N, 3), time.");
  m.def(
      "write_results",
      [](const std::string& path, const py::dict& results) { bop::write_results(path, results_from_arrays(results)); },
      py::arg("path"), py::arg("results"), "Writes a results CSV (atomically) from a dict of arrays.");
  m.def("read_scene_camera", &read_scene_camera, py::arg("path"),
        "scene_camera.json as {im_id: {'cam_K', 'depth_scale'[, 'cam_R_w2c', 'cam_t_w2c']}}.");
  m.def("write_scene_camera", &write_scene_camera, py::arg("path"), py::arg("scene"));
  m.def("read_scene_gt", &read_scene_gt, py::arg("path"),
        "scene_gt.json as {im_id: [{'obj_id', 'cam_R_m2c', 'cam_t_m2c'}, ...]}.");
  m.def("write_scene_gt", &write_scene_gt, py::arg("path"), py::arg("scene"));
  m.def("read_scene_gt_info", &read_scene_gt_info, py::arg("path"));
  m.def("read_targets", &read_targets, py::arg("path"),
        "test_targets_bop19.json as a list of {'scene_id', 'im_id', 'obj_id', 'inst_count'}.");
  m.def("write_targets", &write_targets, py::arg("path"), py::arg("targets"));
  m.def("read_detections", &read_detections, py::arg("path"),
        "BOP-22/23 detections as a list of {'scene_id', 'image_id', 'category_id', 'score', 'bbox', 'time'}.");
  m.def("read_rgb", &read_rgb, py::arg("path"), "An image file (rgb/*.png, *.jpg) as an (H, W, 3) uint8 RGB array.");
  m.def("read_models_info", &read_models_info, py::arg("path"),
        "models_info.json as {obj_id: {'diameter', 'min', 'size'}}.");
}

}  // namespace rag6d::python
