// import rag6d: rag6d.bop (BOP evaluation and files), rag6d.models (encoders), rag6d.PoseEstimator.
// C++ exceptions arrive with their messages: std::invalid_argument as ValueError, the rest as
// RuntimeError. docs/python.md shows each use.
#include <pybind11/pybind11.h>

#include "python/bindings.h"

namespace py = pybind11;

namespace rag6d::python {

py::object from_json_text(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

std::string to_json_text(const py::handle& object) {
  return py::module_::import("json").attr("dumps")(object).cast<std::string>();
}

}  // namespace rag6d::python

PYBIND11_MODULE(rag6d, m) {
  m.doc() = "rag6d: RAG-6DPose in C++ (BOP evaluation and files, encoders, pose estimation)";
  m.attr("__version__") = RAG6D_VERSION;
  py::module_ bop = m.def_submodule("bop", "BOP19 evaluation and BOP dataset files");
  rag6d::python::bind_bop(bop);
  py::module_ models = m.def_submodule("models", "the image encoders (DINOv2 ViT, ResNet)");
  rag6d::python::bind_models(models);
  rag6d::python::bind_pose(m);
  // Importable as well as attributes: `from rag6d.bop import evaluate`.
  py::object modules = py::module_::import("sys").attr("modules");
  modules["rag6d.bop"] = bop;
  modules["rag6d.models"] = models;
}
