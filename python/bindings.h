#pragma once
// The submodules of the Python module, one file each (python/module.cpp puts them together).
#include <pybind11/pybind11.h>

namespace rag6d::python {

void bind_bop(pybind11::module_& bop);        // rag6d.bop: evaluation, BOP files
void bind_models(pybind11::module_& models);  // rag6d.models: encoders
void bind_pose(pybind11::module_& rag6d);     // rag6d.PoseEstimator

// A Python object from JSON text (json.loads): dicts keep the JSON's key order.
pybind11::object from_json_text(const std::string& text);
// JSON text of a Python object (json.dumps).
std::string to_json_text(const pybind11::handle& object);

}  // namespace rag6d::python
