#pragma once
// numpy arrays and tensors without copies where the layout allows: a float32 array with
// non-negative strides that are whole elements becomes a tensor over the array's memory (kept
// alive by the tensor); any other array is converted to a float32 copy first. Tensors go back as
// arrays over their own storage (any strides), kept alive by the array.
#include <pybind11/numpy.h>

#include "core/tensor.h"

namespace rag6d::python {

namespace py = pybind11;

Tensor tensor_from_numpy(const py::array& array);
py::array numpy_from_tensor(const Tensor& tensor);

}  // namespace rag6d::python
