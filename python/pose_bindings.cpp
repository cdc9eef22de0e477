// rag6d.PoseEstimator: poses in a numpy RGB image from a trained checkpoint (train/image_pose_estimator.h).
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>
#include <opencv2/imgproc.hpp>

#include "python/bindings.h"
#include "train/image_pose_estimator.h"

namespace py = pybind11;

namespace rag6d::python {

namespace {

using Image = py::array_t<uint8_t, py::array::c_style | py::array::forcecast>;

// The numpy (H, W, 3) uint8 RGB image as OpenCV's BGR (one conversion, which the channel order needs).
cv::Mat bgr_of(const Image& rgb) {
  if (rgb.ndim() != 3 || rgb.shape(2) != 3)
    throw std::invalid_argument("image: expected an (H, W, 3) uint8 RGB array, got " + std::to_string(rgb.ndim()) +
                                " dimensions" +
                                (rgb.ndim() == 3 ? " with " + std::to_string(rgb.shape(2)) + " channels" : ""));
  const cv::Mat view(static_cast<int>(rgb.shape(0)), static_cast<int>(rgb.shape(1)), CV_8UC3,
                     const_cast<uint8_t*>(rgb.data()));
  cv::Mat bgr;
  cv::cvtColor(view, bgr, cv::COLOR_RGB2BGR);
  return bgr;
}

py::list estimate(ImagePoseEstimator& estimator, const Image& rgb, const Eigen::Matrix3d& K,
                  const py::array_t<double, py::array::c_style | py::array::forcecast>& boxes,
                  const std::vector<int>& obj_ids) {
  if (boxes.ndim() != 2 || boxes.shape(1) != 4)
    throw std::invalid_argument("boxes: expected shape (N, 4) (x, y, width, height in pixels)");
  if (static_cast<size_t>(boxes.shape(0)) != obj_ids.size())
    throw std::invalid_argument("obj_ids: " + std::to_string(obj_ids.size()) + " ids for " +
                                std::to_string(boxes.shape(0)) + " boxes");
  const cv::Mat bgr = bgr_of(rgb);
  const Intrinsics camera = Intrinsics::from_K(K, bgr.cols, bgr.rows);
  std::vector<PoseEstimate> found;
  {
    py::gil_scoped_release released;
    for (size_t i = 0; i < obj_ids.size(); ++i) {
      const std::array<double, 4> box{boxes.at(i, 0), boxes.at(i, 1), boxes.at(i, 2), boxes.at(i, 3)};
      found.push_back(estimator.estimate(bgr, camera, box_from_detection(box), obj_ids[i]));
    }
  }
  py::list out;
  for (size_t i = 0; i < found.size(); ++i) {
    py::dict d;
    d["obj_id"] = obj_ids[i];
    d["found"] = found[i].found;
    d["score"] = found[i].score;
    d["R"] = found[i].pose.R;
    d["t"] = found[i].pose.t;
    d["reason"] = found[i].reason;
    out.append(d);
  }
  return out;
}

}  // namespace

void bind_pose(py::module_& m) {
  py::class_<ImagePoseEstimator>(m, "PoseEstimator")
      .def(py::init([](const std::string& config, const std::string& checkpoint) {
             return std::make_unique<ImagePoseEstimator>(load_run_config(config), checkpoint);
           }),
           py::arg("config"), py::arg("checkpoint"),
           "The network of a run config (as `rag6d infer --config`) with a trained checkpoint, and its objects' keys.")
      .def("estimate", &estimate, py::arg("image"), py::arg("K"), py::arg("boxes"), py::arg("obj_ids"),
           "Poses of objects in an (H, W, 3) uint8 RGB image with camera matrix K (3, 3), one per box\n"
           "(x, y, width, height: BOP-22 detections' convention) and obj_id: a list of dicts with obj_id,\n"
           "found, score, R (3, 3), t (3,) in mm (model to camera) and reason (why not, when not found).")
      .def_property_readonly("object_ids", &ImagePoseEstimator::object_ids);
}

}  // namespace rag6d::python
